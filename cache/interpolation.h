// A record kind's value at a point from the records in S(p) (paper eq. 1),
// through the octree. Contributions are summed in ascending record id, the
// order the splat rasterizer uses, so both gathers give the same bits.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

#include "cache/gbuffer.h"
#include "cache/record_store.h"
#include "cache/weighting.h"
#include "renderer/core/parallel.h"

namespace trc {

struct Interpolated {
  Color value{0};
  float weight = 0;        // sum of weights; 0 when S(p) is empty
  int count = 0;           // records in S(p)
  uint32_t strongest = 0;  // id of the record with the largest weight (debug views)
};

// The weighted mean of contrib over the (id, weight) pairs of `scratch`, in
// ascending id.
template <class Store, class Contrib>
Interpolated weighted_sum(const Store& store, const Contrib& contrib,
                          std::vector<std::pair<uint32_t, float>>& scratch) {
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

// A value at (p, n) for a point S(p) left empty: a sliver of surface between
// pixel centres (a ceiling's front edge seen by half a pixel) that no record
// reaches. The records whose error there is below `widen` a, weighted as in
// S(p); `reach` bounds how far their spheres' edges may lie (the largest a R
// a record near p can have). Empty when none is that near.
template <class Store, class Contrib>
Interpolated interpolate_widened(const Store& store, const V3f& p, const V3f& n, float reach,
                                 float widen, const Contrib& contrib,
                                 std::vector<std::pair<uint32_t, float>>& scratch) {
  scratch.clear();
  float a = widen * store.accuracy();
  store.octree().query_sphere(p, reach, [&](uint32_t id) {
    float w;
    if (record_weight(store[id], p, n, a, w)) scratch.emplace_back(id, w);
  });
  return weighted_sum(store, contrib, scratch);
}

// contrib(record) is the record's value at (p, n); `scratch` avoids allocation.
// S(p) itself: no reach past the spheres (query_sphere with r = 0 is query),
// the store's own a.
template <class Store, class Contrib>
Interpolated interpolate(const Store& store, const V3f& p, const V3f& n, const Contrib& contrib,
                         std::vector<std::pair<uint32_t, float>>& scratch) {
  return interpolate_widened(store, p, n, 0.f, 1.f, contrib, scratch);
}

// Irradiance at (p, n) with the records' gradients.
inline Interpolated interpolate(const RecordStore& store, const V3f& p, const V3f& n,
                                std::vector<std::pair<uint32_t, float>>& scratch) {
  return interpolate(
      store, p, n, [&](const IrradianceRecord& r) { return extrapolate(r, p, n); }, scratch);
}

inline Interpolated interpolate_widened(const RecordStore& store, const V3f& p, const V3f& n,
                                        float reach, float widen,
                                        std::vector<std::pair<uint32_t, float>>& scratch) {
  return interpolate_widened(
      store, p, n, reach, widen, [&](const IrradianceRecord& r) { return extrapolate(r, p, n); },
      scratch);
}

// The records that may hold any of a group of points close together (a
// pixel's samples): one octree query for the group's bounding sphere, then
// each point's S(p) from that list. The weight test decides which records a
// point takes and the sums run in id order, so each point gets the records,
// weights and bits of interpolate() through the octree (the list holds every
// record the octree would give any of the points), for one traversal per
// pixel instead of one per sample. A group that spans surfaces far apart (a
// silhouette pixel) may find too many: then each point queries the octree.
class RecordCandidates {
 public:
  static constexpr size_t kMax = 256;
  // The points p[first + k], k < count, where mask is set.
  template <class Store>
  void find(const Store& store, const std::vector<V3f>& p, const std::vector<uint8_t>& mask,
            size_t first, size_t count) {
    ids_.clear();
    all_ = false;
    V3f lo(INFINITY), hi(-INFINITY);
    for (size_t i = first; i < first + count; ++i)
      if (mask[i]) {
        lo = V3f(std::min(lo.x, p[i].x), std::min(lo.y, p[i].y), std::min(lo.z, p[i].z));
        hi = V3f(std::max(hi.x, p[i].x), std::max(hi.y, p[i].y), std::max(hi.z, p[i].z));
      }
    if (!(lo.x <= hi.x)) return;  // no point: nothing to find
    V3f c = 0.5f * (lo + hi);
    // Grown past float rounding of the centre and of the distances.
    float scale = std::max({std::abs(c.x), std::abs(c.y), std::abs(c.z), 1.f});
    float r = 0.5f * (hi - lo).length() * (1.f + 1e-4f) + 1e-5f * scale;
    store.octree().query_sphere(c, r, [&](uint32_t id) {
      if (ids_.size() <= kMax) ids_.push_back(id);
    });
    all_ = ids_.size() > kMax;
  }
  // interpolate() at (p, n), a point of the group.
  template <class Store, class Contrib>
  Interpolated interpolate(const Store& store, const V3f& p, const V3f& n, const Contrib& contrib,
                           std::vector<std::pair<uint32_t, float>>& scratch) const {
    if (all_) return trc::interpolate(store, p, n, contrib, scratch);
    scratch.clear();
    float a = store.accuracy(), w;
    for (uint32_t id : ids_)
      if (record_weight(store[id], p, n, a, w)) scratch.emplace_back(id, w);
    return weighted_sum(store, contrib, scratch);
  }
  Interpolated interpolate(const RecordStore& store, const V3f& p, const V3f& n,
                           std::vector<std::pair<uint32_t, float>>& scratch) const {
    return interpolate(
        store, p, n, [&](const IrradianceRecord& r) { return extrapolate(r, p, n); }, scratch);
  }
  bool queries_each_point() const { return all_; }

 private:
  std::vector<uint32_t> ids_;
  bool all_ = false;
};

// True when S(p) is not empty (placement's coverage test), for any record kind.
template <class Store>
bool covered(const Store& store, const V3f& p, const V3f& n) {
  float a = store.accuracy(), w;
  return store.octree().any(p, [&](uint32_t id) { return record_weight(store[id], p, n, a, w); });
}

// Each record's coverage (pixels of `mask` whose S(p) holds it) from the
// weights alone: for frames that are not shaded (the temporal record pass).
template <class Store>
void count_coverage_by_weight(Store& store, const GBuffer& gb, const std::vector<uint8_t>& mask) {
  using Rec = typename Store::Record;
  std::vector<std::atomic<uint32_t>> cov(store.id_bound());
  parallel_for(size_t(gb.height), [&](size_t y) {
    std::vector<std::pair<uint32_t, float>> scratch;
    for (int x = 0; x < gb.width; ++x) {
      size_t i = size_t(y) * size_t(gb.width) + size_t(x);
      if (!mask[i]) continue;
      interpolate(
          store, gb.p[i], gb.n[i], [](const Rec&) { return Color(0); }, scratch);
      for (const auto& [id, w] : scratch) ++cov[id];
    }
  });
  for (uint32_t id = 0; id < store.id_bound(); ++id)
    if (store.alive(id)) store.at(id).coverage = cov[id];
}

}  // namespace trc
