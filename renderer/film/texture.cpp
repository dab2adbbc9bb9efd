#include "renderer/film/texture.h"

#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/texture.h>

#include "renderer/core/error.h"

namespace trc {

struct TextureSet::Impl {
  // The process-wide TextureSystem: one texture cache for every scene a process
  // loads. It is never destroyed (OIIO 2.4's destroy() of a private one also
  // trips ASan's new/delete size check inside OIIO).
  OIIO::TextureSystem* ts = nullptr;
  Impl() {
    ts = OIIO::TextureSystem::create(/*shared=*/true);
    ts->attribute("automip", 1);  // textures need not be pre-converted with maketx
  }
};

TextureSet::TextureSet() : impl_(std::make_unique<Impl>()) {}
TextureSet::~TextureSet() = default;
TextureSet::TextureSet(TextureSet&&) noexcept = default;
TextureSet& TextureSet::operator=(TextureSet&&) noexcept = default;

int TextureSet::add(const std::string& path, TextureWrap wrap_s, TextureWrap wrap_t, bool nearest,
                    const std::string& gltf_file, const std::string& origin) {
  OIIO::ustring name(path);
  const OIIO::ImageSpec* spec = impl_->ts->imagespec(name);
  if (!spec) {
    std::string err = impl_->ts->geterror();
    throw InputError(gltf_file, origin, "cannot read texture '" + path + "'" +
                                            (err.empty() ? "" : " (" + err + ")"));
  }
  // 8-bit images in glTF are sRGB-encoded; float images (EXR, HDR) are linear.
  bool srgb = spec->format.basetype == OIIO::TypeDesc::UINT8 ||
              spec->format.basetype == OIIO::TypeDesc::UINT16;
  entries_.push_back({path, wrap_s, wrap_t, nearest, impl_->ts->get_texture_handle(name), srgb});
  return int(entries_.size()) - 1;
}

namespace {
OIIO::TextureOpt::Wrap to_oiio(TextureWrap w) {
  switch (w) {
    case TextureWrap::Clamp: return OIIO::TextureOpt::WrapClamp;
    case TextureWrap::Mirror: return OIIO::TextureOpt::WrapMirror;
    default: return OIIO::TextureOpt::WrapPeriodic;
  }
}
float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}
}  // namespace

Color TextureSet::lookup(int id, float s, float t) const {
  const Entry& e = entries_[size_t(id)];
  OIIO::TextureOpt opt;
  opt.swrap = to_oiio(e.wrap_s);
  opt.twrap = to_oiio(e.wrap_t);
  opt.fill = 1.f;
  if (e.nearest) opt.interpmode = OIIO::TextureOpt::InterpClosest;
  float rgb[3] = {1, 1, 1};
  // No ray differentials: the finest level, bilinear; pixel supersampling filters.
  impl_->ts->texture(static_cast<OIIO::TextureSystem::TextureHandle*>(e.handle), nullptr, opt, s,
                     t, 0, 0, 0, 0, 3, rgb);
  Color c(rgb[0], rgb[1], rgb[2]);
  if (e.srgb) c = Color(srgb_to_linear(c.x), srgb_to_linear(c.y), srgb_to_linear(c.z));
  return c;
}

}  // namespace trc
