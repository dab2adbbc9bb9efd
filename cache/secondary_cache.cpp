#include "cache/secondary_cache.h"

#include <algorithm>

#include "cache/interpolation.h"
#include "renderer/core/sampler.h"

namespace trc {

void SecondaryCache::reset(const Imath::Box3f& scene_bounds, const SecondaryParams& p) {
  bounds_ = scene_bounds;
  if (bounds_.isEmpty()) bounds_ = Imath::Box3f(V3f(-1), V3f(1));
  float diag = (bounds_.max - bounds_.min).length();
  a_ = p.a;
  // The clamps bound the reach a R, as the primary records' pixel clamps do.
  r_min_ = p.min_radius * diag / a_;
  r_max_ = std::max(r_min_, p.max_radius * diag / a_);
  store_ = std::make_unique<RecordStore>(bounds_, a_);
  pending_.clear();
}

SecondaryCache::View SecondaryCache::view(uint64_t key) const {
  View v;
  v.key_ = key;
  return v;
}

Color SecondaryCache::irradiance(View& v, const V3f& p, const V3f& n, const V3f& ng, uint64_t salt,
                                 const Make& make, uint64_t& rays) const {
  ++v.lookups_;
  Interpolated shared = interpolate(*store_, p, n, v.scratch_);
  Interpolated own;
  if (v.local_) own = interpolate(*v.local_, p, n, v.scratch_);
  float w = shared.weight + own.weight;
  if (w > 0.f) return (shared.value * shared.weight + own.value * own.weight) / w;
  uint64_t made_rays = 0;
  IrradianceRecord r =
      make(p, n, ng, hash_key(v.key_ ^ 0x7365636f6e64ull, salt), made_rays);  // "second"
  v.rays_ += made_rays;
  rays += made_rays;
  Color E = r.E;
  if (!v.local_) v.local_ = std::make_unique<RecordStore>(bounds_, a_);
  v.local_->add(std::move(r));
  return E;
}

void SecondaryCache::submit(View&& v) {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_.push_back(std::move(v));
}

void SecondaryCache::commit() {
  std::vector<View> views;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    views.swap(pending_);
  }
  // Key order: the merge, like each view, depends on nothing a thread decides.
  std::sort(views.begin(), views.end(),
            [](const View& a, const View& b) { return a.key_ < b.key_; });
  for (View& v : views) {
    stats_.lookups += v.lookups_;
    stats_.rays += v.rays_;
    if (!v.local_) continue;
    for (uint32_t id = 0; id < v.local_->id_bound(); ++id) {
      if (!v.local_->alive(id)) continue;
      ++stats_.made;
      const IrradianceRecord& r = (*v.local_)[id];
      if (covered(*store_, r.p, r.n)) continue;  // an earlier view made one here
      store_->add(r);
      ++stats_.kept;
    }
  }
}

SecondaryStats SecondaryCache::take_stats() {
  SecondaryStats s = stats_;
  stats_ = SecondaryStats();
  return s;
}

}  // namespace trc
