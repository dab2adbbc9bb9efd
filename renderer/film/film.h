// The frame's pixels: beauty and the AOVs every integrator fills.
//   beauty = direct + indirect (exactly, per sample)
//   direct: emission seen from the camera + light arriving from emitters after one bounce
//   indirect: everything that bounced at least twice
//   albedo, normal (world, shading), depth (distance along the primary ray; 0 for background)
#pragma once

#include <string>
#include <vector>

#include "renderer/core/math.h"

namespace trc {

struct Film {
  int width = 0, height = 0;
  std::vector<Color> beauty, direct, indirect, albedo;
  std::vector<V3f> normal;
  std::vector<float> depth;
  // Extra AOVs an integrator adds (debug views), name -> RGB per pixel.
  std::vector<std::pair<std::string, std::vector<Color>>> extra;

  Film(int w, int h)
      : width(w),
        height(h),
        beauty(size_t(w) * size_t(h), Color(0)),
        direct(beauty),
        indirect(beauty),
        albedo(beauty),
        normal(size_t(w) * size_t(h), V3f(0)),
        depth(size_t(w) * size_t(h), 0.f) {}
  size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
  size_t pixel_count() const { return beauty.size(); }
  // First non-finite value as "layer (x, y)", or "" when every value is finite.
  std::string find_non_finite() const;
};

}  // namespace trc
