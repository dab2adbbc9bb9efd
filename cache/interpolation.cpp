#include "cache/interpolation.h"

#include <algorithm>

#include "cache/weighting.h"

namespace trc {

Interpolated interpolate(const RecordStore& store, const V3f& p, const V3f& n,
                         std::vector<std::pair<uint32_t, float>>& scratch) {
  scratch.clear();
  float a = store.accuracy();
  store.octree().query(p, [&](uint32_t id) {
    float w;
    if (record_weight(store[id], p, n, a, w)) scratch.emplace_back(id, w);
  });
  std::sort(scratch.begin(), scratch.end());
  Interpolated out;
  Color sum(0);
  float best = 0;
  for (const auto& [id, w] : scratch) {
    sum += extrapolate(store[id], p, n) * w;
    out.weight += w;
    if (w > best) best = w, out.strongest = id;
  }
  out.count = int(scratch.size());
  if (out.weight > 0) out.E = sum / out.weight;
  return out;
}

}  // namespace trc
