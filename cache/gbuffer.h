// What the cache needs of each visible point: position, normal facing the
// camera, the pixel's world footprint. Placement uses one point per pixel (at
// the pixel centre, spp = 1); shading uses one per camera sample (spp of
// them per pixel, over a strip of rows [y0, y0 + height) of the screen, so
// memory stays bounded at any resolution). Point (x, y, s) is at index
// ((y - y0) * width + x) * spp + s.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/core/math.h"

namespace trc {

struct GBuffer {
  int width = 0, height = 0;
  int spp = 1;  // points per pixel
  int y0 = 0;   // first screen row held
  std::vector<V3f> p, n, ng;
  std::vector<float> footprint;  // world size of the pixel at p
  std::vector<Color> kd;         // diffuse albedo at p (textured), for shading
  std::vector<uint8_t> diffuse;  // 1 where the surface has a diffuse lobe (needs irradiance)
  std::vector<uint8_t> glossy;   // 1 where a glossy lobe takes radiance records
  std::vector<V3f> wo;           // unit direction toward the camera
  std::vector<int> material;     // material index
  std::vector<int> instance;     // the primary hit's instance (-1: none); placement's G-buffer only

  void resize(int w, int h, int samples = 1, int first_row = 0) {
    width = w;
    height = h;
    spp = samples;
    y0 = first_row;
    size_t count = size_t(w) * size_t(h) * size_t(samples);
    p.assign(count, V3f(0));
    n.assign(count, V3f(0));
    ng.assign(count, V3f(0));
    footprint.assign(count, 0.f);
    kd.assign(count, Color(0));
    glossy.assign(count, 0);
    wo.assign(count, V3f(0));
    material.assign(count, -1);
    instance.assign(count, -1);
    diffuse.assign(count, 0);
  }
  size_t size() const { return p.size(); }
  // Point j of this buffer becomes point i of `from` (every field above).
  void copy_point(size_t j, const GBuffer& from, size_t i) {
    p[j] = from.p[i], n[j] = from.n[i], ng[j] = from.ng[i], footprint[j] = from.footprint[i];
    kd[j] = from.kd[i], diffuse[j] = from.diffuse[i], glossy[j] = from.glossy[i];
    wo[j] = from.wo[i], material[j] = from.material[i], instance[j] = from.instance[i];
  }
  size_t index(int x, int y, int s = 0) const {
    return (size_t(y - y0) * size_t(width) + size_t(x)) * size_t(spp) + size_t(s);
  }
};

}  // namespace trc
