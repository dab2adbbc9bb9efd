// EXR and PNG files through OIIO (with texture.cpp, the only OIIO users).
// Writes go to a temporary name in the same folder, then rename: a killed job
// never leaves a half-written frame under the final name.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "renderer/core/files.h"
#include "renderer/core/math.h"
#include "renderer/film/film.h"

namespace trc {

struct ImageMetadata {
  std::vector<std::pair<std::string, std::string>> strings;  // "trc/scene" -> ...
  std::vector<std::pair<std::string, float>> floats;
  bool has_camera = false;
  M44f world_to_camera, world_to_ndc;
};

// Beauty as R,G,B; AOV layers as direct.R, indirect.R, albedo.R, normal.X, depth.Z, ...
// Throws RenderError when a value is not finite or the file cannot be written.
void write_exr(const std::string& path, const Film& film, const ImageMetadata& meta, bool half);
// The file's bytes, in memory (`path` names it in errors); RenderError on a non-finite value.
std::string encode_exr(const std::string& path, const Film& film, const ImageMetadata& meta,
                       bool half);

// 8-bit sRGB-encoded RGB (already display-transformed), row-major, top row first.
void write_png(const std::string& path, const std::vector<float>& rgb, int width, int height);
// 8-bit PNG bytes of `channels` (3: RGB, 4: RGBA) values per pixel in [0, 1].
std::string encode_png(const std::string& path, const std::vector<float>& rgb, int width,
                       int height, int channels = 3);
// 8-bit baseline JPEG bytes of RGB values in [0, 1] (textures in tests).
std::string encode_jpeg(const std::string& path, const std::vector<float>& rgb, int width,
                        int height);

struct ImageData {
  int width = 0, height = 0;
  std::vector<std::string> channels;
  std::vector<float> pixels;                      // interleaved, channels.size() per pixel
  std::map<std::string, std::string> attributes;  // string and numeric metadata as text
  int channel(const std::string& name) const;     // -1 when absent
  float at(int x, int y, int c) const {
    return pixels[(size_t(y) * size_t(width) + size_t(x)) * channels.size() + size_t(c)];
  }
};
// Reads any image OIIO can (EXR with all its channels); throws InputError naming the file.
ImageData read_image(const std::string& path);

// The path of frame f in a sequence pattern: its run of '#' replaced by the
// zero-padded frame number (wider numbers are kept whole); no '#': the pattern.
std::string pattern_path(const std::string& pattern, int frame);

// A text file (JSON, HTML, scripts) written to a temporary name and renamed,
// its folder created when needed; RenderError when it cannot be written.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace trc
