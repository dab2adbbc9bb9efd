// What the cache needs of each pixel's visible point (at the pixel centre):
// position, normal facing the camera, and the pixel's world footprint.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/core/math.h"

namespace trc {

struct GBuffer {
  int width = 0, height = 0;
  std::vector<V3f> p, n, ng;
  std::vector<float> footprint;  // world size of the pixel at p
  std::vector<Color> kd;         // diffuse albedo at p (textured), for shading
  std::vector<uint8_t> diffuse;  // 1 where the surface has a diffuse lobe (needs irradiance)
  std::vector<uint8_t> glossy;   // 1 where a glossy lobe takes radiance records
  std::vector<V3f> wo;           // unit direction toward the camera
  std::vector<int> material;     // material index

  void resize(int w, int h) {
    width = w;
    height = h;
    size_t count = size_t(w) * size_t(h);
    p.assign(count, V3f(0));
    n.assign(count, V3f(0));
    ng.assign(count, V3f(0));
    footprint.assign(count, 0.f);
    kd.assign(count, Color(0));
    glossy.assign(count, 0);
    wo.assign(count, V3f(0));
    material.assign(count, -1);
    diffuse.assign(count, 0);
  }
  size_t size() const { return p.size(); }
};

}  // namespace trc
