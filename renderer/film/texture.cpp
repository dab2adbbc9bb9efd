#include "renderer/film/texture.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/texture.h>

#include <atomic>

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
    // glTF's color and alpha are separate values (a PNG's alpha is not
    // premultiplied): OIIO would otherwise multiply RGB by A on reading, and
    // darken a base color where its alpha (a cut-out's, a packed specular
    // map's) is below 1.
    ts->attribute("unassociatedalpha", 1);
  }
};

struct TextureSet::Embedded {
  std::vector<unsigned char> bytes;
  std::unique_ptr<OIIO::Filesystem::IOMemReader> proxy;
};

TextureSet::TextureSet() : impl_(std::make_unique<Impl>()) {}
TextureSet::~TextureSet() {
  release();
}
TextureSet::TextureSet(TextureSet&&) noexcept = default;
TextureSet& TextureSet::operator=(TextureSet&& o) noexcept {
  if (this != &o) {
    release();
    impl_ = std::move(o.impl_);
    entries_ = std::move(o.entries_);
  }
  return *this;
}

void TextureSet::release() {
  // The shared cache must let go of an in-memory image before its bytes go.
  for (const Entry& e : entries_)
    if (e.embedded && impl_) impl_->ts->invalidate(OIIO::ustring(e.path), true);
  entries_.clear();
}

int TextureSet::add(const std::string& path, TextureWrap wrap_s, TextureWrap wrap_t, bool nearest,
                    const std::string& gltf_file, const std::string& origin, bool linear) {
  return register_entry(path, wrap_s, wrap_t, nearest, gltf_file, origin, nullptr, linear);
}

int TextureSet::add_memory(std::vector<unsigned char> bytes, const std::string& mime,
                           TextureWrap wrap_s, TextureWrap wrap_t, bool nearest,
                           const std::string& gltf_file, const std::string& origin, bool linear) {
  // OIIO picks the decoder by the name's extension.
  auto starts = [&](std::initializer_list<unsigned char> sig) {
    return bytes.size() >= sig.size() && std::equal(sig.begin(), sig.end(), bytes.begin());
  };
  std::string ext = mime == "image/png"             ? ".png"
                    : mime == "image/jpeg"          ? ".jpg"
                    : starts({0x89, 'P', 'N', 'G'}) ? ".png"
                    : starts({0xff, 0xd8, 0xff})    ? ".jpg"
                                                    : "";
  if (ext.empty())
    throw InputError(gltf_file, origin,
                     "embedded image of type '" + mime + "' (only PNG and JPEG are glTF images)");
  // A name no other lookup can reach: one per registration in this process.
  static std::atomic<uint64_t> counter{0};
  std::string name = "embedded:" + std::to_string(counter++) + ":" + gltf_file + ":" + origin + ext;
  auto em = std::make_shared<Embedded>();
  em->bytes = std::move(bytes);
  em->proxy = std::make_unique<OIIO::Filesystem::IOMemReader>(em->bytes.data(), em->bytes.size());
  OIIO::ImageSpec config;
  void* ptr = em->proxy.get();
  config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &ptr);
  impl_->ts->imagecache()->add_file(OIIO::ustring(name), nullptr, &config);
  return register_entry(name, wrap_s, wrap_t, nearest, gltf_file, origin, std::move(em), linear);
}

int TextureSet::register_entry(const std::string& path, TextureWrap wrap_s, TextureWrap wrap_t,
                               bool nearest, const std::string& gltf_file,
                               const std::string& origin, std::shared_ptr<Embedded> embedded,
                               bool linear) {
  OIIO::ustring name(path);
  const OIIO::ImageSpec* spec = impl_->ts->imagespec(name);
  if (!spec) {
    std::string err = impl_->ts->geterror();
    if (embedded) impl_->ts->invalidate(name, true);
    throw InputError(gltf_file, origin,
                     (embedded ? std::string("cannot decode embedded image")
                               : "cannot read texture '" + path + "'") +
                         (err.empty() ? "" : " (" + err + ")"));
  }
  // 8-bit images in glTF are sRGB-encoded; float images (EXR, HDR) are linear.
  bool srgb = !linear && (spec->format.basetype == OIIO::TypeDesc::UINT8 ||
                          spec->format.basetype == OIIO::TypeDesc::UINT16);
  entries_.push_back({path, wrap_s, wrap_t, nearest, impl_->ts->get_texture_handle(name), srgb,
                      std::move(embedded)});
  return int(entries_.size()) - 1;
}

namespace {
OIIO::TextureOpt::Wrap to_oiio(TextureWrap w) {
  switch (w) {
    case TextureWrap::Clamp:
      return OIIO::TextureOpt::WrapClamp;
    case TextureWrap::Mirror:
      return OIIO::TextureOpt::WrapMirror;
    default:
      return OIIO::TextureOpt::WrapPeriodic;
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
  impl_->ts->texture(static_cast<OIIO::TextureSystem::TextureHandle*>(e.handle), nullptr, opt, s, t,
                     0, 0, 0, 0, 3, rgb);
  Color c(rgb[0], rgb[1], rgb[2]);
  if (e.srgb) c = Color(srgb_to_linear(c.x), srgb_to_linear(c.y), srgb_to_linear(c.z));
  return c;
}

float TextureSet::alpha(int id, float s, float t) const {
  const Entry& e = entries_[size_t(id)];
  OIIO::TextureOpt opt;
  opt.swrap = to_oiio(e.wrap_s);
  opt.twrap = to_oiio(e.wrap_t);
  opt.fill = 1.f;  // no alpha channel: opaque
  opt.firstchannel = 3;
  if (e.nearest) opt.interpmode = OIIO::TextureOpt::InterpClosest;
  float a = 1;
  impl_->ts->texture(static_cast<OIIO::TextureSystem::TextureHandle*>(e.handle), nullptr, opt, s, t,
                     0, 0, 0, 0, 1, &a);
  return a;
}

}  // namespace trc
