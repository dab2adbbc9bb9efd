#include "renderer/film/texture.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include <atomic>
#include <cstring>
#include <fstream>

#include "renderer/core/error.h"
#include "renderer/core/files.h"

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

namespace {

// An in-memory image whose reads past its end return zeros. OIIO 2.4's PNG
// reader answers a short read with png_error(geterror().c_str()), whose longjmp
// skips the temporary string's destructor: a leak per truncated PNG (found by
// the fuzz campaign). Zeros make libpng itself fail on the next chunk instead,
// and `overrun` says that the image was truncated.
class ZeroPaddedReader final : public OIIO::Filesystem::IOMemReader {
 public:
  using IOMemReader::IOMemReader;
  size_t read(void* buf, size_t size) override {
    size_t n = pread(buf, size, m_pos);
    m_pos += int64_t(n);
    return n;
  }
  size_t pread(void* buf, size_t size, int64_t offset) override {
    size_t n = IOMemReader::pread(buf, size, offset);
    if (n < size) {
      std::memset(static_cast<char*>(buf) + n, 0, size - n);
      overrun = true;
    }
    return size;
  }
  std::atomic<bool> overrun{false};
};

bool starts_with(const std::vector<unsigned char>& b, std::initializer_list<unsigned char> sig) {
  return b.size() >= sig.size() && std::equal(sig.begin(), sig.end(), b.begin());
}
bool png_signature(const std::vector<unsigned char>& b) {
  return starts_with(b, {0x89, 'P', 'N', 'G'});
}
bool jpeg_signature(const std::vector<unsigned char>& b) {
  return starts_with(b, {0xff, 0xd8, 0xff});
}

// libjpeg reads a JPEG cut inside its pixel data as complete (the rest grey,
// with a warning OIIO drops), so the cut is found here: an end-of-image marker
// must follow the last start-of-scan one. Neither can occur inside the
// entropy-coded data (a 0xff there is followed by 0x00 or a restart marker),
// and an EXIF thumbnail's own pair comes before the image's.
bool jpeg_complete(const std::vector<unsigned char>& b) {
  size_t sos = std::string::npos;
  for (size_t i = 0; i + 1 < b.size(); ++i)
    if (b[i] == 0xff && b[i + 1] == 0xda) sos = i;
  if (sos == std::string::npos) return false;
  for (size_t i = sos + 2; i + 1 < b.size(); ++i)
    if (b[i] == 0xff && b[i + 1] == 0xd9) return true;
  return false;
}

// The largest image decoded whole at load: 16384 x 16384 texels, 65536 a side.
constexpr int64_t kMaxDecodedTexels = int64_t(1) << 28;
constexpr int kMaxImageSide = 1 << 16;

}  // namespace

struct TextureSet::Embedded {
  std::vector<unsigned char> bytes;
  std::unique_ptr<ZeroPaddedReader> proxy;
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
    if (e.embedded && impl_) impl_->ts->invalidate(OIIO::ustring(e.name), true);
  entries_.clear();
}

int TextureSet::add(const std::string& path, TextureWrap wrap_s, TextureWrap wrap_t, bool nearest,
                    const std::string& gltf_file, const std::string& origin, bool linear) {
  // glTF's own image types (PNG, JPEG) are read into memory and decoded whole
  // now, as embedded ones are; others (EXR, HDR, tiled .tx) stay lazy: the
  // cache reads only the tiles and levels a render touches.
  std::vector<unsigned char> head(4);
  {
    std::ifstream f(path, std::ios::binary);
    f.read(reinterpret_cast<char*>(head.data()), std::streamsize(head.size()));
    head.resize(size_t(f.gcount()));
  }
  std::string label = "texture '" + path + "'";
  if (png_signature(head) || jpeg_signature(head)) {
    std::string b = read_input_file(path, kMaxBinaryFileBytes, "texture");
    return add_bytes(std::vector<unsigned char>(b.begin(), b.end()), png_signature(head), path,
                     label, wrap_s, wrap_t, nearest, gltf_file, origin, linear);
  }
  return register_entry(path, path, label, wrap_s, wrap_t, nearest, gltf_file, origin, nullptr,
                        linear);
}

int TextureSet::add_memory(std::vector<unsigned char> bytes, const std::string& mime,
                           TextureWrap wrap_s, TextureWrap wrap_t, bool nearest,
                           const std::string& gltf_file, const std::string& origin, bool linear) {
  bool png = mime == "image/png" || (mime != "image/jpeg" && png_signature(bytes));
  bool jpeg = !png && (mime == "image/jpeg" || jpeg_signature(bytes));
  if (!png && !jpeg)
    throw InputError(gltf_file, origin,
                     "embedded image of type '" + mime + "' (only PNG and JPEG are glTF images)");
  return add_bytes(std::move(bytes), png, "embedded:" + origin, "embedded image", wrap_s, wrap_t,
                   nearest, gltf_file, origin, linear);
}

