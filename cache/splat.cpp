#include "cache/splat.h"

#include <atomic>

#include "cache/weighting.h"
#include "renderer/core/parallel.h"

namespace trc {

bool splat_bounds(const Camera& cam, const V3f& c, float r, int& x0, int& y0, int& x1, int& y1) {
  float minx = INFINITY, miny = INFINITY, maxx = -INFINITY, maxy = -INFINITY;
  for (int corner = 0; corner < 8; ++corner) {
    V3f q = c + V3f(corner & 1 ? r : -r, corner & 2 ? r : -r, corner & 4 ? r : -r);
    float x, y;
    if (!cam.project(q, x, y)) {  // the box reaches behind the camera: the whole screen
      minx = miny = -INFINITY;
      maxx = maxy = INFINITY;
      break;
    }
    minx = std::min(minx, x), maxx = std::max(maxx, x);
    miny = std::min(miny, y), maxy = std::max(maxy, y);
  }
  x0 = int(std::max(0.f, std::floor(minx)));
  y0 = int(std::max(0.f, std::floor(miny)));
  x1 = int(std::min(float(cam.width()), std::floor(maxx) + 1.f));
  y1 = int(std::min(float(cam.height()), std::floor(maxy) + 1.f));
  return x0 < x1 && y0 < y1;
}

}  // namespace trc
