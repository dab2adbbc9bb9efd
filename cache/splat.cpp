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

namespace {

// The rasterizer: bins, then tiles in parallel. `coverage` may be null (weights only).
SplatResult splat(const RecordStore& store, const Camera& cam, const GBuffer& gb, bool shade,
                  std::vector<uint32_t>* coverage_out) {
  const int tile = 16;
  int tx = (gb.width + tile - 1) / tile, ty = (gb.height + tile - 1) / tile;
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
    for (int by = r.y0 / tile; by <= (r.y1 - 1) / tile; ++by)
      for (int bx = r.x0 / tile; bx <= (r.x1 - 1) / tile; ++bx) bins[size_t(by * tx + bx)].push_back(r);
  }
  SplatResult out;
  out.weight.assign(gb.size(), 0.f);
  if (shade) {
    out.E.assign(gb.size(), Color(0));
    out.strongest.assign(gb.size(), 0);
  }
  std::vector<Color> sum(shade ? gb.size() : 0, Color(0));
  std::vector<float> best(shade ? gb.size() : 0, 0.f);
  std::vector<std::atomic<uint32_t>> coverage(store.id_bound());
  parallel_for(bins.size(), [&](size_t b) {
    int bx = int(b % size_t(tx)) * tile, by = int(b / size_t(tx)) * tile;
    for (const Rect& r : bins[b]) {
      const IrradianceRecord& rec = store[r.id];
      uint32_t touched = 0;
      for (int y = std::max(by, r.y0); y < std::min(by + tile, r.y1); ++y)
        for (int x = std::max(bx, r.x0); x < std::min(bx + tile, r.x1); ++x) {
          size_t i = size_t(y) * size_t(gb.width) + size_t(x);
          if (!gb.diffuse[i]) continue;
          float w;
          if (!record_weight(rec, gb.p[i], gb.n[i], a, w)) continue;
          out.weight[i] += w;
          ++touched;
          if (!shade) continue;
          sum[i] += extrapolate(rec, gb.p[i], gb.n[i]) * w;
          if (w > best[i]) best[i] = w, out.strongest[i] = r.id;
        }
      coverage[r.id] += touched;
    }
  });
  if (shade)
    for (size_t i = 0; i < gb.size(); ++i)
      if (out.weight[i] > 0) out.E[i] = sum[i] / out.weight[i];
  if (coverage_out) {
    coverage_out->resize(store.id_bound());
    for (uint32_t id = 0; id < store.id_bound(); ++id) (*coverage_out)[id] = coverage[id];
  }
  return out;
}

}  // namespace

SplatResult splat_records(RecordStore& store, const Camera& cam, const GBuffer& gb) {
  std::vector<uint32_t> coverage;
  SplatResult out = splat(store, cam, gb, true, &coverage);
  for (uint32_t id = 0; id < store.id_bound(); ++id)
    if (store.alive(id)) store.at(id).coverage = coverage[id];
  return out;
}

std::vector<float> splat_weights(const RecordStore& store, const Camera& cam, const GBuffer& gb) {
  return splat(store, cam, gb, false, nullptr).weight;
}

}  // namespace trc
