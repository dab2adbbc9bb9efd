// Irradiance at a point from the records in S(p) (paper eq. 1), through the
// octree. Contributions are summed in ascending record id, the order the
// splat rasterizer uses, so both gathers give the same bits.
#pragma once

#include <vector>

#include "cache/record_store.h"
#include "cache/weighting.h"

namespace trc {

struct Interpolated {
  Color E{0};
  float weight = 0;       // sum of weights; 0 when S(p) is empty
  int count = 0;          // records in S(p)
  uint32_t strongest = 0; // id of the record with the largest weight (debug views)
};

// `scratch` is reused between calls to avoid allocation.
Interpolated interpolate(const RecordStore& store, const V3f& p, const V3f& n,
                         std::vector<std::pair<uint32_t, float>>& scratch);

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
