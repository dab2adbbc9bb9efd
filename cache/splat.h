// Radiance cache splatting (Gautron et al. 2005; the paper's GPU path) on the
// CPU: each record's sphere of influence is bounded on screen by a rectangle;
// every pixel inside evaluates the record's weight against the G-buffer and
// accumulates w c_K(p) and w, where c_K is the record's contribution there
// (extrapolated irradiance, or outgoing glossy radiance: the per-pixel dot
// product). The image is their ratio. Pixels left with no weight are where
// records are missing; each record counts the pixels it touched (its
// coverage, the paper's occlusion query).
//
// Work is split by screen tiles, each summing its records in ascending id, so
// the result is independent of the thread count and equal to the octree
// gather's bit for bit. A G-buffer of camera samples (spp > 1, a strip of
// rows) is splatted the same way: a sample inside a record's sphere projects
// inside the record's rectangle, so every sample of a pixel in it is tested.
#pragma once

#include <atomic>
#include <functional>
#include <vector>

#include "cache/gbuffer.h"
#include "cache/weighting.h"
#include "renderer/core/parallel.h"
#include "renderer/render/camera.h"

namespace trc {

struct SplatResult {
  std::vector<Color> value;         // per pixel, the interpolated contribution
  std::vector<float> weight;        // per pixel, sum of weights (0: not covered)
  std::vector<uint32_t> strongest;  // per pixel, id of the heaviest record
};

// Screen rectangle [x0, x1) x [y0, y1) that bounds the sphere (c, r); false when empty.
bool splat_bounds(const Camera& cam, const V3f& c, float r, int& x0, int& y0, int& x1, int& y1);

// Splats the live records of `store` over the pixels where mask is set.
// contrib(record, pixel) is the record's value at a G-buffer pixel; null for
// weights only. `coverage` (may be null) receives pixels touched per record id.
template <class Store, class Contrib>
SplatResult splat(const Store& store, const Camera& cam, const GBuffer& gb,
                  const std::vector<uint8_t>& mask, const Contrib* contrib,
                  std::vector<uint32_t>* coverage) {
  const int tile = 16;  // tiles of the strip, rows from gb.y0
  int tx = (gb.width + tile - 1) / tile, ty = (gb.height + tile - 1) / tile;
  const int row_end = gb.y0 + gb.height;
  struct Rect {
    uint32_t id;
    int x0, y0, x1, y1;
  };
  // Bin records into the tiles their rectangles overlap, in ascending id.
  std::vector<std::vector<Rect>> bins(size_t(tx) * size_t(ty));
  float a = store.accuracy();
  for (uint32_t id = 0; id < store.id_bound(); ++id) {
    if (!store.alive(id)) continue;
    Rect r{id, 0, 0, 0, 0};
    if (!splat_bounds(cam, store[id].p, a * store[id].R, r.x0, r.y0, r.x1, r.y1)) continue;
    r.y0 = std::max(r.y0, gb.y0), r.y1 = std::min(r.y1, row_end);
    if (r.y0 >= r.y1) continue;
    for (int by = (r.y0 - gb.y0) / tile; by <= (r.y1 - 1 - gb.y0) / tile; ++by)
      for (int bx = r.x0 / tile; bx <= (r.x1 - 1) / tile; ++bx)
        bins[size_t(by * tx + bx)].push_back(r);
  }
  SplatResult out;
  out.weight.assign(gb.size(), 0.f);
  bool shade = contrib != nullptr;
  if (shade) {
    out.value.assign(gb.size(), Color(0));
    out.strongest.assign(gb.size(), 0);
  }
  std::vector<Color> sum(shade ? gb.size() : 0, Color(0));
  std::vector<float> best(shade ? gb.size() : 0, 0.f);
  std::vector<std::atomic<uint32_t>> touched_by(store.id_bound());
  parallel_for(bins.size(), [&](size_t b) {
    int bx = int(b % size_t(tx)) * tile, by = gb.y0 + int(b / size_t(tx)) * tile;
    for (const Rect& r : bins[b]) {
      const auto& rec = store[r.id];
      uint32_t touched = 0;
      for (int y = std::max(by, r.y0); y < std::min(by + tile, r.y1); ++y)
        for (int x = std::max(bx, r.x0); x < std::min(bx + tile, r.x1); ++x)
          for (int s = 0; s < gb.spp; ++s) {
            size_t i = gb.index(x, y, s);
            if (!mask[i]) continue;
            float w;
            if (!record_weight(rec, gb.p[i], gb.n[i], a, w)) continue;
            out.weight[i] += w;
            ++touched;
            if (!shade) continue;
            sum[i] += (*contrib)(rec, i) * w;
            if (w > best[i]) best[i] = w, out.strongest[i] = r.id;
          }
      touched_by[r.id] += touched;
    }
  });
  if (shade)
    for (size_t i = 0; i < gb.size(); ++i)
      if (out.weight[i] > 0) out.value[i] = sum[i] / out.weight[i];
  if (coverage) {
    coverage->resize(store.id_bound());
    for (uint32_t id = 0; id < store.id_bound(); ++id) (*coverage)[id] = touched_by[id];
  }
  return out;
}

// Sum of weights per pixel only (placement's zero-weight test).
template <class Store>
std::vector<float> splat_weights(const Store& store, const Camera& cam, const GBuffer& gb,
                                 const std::vector<uint8_t>& mask) {
  using Rec = typename Store::Record;
  using None = Color (*)(const Rec&, size_t);
  return splat(store, cam, gb, mask, static_cast<const None*>(nullptr), nullptr).weight;
}

// Placement's coverage from the splat: the pixels it leaves at zero weight
// (the paper's way of finding where records are missing).
template <class Store>
std::function<std::vector<char>(const Store&, const std::vector<size_t>&)> splat_coverage(
    const Camera& cam, const GBuffer& gb, const std::vector<uint8_t>& mask) {
  return [&cam, &gb, &mask](const Store& store, const std::vector<size_t>& pixels) {
    std::vector<float> w = splat_weights(store, cam, gb, mask);
    std::vector<char> out(pixels.size());
    for (size_t i = 0; i < pixels.size(); ++i) out[i] = w[pixels[i]] > 0.f;
    return out;
  };
}

}  // namespace trc
