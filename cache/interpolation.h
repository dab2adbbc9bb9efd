// A record kind's value at a point from the records in S(p) (paper eq. 1),
// through the octree. Contributions are summed in ascending record id, the
// order the splat rasterizer uses, so both gathers give the same bits.
#pragma once

#include <algorithm>
#include <vector>

#include "cache/record_store.h"
#include "cache/weighting.h"

namespace trc {

struct Interpolated {
  Color value{0};
  float weight = 0;       // sum of weights; 0 when S(p) is empty
  int count = 0;          // records in S(p)
  uint32_t strongest = 0; // id of the record with the largest weight (debug views)
};

// contrib(record) is the record's value at (p, n); `scratch` avoids allocation.
template <class Store, class Contrib>
Interpolated interpolate(const Store& store, const V3f& p, const V3f& n, const Contrib& contrib,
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
    sum += contrib(store[id]) * w;
    out.weight += w;
    if (w > best) best = w, out.strongest = id;
  }
  out.count = int(scratch.size());
  if (out.weight > 0) out.value = sum / out.weight;
  return out;
}

// Irradiance at (p, n) with the records' gradients.
inline Interpolated interpolate(const RecordStore& store, const V3f& p, const V3f& n,
                                std::vector<std::pair<uint32_t, float>>& scratch) {
  return interpolate(store, p, n, [&](const IrradianceRecord& r) { return extrapolate(r, p, n); }, scratch);
}

// True when S(p) is not empty (placement's coverage test), for any record kind.
template <class Store>
bool covered(const Store& store, const V3f& p, const V3f& n) {
  bool any = false;
  float a = store.accuracy(), w;
  store.octree().query(p, [&](uint32_t id) {
    if (!any && record_weight(store[id], p, n, a, w)) any = true;
  });
  return any;
}

}  // namespace trc
