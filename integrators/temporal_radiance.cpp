// The radiance half of the temporal cache: radiance records (glossy lobes)
// kept across frames with the same policy as irradiance records
// (temporal_cache.cpp): E(t_K + 1) becomes the coefficients at t_K + 1, from
// the reprojected hits projected on the HSH basis; tau is the bounded eq. 21
// variant on the coefficients' luminance; a replacement takes its
// predecessor's samples at the same location; a record that covered no pixel
// is deleted; interpolated mode keeps every version for the cache file.
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>

#include "cache/hsh_projection.h"
#include "cache/splat.h"
#include "integrators/reprojected_hits.h"
#include "integrators/temporal_cache.h"
#include "renderer/core/parallel.h"

namespace trc {

std::vector<Color> TemporalCacheIntegrator::estimate_next_radiance(
    const FrameContext& next, const RadianceRecord& r, const HemisphereSamples& hits, uint64_t key,
    const FrameChange* change) const {
  // A hit that came nearer covers its footprint, as for irradiance: with one
  // cell per hit, a plate sliding toward the records was predicted no better
  // than constant light (coefficients 14.8 % off, constant 15.3 %, footprints
  // 8.0 %: TemporalRadiance.ReprojectionFollowsAPlateMovingAcrossTheLobe); on
  // glossy_box, whose changes are small, both are within 0.1 % of the constant
  // and give the same image (docs/benchmarks.md).
  return project_hsh(reproject_hits(next, r.p, r.n, hits, key, change, false, true), r.order)
      .lambda;
}

void TemporalCacheIntegrator::close_radiance_version(uint32_t id, int end) {
  if (id >= ropen_.size() || ropen_[id] < 0) return;
  RadianceVersion& v = rversions_[size_t(ropen_[id])];
  v.end = end;
  // No successor: in interpolated mode no temporal gradient (as for irradiance).
  v.g_lambda =
      t_.gradients == TemporalGradients::Interpolated ? std::vector<Color>() : rlife_[id].g;
  ropen_[id] = -1;
}

void TemporalCacheIntegrator::recheck_radiance(const FrameContext& ctx) {
  std::vector<uint32_t> due;
  for (uint32_t id = 0; id < rstore_->id_bound(); ++id)
    if (rstore_->alive(id) &&
        check_due(rlife_[id].born, rlife_[id].next_check, rlife_[id].lights_since, ctx.frame))
      due.push_back(id);
  // Every hit's direct light estimated again with its own samples (no
  // shortcut since birth: radiance records are few): unchanged light gives
  // the same coefficients.
  std::vector<std::vector<Color>> now(due.size());
  parallel_for(due.size(), [&](size_t i) {
    const RadianceLife& l = rlife_[due[i]];
    now[i] =
        project_hsh(reproject_hits(ctx, l.base.p, l.base.n, l.hits, l.key, nullptr, false, true),
                    l.base.order)
            .lambda;
  });
  for (size_t i = 0; i < due.size(); ++i) {
    RadianceLife& l = rlife_[due[i]];
    int age = ctx.frame - l.born;
    // As for irradiance lives (cache/temporal.h).
    int span = recheck_span(l.born, l.lights_since, l.change_began, ctx.frame);
    Recheck rc = recheck_life(std::abs(radiance_temporal_ratio(l.check_lambda0, now[i]) - 1.f), age,
                              t_.a_t, t_.delta_max, false, span);
    ++rstats_.rechecks;
    l.lifespan = rc.lifespan;  // ended: step 2 replaces it now
    l.next_check = rc.next_check;
    l.lights_since = lights_mark();
    if (rc.ended) {
      ++rstats_.recheck_ended;
    } else {
      l.tau = rc.tau;
      // Extrapolated mode: the coefficients' rate over the whole age.
      if (t_.gradients == TemporalGradients::Extrapolated) {
        l.g.resize(now[i].size());
        for (size_t k = 0; k < l.g.size(); ++k)
          l.g[k] = (now[i][k] - l.check_lambda0[k]) / float(span);
      }
    }
    if (l.next_check == 0) l.hits = HemisphereSamples();
  }
}

void TemporalCacheIntegrator::advance_radiance(const FrameContext& ctx, const FrameChange& change) {
  auto t0 = std::chrono::steady_clock::now();
  rstats_ = {};
  bool recording = t_.gradients == TemporalGradients::Interpolated;
  bool keep = t_.delta_max > 1;
  std::atomic<uint64_t> rays{0};

  // 1. The coefficients at t_K + 1 of last frame's records.
  std::vector<uint32_t> pending;
  for (uint32_t id = 0; id < rstore_->id_bound(); ++id)
    if (rstore_->alive(id) && !rlife_[id].estimated && rlife_[id].born == ctx.frame - 1)
      pending.push_back(id);
  for (uint32_t id : pending) rstats_.hit_bytes_peak += rlife_[id].hits.hit_bytes();
  std::vector<std::vector<Color>> l0(pending.size()), l1(pending.size());
  parallel_for(pending.size(), [&](size_t i) {
    const RadianceLife& l = rlife_[pending[i]];
    l1[i] = estimate_next_radiance(ctx, l.base, l.hits, l.key, &change);
    l0[i] = project_hsh(l.hits, l.base.order).lambda;  // on the kept grid, like l1
  });
  for (size_t i = 0; i < pending.size(); ++i) {
    RadianceLife& l = rlife_[pending[i]];
    l.tau = radiance_temporal_ratio(l0[i], l1[i]);  // per channel
    l.lifespan = lifespan(l.tau, t_.a_t, t_.delta_max);
    l.estimated = true;
    if (t_.gradients != TemporalGradients::None && std::isfinite(l.tau)) {
      l.g.resize(l0[i].size());
      for (size_t k = 0; k < l.g.size(); ++k) l.g[k] = l1[i][k] - l0[i][k];
    }
    if (t_.recheck && l.lifespan > 2) {  // kept, coarse, for the re-check at age 2
      l.hits = coarse_grid(l.hits);
      l.check_lambda0 = project_hsh(l.hits, l.base.order).lambda;
      l.next_check = 2;
      l.lights_since = lights_mark();
    } else {
      l.hits = HemisphereSamples();
    }
    ++rstats_.estimated;
  }
  if (t_.recheck && t_.delta_max > 2) recheck_radiance(ctx);

  // 2. Ends of life: replaced where they were seen, else deleted.
  std::vector<uint32_t> replace;
  for (uint32_t id = 0; id < rstore_->id_bound(); ++id) {
    if (!rstore_->alive(id) || ctx.frame - rlife_[id].born < rlife_[id].lifespan) continue;
    if ((*rstore_)[id].coverage > 0 && location_visible(ctx, (*rstore_)[id].p, (*rstore_)[id].n)) {
      replace.push_back(id);
    } else {
      close_radiance_version(id, ctx.frame);
      rstore_->remove(id);
      rlife_[id].hits = HemisphereSamples();
      rlife_[id].next_check = 0;
      ++rstats_.deleted;
    }
  }
  std::vector<RadianceRecord> fresh(replace.size());
  std::vector<HemisphereSamples> fresh_hits(replace.size());
  hit_budget_.set_held(kept_hit_bytes());  // as for the irradiance records
  for (size_t i = 0; i < replace.size(); ++i) reserve_hits(ctx);
  in_batches(replace.size(), [&](size_t i) {
    const RadianceLife& l = rlife_[replace[i]];
    uint64_t local = 0;
    fresh[i] = compute_radiance_record(ctx, l.base.p, l.base.n, l.ng, l.footprint, l.key, local,
                                       keep ? &fresh_hits[i] : nullptr);
    fresh[i].R = std::min(fresh[i].R, (*rstore_)[replace[i]].R);  // see the irradiance replacement
    rays += local;
  });
  for (size_t i = 0; i < replace.size(); ++i) {
    uint32_t id = replace[i];
    if (recording && ropen_[id] >= 0) {
      int64_t vi = ropen_[id];
      close_radiance_version(id, ctx.frame);
      RadianceVersion& v = rversions_[size_t(vi)];  // interpolated: from K to its replacement L
      float dt = float(ctx.frame - v.born);
      v.g_lambda.resize(fresh[i].lambda.size());
      for (size_t k = 0; k < v.g_lambda.size(); ++k)
        v.g_lambda[k] = (fresh[i].lambda[k] - v.record.lambda[k]) / dt;
    }
    RadianceLife l;
    l.born = ctx.frame;
    l.lifespan = t_.delta_max;
    l.ng = rlife_[id].ng;
    l.footprint = rlife_[id].footprint;
    l.key = rlife_[id].key;
    l.base = fresh[i];
    l.hits = std::move(fresh_hits[i]);
    rstore_->replace(id, fresh[i]);
    rlife_[id] = std::move(l);
    if (recording) {
      ropen_[id] = int64_t(rversions_.size());
      RadianceVersion v;
      v.slot = id;
      v.born = ctx.frame;
      v.end = ctx.frame + 1;
      v.record = fresh[i];
      v.replaces = true;
      rversions_.push_back(std::move(v));
    }
    ++rstats_.replaced;
  }

  // 3. New records where no radiance record covers a glossy pixel.
  std::mutex stash_mutex;
  std::map<size_t, HemisphereSamples> stash;
  using Q = Placement<RadianceStore>;
  Q::Make make = [&](size_t pixel, RadianceRecord& out) {
    reserve_hits(ctx);
    uint64_t local = 0;
    HemisphereSamples hs;
    uint64_t key = radiance_record_key(ctx, pixel);
    out = compute_radiance_record(ctx, gb_.p[pixel], gb_.n[pixel], gb_.ng[pixel],
                                  gb_.footprint[pixel], key, local, keep ? &hs : nullptr);
    rays += local;
    std::lock_guard<std::mutex> lock(stash_mutex);
    stash[pixel] = std::move(hs);
    return true;
  };
  Q::Inserted inserted = [&](size_t pixel, uint32_t id) {
    if (rlife_.size() <= id) rlife_.resize(size_t(id) + 1);
    RadianceLife l;
    l.born = ctx.frame;
    l.lifespan = t_.delta_max;
    l.ng = gb_.ng[pixel];
    l.footprint = gb_.footprint[pixel];
    l.key = radiance_record_key(ctx, pixel);
    l.base = (*rstore_)[id];
    l.hits = std::move(stash[pixel]);
    rlife_[id] = std::move(l);
    if (recording) {
      if (ropen_.size() <= id) ropen_.resize(size_t(id) + 1, -1);
      ropen_[id] = int64_t(rversions_.size());
      RadianceVersion v;
      v.slot = id;
      v.born = ctx.frame;
      v.end = ctx.frame + 1;
      v.record = (*rstore_)[id];
      rversions_.push_back(std::move(v));
    }
  };
  Q::Coverage coverage = coverage_fn<RadianceStore>(ctx, gb_.glossy);
  Q::BatchDone merge = [&] { secondary_.commit(); };
  rplacement_ = Q::place(*rstore_, gb_, gb_.glossy, make, coverage, inserted, merge,
                         t_.delta_max == 1, 32, 32, p_.secondary.on);
  rstats_.created = rplacement_.created;

  // 4. Every record's coefficients extrapolated to this frame (eq. 14 per coefficient).
  for (uint32_t id = 0; id < rstore_->id_bound(); ++id) {
    if (!rstore_->alive(id)) continue;
    const RadianceLife& l = rlife_[id];
    float age = float(ctx.frame - l.born);
    if (age > 0) ++rstats_.reused;
    RadianceRecord& r = rstore_->at(id);
    for (size_t k = 0; k < r.lambda.size(); ++k)
      r.lambda[k] = l.base.lambda[k] + (k < l.g.size() ? l.g[k] * age : Color(0));
  }
  record_rays_ += rays;
  rstats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rrecord_seconds_ = rstats_.seconds;
}

void TemporalCacheIntegrator::load_radiance_versions(const FrameContext& ctx) {
  rlife_.clear();
  rstats_ = {};
  for (const RadianceVersion& v : rversions_) {
    if (v.born > ctx.frame || ctx.frame >= v.end) continue;
    rstore_->insert_at(v.slot, v.at(ctx.frame));
    if (rlife_.size() <= v.slot) rlife_.resize(size_t(v.slot) + 1);
    rlife_[v.slot].born = v.born;
    rlife_[v.slot].lifespan = v.end - v.born;
    if (v.born != ctx.frame)
      ++rstats_.reused;
    else if (v.replaces)
      ++rstats_.replaced;
    else
      ++rstats_.created;
  }
  rplacement_ = PlacementStats();
  rplacement_.created = rstats_.created;
}

}  // namespace trc