int TextureSet::add_bytes(std::vector<unsigned char> bytes, bool png, const std::string& path,
                          const std::string& label, TextureWrap wrap_s, TextureWrap wrap_t,
                          bool nearest, const std::string& gltf_file, const std::string& origin,
                          bool linear) {
  if (!png && !jpeg_complete(bytes))
    throw InputError(gltf_file, origin, label + " is truncated (a JPEG without its end)");
  // A name no other lookup can reach: one per registration in this process.
  // OIIO picks the decoder by the name's extension.
  static std::atomic<uint64_t> counter{0};
  std::string name = "embedded:" + std::to_string(counter++) + ":" + gltf_file + ":" + origin +
                     (png ? ".png" : ".jpg");
  auto em = std::make_shared<Embedded>();
  em->bytes = std::move(bytes);
  em->proxy = std::make_unique<ZeroPaddedReader>(em->bytes.data(), em->bytes.size());
  OIIO::ImageSpec config;
  void* ptr = em->proxy.get();
  config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &ptr);
  impl_->ts->imagecache()->add_file(OIIO::ustring(name), nullptr, &config);
  return register_entry(name, path, label, wrap_s, wrap_t, nearest, gltf_file, origin,
                        std::move(em), linear);
}

int TextureSet::register_entry(const std::string& name, const std::string& path,
                               const std::string& label, TextureWrap wrap_s, TextureWrap wrap_t,
                               bool nearest, const std::string& gltf_file,
                               const std::string& origin, std::shared_ptr<Embedded> embedded,
                               bool linear) {
  OIIO::ustring uname(name);
  auto fail = [&](const std::string& what, std::string err) {
    if (embedded) impl_->ts->invalidate(uname, true);
    // OIIO's message runs over lines, the second repeating the first with the
    // image's internal name: its first line.
    err.erase(0, err.find_first_not_of('\n'));
    err = err.substr(0, err.find('\n'));
    throw InputError(gltf_file, origin, what + (err.empty() ? "" : " (" + err + ")"));
  };
  const OIIO::ImageSpec* spec = impl_->ts->imagespec(uname);
  if (!spec)
    fail(embedded && label == "embedded image" ? "cannot decode embedded image"
                                               : "cannot read " + label,
         impl_->ts->geterror());
  if (embedded) {
    // Decoded whole now, so that a corrupt or truncated image is this error,
    // not a texture that reads as white (OIIO's fill) in the middle of a render.
    int w = spec->width, h = spec->height, nch = std::min(spec->nchannels, 4);
    if (w <= 0 || h <= 0 || nch <= 0 || w > kMaxImageSide || h > kMaxImageSide ||
        int64_t(w) * h > kMaxDecodedTexels)
      fail(label + " of " + std::to_string(w) + " x " + std::to_string(h) +
               " texels: trc decodes at most 16384 x 16384 (65536 a side)",
           "");
    // Streamed by an ImageInput of its own (its own reader, so the cache's
    // keeps its position) in bands of 4 MB: decoded once, whatever the
    // cache's size, with the memory of one band.
    ZeroPaddedReader reader(embedded->bytes.data(), embedded->bytes.size());
    auto in = OIIO::ImageInput::open(name, nullptr, &reader);
    if (!in) fail("cannot decode " + label, OIIO::geterror());
    const OIIO::ImageSpec& is = in->spec();
    if (is.width != w || is.height != h) fail("cannot decode " + label, "its size changed");
    int rows = std::max(1, (1 << 20) / (w * nch));
    std::vector<float> band(size_t(w) * size_t(rows) * size_t(nch));
    for (int y = is.y; y < is.y + h; y += rows) {
      bool ok = in->read_scanlines(0, 0, y, std::min(y + rows, is.y + h), 0, 0, nch,
                                   OIIO::TypeDesc::FLOAT, band.data());
      std::string err = in->geterror();
      if (reader.overrun) fail(label + " is truncated", "");
      if (!ok || !err.empty()) fail("cannot decode " + label, err);
    }
  }
  // 8-bit images in glTF are sRGB-encoded; float images (EXR, HDR) are linear.
  bool srgb = !linear && (spec->format.basetype == OIIO::TypeDesc::UINT8 ||
                          spec->format.basetype == OIIO::TypeDesc::UINT16);
  entries_.push_back({name, path, wrap_s, wrap_t, nearest, impl_->ts->get_texture_handle(uname),
                      srgb, std::move(embedded)});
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
