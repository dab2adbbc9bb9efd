#include "renderer/film/color.h"

#include <OpenColorIO/OpenColorIO.h>

#include <cstdlib>
#include <sstream>

#include "renderer/core/error.h"
#include "renderer/film/trc_ocio_config.h"  // generated from trc.ocio

namespace OCIO = OCIO_NAMESPACE;

namespace trc {

const char* builtin_ocio_config() {
  return kTrcOcioConfig;
}

struct DisplayTransform::Impl {
  OCIO::ConstCPUProcessorRcPtr cpu;
};

DisplayTransform::DisplayTransform(const std::string& display, const std::string& view)
    : impl_(std::make_unique<Impl>()) {
  OCIO::ConstConfigRcPtr config;
  const char* env = std::getenv("OCIO");
  std::string origin;
  try {
    if (env && *env) {
      config = OCIO::Config::CreateFromFile(env);
      origin = env;
    } else {
      std::istringstream in(kTrcOcioConfig);
      config = OCIO::Config::CreateFromStream(in);
      origin = "built-in trc config";
    }
    std::string d = display.empty() ? config->getDefaultDisplay() : display;
    std::string v = view.empty() ? config->getDefaultView(d.c_str()) : view;
    auto t = OCIO::DisplayViewTransform::Create();
    t->setSrc(OCIO::ROLE_SCENE_LINEAR);
    t->setDisplay(d.c_str());
    t->setView(v.c_str());
    impl_->cpu = config->getProcessor(t)->getDefaultCPUProcessor();
    description_ = "OCIO " + origin + ": scene_linear -> " + d + " / " + v;
  } catch (const OCIO::Exception& e) {
    throw InputError(env && *env ? env : "built-in OCIO config", "", e.what());
  }
}

DisplayTransform::~DisplayTransform() = default;

void DisplayTransform::apply(std::vector<float>& rgb, int width, int height) const {
  OCIO::PackedImageDesc desc(rgb.data(), width, height, 3);
  impl_->cpu->apply(desc);
}

}  // namespace trc
