#include "cache/secondary_cache.h"

#include <algorithm>

#include "cache/interpolation.h"
#include "renderer/core/parallel.h"
#include "renderer/core/sampler.h"

namespace trc {

void SecondaryCache::index(const Imath::Box3f& scene_bounds) {
  bounds_ = scene_bounds;
  if (bounds_.isEmpty()) bounds_ = Imath::Box3f(V3f(-1), V3f(1));
  float diag = (bounds_.max - bounds_.min).length();
  // Room for points on the boundary, and rounding.
  V3f pad = (bounds_.max - bounds_.min) * 0.01f + V3f(1e-4f * diag + 1e-6f);
  bounds_.min -= pad;
  bounds_.max += pad;
  store_ = std::make_unique<RecordStore>(bounds_, a_);
  lives_.clear();
  grid_ = RecordGrid(bounds_, min_fraction_ * diag);
}

void SecondaryCache::reset(const Imath::Box3f& scene_bounds, const SecondaryParams& p,
                           bool keep_hits) {
  a_ = p.a;
  min_fraction_ = p.min_radius;
  keep_hits_ = keep_hits;
  Imath::Box3f b = scene_bounds.isEmpty() ? Imath::Box3f(V3f(-1), V3f(1)) : scene_bounds;
  float diag = (b.max - b.min).length();
  // The clamps bound the reach a R, as the primary records' pixel clamps do.
  r_min_ = p.min_radius * diag / a_;
  r_max_ = std::max(r_min_, p.max_radius * diag / a_);
  index(scene_bounds);
  pending_.clear();
}

void SecondaryCache::add(const IrradianceRecord& r, SecondaryLife&& life) {
  uint32_t id = store_->add(r);
  // Its reach as inserted: neighbour clamping only shrinks it later, so the
  // grid's lists stay a superset; they keep insertion order, the sums' order.
  grid_.insert(id, (*store_)[id].p, a_ * (*store_)[id].R);
  if (lives_.size() <= id) lives_.resize(size_t(id) + 1);
  lives_[id] = std::move(life);
}

void SecondaryCache::carry(const Imath::Box3f& scene_bounds, const Keep& keep) {
  if (!store_) return;
  std::unique_ptr<RecordStore> old = std::move(store_);
  std::vector<SecondaryLife> old_lives = std::move(lives_);
  std::vector<char> kept(old->id_bound(), 0);
  parallel_for(old->id_bound(), [&](size_t id) {
    if (old->alive(uint32_t(id)) && id < old_lives.size())
      kept[id] = keep((*old)[uint32_t(id)], old_lives[id]);
  });
  index(scene_bounds);
  for (uint32_t id = 0; id < old->id_bound(); ++id) {
    if (!old->alive(id)) continue;
    if (!kept[id]) {
      ++stats_.ended;
      continue;
    }
    // Inserted as they were: no clamping again, the neighbourhood was settled.
    uint32_t nid = store_->id_bound();
    store_->insert_at(nid, (*old)[id]);
    grid_.insert(nid, (*old)[id].p, a_ * (*old)[id].R);
    lives_.push_back(std::move(old_lives[id]));
    ++stats_.carried;
  }
}

SecondaryCache::View SecondaryCache::view(uint64_t key) const {
  View v;
  v.key_ = key;
  return v;
}

namespace {
// Ward's weighted sum: one candidate record.
inline void accumulate(const IrradianceRecord& r, const V3f& p, const V3f& n, float a, Color& sum,
                       float& weight) {
  float reach = a * r.R;
  if ((p - r.p).length2() >= reach * reach) return;  // cheap first: most candidates fail here
  float w;
  if (!record_weight(r, p, n, a, w)) return;
  sum += extrapolate(r, p, n) * w;
  weight += w;
}
}  // namespace

Color SecondaryCache::irradiance(View& v, const V3f& p, const V3f& n, const V3f& ng, int instance,
                                 int frame, uint64_t salt, const Make& make, uint64_t& rays) const {
  ++v.lookups_;
  Color sum(0);
  float weight = 0;
  grid_.query(p, [&](uint32_t id) { accumulate((*store_)[id], p, n, a_, sum, weight); });
  for (const IrradianceRecord& r : v.local_) accumulate(r, p, n, a_, sum, weight);
  if (weight > 0.f) return sum / weight;
  uint64_t made_rays = 0;
  SecondaryLife life;
  life.key = hash_key(v.key_ ^ 0x7365636f6e64ull, salt);  // "second"
  life.instance = instance;
  life.born = frame;
  IrradianceRecord r = make(p, n, ng, life.key, made_rays, keep_hits_ ? &life.hits : nullptr);
  v.rays_ += made_rays;
  rays += made_rays;
  v.local_.push_back(r);
  v.lives_.push_back(std::move(life));
  return r.E;
}

uint64_t SecondaryCache::hit_bytes() const {
  uint64_t b = 0;
  for (const SecondaryLife& l : lives_) b += l.hits.bytes();
  return b;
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
    for (size_t i = 0; i < v.local_.size(); ++i) {
      const IrradianceRecord& r = v.local_[i];
      ++stats_.made;
      if (covered(*store_, r.p, r.n)) continue;  // an earlier view made one here
      add(r, std::move(v.lives_[i]));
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
