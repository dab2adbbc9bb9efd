#include "renderer/film/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "renderer/core/error.h"

namespace trc {

namespace fs = std::filesystem;

std::string pattern_path(const std::string& pattern, int frame) {
  size_t a = pattern.find('#');
  if (a == std::string::npos) return pattern;
  size_t b = pattern.find_first_not_of('#', a);
  if (b == std::string::npos) b = pattern.size();
  std::string num = std::to_string(frame);
  if (num.size() < b - a) num = std::string(b - a - num.size(), '0') + num;
  return pattern.substr(0, a) + num + pattern.substr(b);
}

namespace {

// Encodes in memory, then writes the bytes through write_file_atomically, whose
// every write is checked: OIIO's writers do not all report a full disk.
std::string encode(const char* format, const std::string& path, const OIIO::ImageSpec& spec,
                   const float* data) {
  auto out = OIIO::ImageOutput::create(format);
  if (!out) throw RenderError(std::string("OIIO has no ") + format + " writer");
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  if (!out->supports("ioproxy") || !out->set_ioproxy(&proxy))
    throw RenderError(std::string("OIIO's ") + format + " writer cannot write to memory");
  bool ok = out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, data);
  ok = out->close() && ok;
  if (!ok || bytes.empty()) throw RenderError("cannot encode " + path + ": " + out->geterror());
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace

void write_text_file(const std::string& path, const std::string& text) {
  write_file_atomically(path, text);
}

std::string encode_exr(const std::string& path, const Film& film, const ImageMetadata& meta,
                       bool half) {
  std::string bad = film.find_non_finite();
  if (!bad.empty())
    throw RenderError(path + ": non-finite pixel value in " + bad + "; not written");
  std::vector<std::string> names = {"R", "G", "B"};
  std::vector<const std::vector<Color>*> colors = {&film.direct, &film.indirect, &film.albedo};
  const char* layer_names[] = {"direct", "indirect", "albedo"};
  for (const char* l : layer_names)
    for (const char* c : {".R", ".G", ".B"}) names.push_back(std::string(l) + c);
  for (const char* c : {"normal.X", "normal.Y", "normal.Z"}) names.push_back(c);
  for (const auto& e : film.extra)
    for (const char* c : {".R", ".G", ".B"}) names.push_back(e.first + c);
  names.push_back("depth.Z");
  size_t nc = names.size(), np = film.pixel_count();
  std::vector<float> data(nc * np);
  for (size_t i = 0; i < np; ++i) {
    float* d = &data[i * nc];
    size_t k = 0;
    auto put = [&](const Color& c) {
      d[k++] = c.x;
      d[k++] = c.y;
      d[k++] = c.z;
    };
    put(film.beauty[i]);
    for (auto* layer : colors) put((*layer)[i]);
    d[k++] = film.normal[i].x;
    d[k++] = film.normal[i].y;
    d[k++] = film.normal[i].z;
    for (const auto& e : film.extra) put(e.second[i]);
    d[k++] = film.depth[i];
  }
  OIIO::ImageSpec spec(film.width, film.height, int(nc),
                       half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  spec.channelnames = names;
  spec.channelformats.assign(nc, half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  spec.channelformats.back() = OIIO::TypeDesc::FLOAT;  // depth keeps full precision
  spec.attribute("compression", "zip");
  for (const auto& [k, v] : meta.strings) spec.attribute(k, v);
  for (const auto& [k, v] : meta.floats) spec.attribute(k, v);
  if (meta.has_camera) {
    spec.attribute("worldtocamera", OIIO::TypeMatrix, &meta.world_to_camera);
    spec.attribute("worldtoscreen", OIIO::TypeMatrix, &meta.world_to_ndc);
  }
  return encode("openexr", path, spec, data.data());
}

void write_exr(const std::string& path, const Film& film, const ImageMetadata& meta, bool half) {
  write_file_atomically(path, encode_exr(path, film, meta, half));
}

std::string encode_png(const std::string& path, const std::vector<float>& rgb, int width,
                       int height, int channels) {
  if (width < 1 || height < 1 || channels < 1 ||
      rgb.size() < size_t(width) * size_t(height) * size_t(channels))
    throw RenderError(path + ": " + std::to_string(rgb.size()) + " values for a " +
                      std::to_string(width) + "x" + std::to_string(height) + "x" +
                      std::to_string(channels) + " PNG");
  OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
  return encode("png", path, spec, rgb.data());
}

std::string encode_jpeg(const std::string& path, const std::vector<float>& rgb, int width,
                        int height) {
  if (width < 1 || height < 1 || rgb.size() < size_t(width) * size_t(height) * 3)
    throw RenderError(path + ": " + std::to_string(rgb.size()) + " values for a " +
                      std::to_string(width) + "x" + std::to_string(height) + " RGB JPEG");
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  return encode("jpeg", path, spec, rgb.data());
}

void write_png(const std::string& path, const std::vector<float>& rgb, int width, int height) {
  write_file_atomically(path, encode_png(path, rgb, width, height));
}

int ImageData::channel(const std::string& name) const {
  for (size_t i = 0; i < channels.size(); ++i)
    if (channels[i] == name) return int(i);
  return -1;
}

ImageData read_image(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path, "", "not a regular file (a folder, device or FIFO, or missing)");
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path, "", "cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  // The header's size is checked before the pixels are allocated: 2^31 floats at most.
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1 || spec.width > 65536 ||
      spec.height > 65536 || spec.nchannels > 1024 ||
      uint64_t(spec.width) * uint64_t(spec.height) * uint64_t(spec.nchannels) > (uint64_t(1) << 31))
    throw InputError(path, "",
                     "image of " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                         "x" + std::to_string(spec.nchannels) + " values is larger than trc reads");
  ImageData img;
  img.width = spec.width;
  img.height = spec.height;
  img.channels = spec.channelnames;
  img.pixels.resize(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
    throw InputError(path, "", "cannot read pixels: " + in->geterror());
  for (const auto& p : spec.extra_attribs) img.attributes[p.name().string()] = p.get_string(64);
  return img;
}

}  // namespace trc
