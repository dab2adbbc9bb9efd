#include "integrators/temporal_cache.h"

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>

#include "cache/path_reuse.h"
#include "cache/splat.h"
#include "integrators/reprojected_hits.h"
#include "renderer/core/error.h"
#include "renderer/core/files.h"
#include "renderer/core/log.h"
#include "renderer/core/parallel.h"
#include "renderer/render/direct.h"

namespace trc {

void add_trc_settings(SettingsRegistry& reg) {
  using T = SettingType;
  reg.add(
      {"/trc/a_t", T::Number, 0.05,
       "temporal cache: temporal accuracy a_t; a record lives while 1 / (|tau - 1| age) > 1 / a_t "
       "(the trc integrator also reads /ic/*)",
       1e-6, 10});
  reg.add({"/trc/delta_max", T::Int, 1000,
           "temporal cache: longest life of a record in frames, a safety bound under the "
           "re-checks (1 = per-frame caching, as ic; the paper's scenes used 5 to 20)",
           1, 100000});
  reg.add({"/trc/gradients",
           T::String,
           "interpolated",
           "temporal cache: temporal gradients: interpolated (record pass, then shading pass), "
           "extrapolated (from the E(t+1) estimate, one pass) or none (one pass)",
           -INFINITY,
           INFINITY,
           {"none", "extrapolated", "interpolated"}});
  reg.add({"/trc/cache_file", T::String, "",
           "temporal cache, interpolated: the record pass's cache file (\"\" = records.trccache "
           "beside the "
           "frames)"});
  reg.add({"/trc/radiance", T::Bool, false,
           "temporal cache: radiance records for glossy lobes (exponent <= 2 n^2, /rc/a, "
           "/rc/bands) that live "
           "across frames like the irradiance records; false traces glossy lobes, as ic"});
  reg.add({"/trc/ride", T::Bool, true,
           "temporal cache: an irradiance record born on an animated object moves with it (kept in "
           "its object space, its E(t+1) reprojected from where it is next frame); false keeps "
           "records where they were born (the paper's fixed locations)"});
  reg.add(
      {"/trc/recheck", T::Bool, true,
       "temporal cache: a record (irradiance or radiance) whose predicted life is long is "
       "re-estimated by reprojection "
       "at ages 2, 4, 8, ... (on every other row and column of its grid) and its life ends when "
       "the change measured since its birth reaches a_t (and at once where the lights start to "
       "move after it was predicted at rest, the schedule restarting there); false trusts the "
       "one-frame estimate up to delta_max"});
  reg.add({"/trc/trend", T::Bool, true,
           "temporal cache, interpolated mode with re-checks, under unchanged lights: a life is "
           "drawn as a line to its successor, so its re-checks measure how far E bent from a line "
           "and its distance from E(t_K) only up to 1.5 a_t, and every irradiance life is "
           "re-checked at age 2, then at 3, 4, 6, 9, 13, ... (1.5 times the age); false: the "
           "paper's rule (a life ends when E went a_t from E(t_K))"});
  reg.add({"/trc/change_z", T::Number, 0,
           "temporal cache: the part of an irradiance record's measured change of E that comes "
           "from gather cells where geometry moved counts only beyond this many standard errors "
           "(each such cell's change taken as independent; the cells whose hit stayed always "
           "count; not on fewer than 8 such cells): small movers crossing a few cells are the "
           "estimate's noise; 0 counts all of it (the paper). 1 made spheres' record pass 18 % "
           "faster at the same error, but lags small movers whose net cover drifts (5 % in "
           "Lifespans.SmallMoversCrossingCells...; docs/benchmarks.md)",
           0, 100});
  reg.add({"/trc/mover_cover", T::Number, 0.07,
           "temporal cache: a fixed irradiance record's life ends when the share of its "
           "irradiance weight that an animated object's bounding sphere can cover "
           "(cache/temporal.h sphere_cover) has changed by more than this since its birth: what a "
           "mover hides beyond the cells that saw it is not in the kept hits its estimates "
           "reproject; riding and radiance records are not tested; 0 never",
           0, 1});
  reg.add({"/trc/reuse_paths", T::Bool, true,
           "temporal cache: a fixed irradiance record's replacement takes from its predecessor's "
           "gather every cell none of whose rays (its path's and their shadow rays) came near "
           "an object that moved since (cache/path_reuse.h): the same rays, so the same value "
           "bit for bit, untraced; the paths are kept for lives predicted to end within 32 "
           "frames, within half of the hits' memory budget (a quarter across frames), and not "
           "with more than 8 animated instances; off where the lights changed"});
  reg.add({"/trc/cache_in", T::String, "",
           "temporal cache, interpolated: shade from this cache file instead of running the record "
           "pass"});
}

TemporalParams trc_params(const Settings& s, const Job& job) {
  TemporalParams t;
  t.a_t = float(s.get_number("/trc/a_t"));
  t.delta_max = s.get_int("/trc/delta_max");
  t.change_z = float(s.get_number("/trc/change_z"));
  t.mover_cover = float(s.get_number("/trc/mover_cover"));
  std::string g = s.get_string("/trc/gradients");
  t.gradients = g == "none"           ? TemporalGradients::None
                : g == "extrapolated" ? TemporalGradients::Extrapolated
                                      : TemporalGradients::Interpolated;
  t.cache_out = s.get_string("/trc/cache_file");
  if (t.cache_out.empty()) {
    std::string out = job.frame_path(job.frame_start);
    size_t slash = out.find_last_of('/');
    t.cache_out = (slash == std::string::npos ? std::string(".") : out.substr(0, slash)) +
                  "/records.trccache";
  }
  t.cache_in = s.get_string("/trc/cache_in");
  t.radiance = s.get_bool("/trc/radiance");
  t.ride = s.get_bool("/trc/ride");
  t.recheck = s.get_bool("/trc/recheck");
  t.reuse_paths = s.get_bool("/trc/reuse_paths");
  t.trend = s.get_bool("/trc/trend");
  return t;
}

namespace {
double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

TemporalCacheIntegrator::TemporalCacheIntegrator(const IcParams& ic, const TemporalParams& t)
    : IrradianceCacheIntegrator(ic), t_(t) {}

HemisphereIntegral TemporalCacheIntegrator::estimate_next(const FrameContext& next,
                                                          const IrradianceRecord& r, const V3f&,
                                                          const HemisphereSamples& hits,
                                                          uint64_t key, const FrameChange* change,
                                                          bool moved) const {
  return integrate_hemisphere(reproject_hits(next, r.p, r.n, hits, key, change, moved));
}

RecordPlacement TemporalCacheIntegrator::placement_of(const FrameContext& ctx, int inst) {
  return {ctx.accel->world(inst), ctx.accel->world_inverse(inst)};
}

IrradianceRecord TemporalCacheIntegrator::world_record(const FrameContext& ctx,
                                                       const Life& l) const {
  IrradianceRecord r = l.base;  // paper eq. 14: E and gradients at this frame
  float age = float(ctx.frame - l.born);
  r.E = l.base.E + l.gE * age;
  for (int c = 0; c < 3; ++c) {
    r.grad_r[c] = l.base.grad_r[c] + l.g_r[c] * age;
    r.grad_p[c] = l.base.grad_p[c] + l.g_p[c] * age;
  }
  return l.instance >= 0 ? record_to_world(r, placement_of(ctx, l.instance)) : r;
}

Color TemporalCacheIntegrator::next_irradiance(const FrameContext& next, const IrradianceRecord& r,
                                               const HemisphereSamples& hits, uint64_t key,
                                               const FrameChange& change, bool moved,
                                               GridChange* split) const {
  auto of_grid = [&](const HemisphereSamples& g) {
    if (split) *split = grid_change(hits, g);
    return hemisphere_irradiance(g);
  };
  if (!change.usable) return of_grid(reproject_hits(next, r.p, r.n, hits, key, nullptr, moved));
  if (moved) return of_grid(reproject_hits(next, r.p, r.n, hits, key, &change, true));
  for (int inst : hits.hit_instance)
    if (inst >= 0 && change.moved[size_t(inst)])
      return of_grid(reproject_hits(next, r.p, r.n, hits, key, &change));
  // Every cell stays where it was: the same sum, with the direct light of the
  // hits a mover may have shadowed (or unshadowed) estimated again.
  // The further bounces in the ratio of the direct light, as reproject_hits.
  std::vector<MovedHit> at(hits.L.size());
  Color d0(0), d1(0);
  for (size_t c = 0; c < hits.L.size(); ++c) {
    int inst = hits.hit_instance[c];
    if (inst < 0) continue;
    if (direct_kept(change, hits, c)) {
      at[c].valid = true;
      at[c].direct = hits.direct[c];
    } else {
      at[c] = direct_at_hit(next, r.p, hits, c, key);
    }
    if (!at[c].valid) continue;
    d0 += hits.direct[c];
    d1 += at[c].direct;
  }
  Color ratio = further_bounce_ratio(d0, d1), sum(0);
  for (size_t c = 0; c < hits.L.size(); ++c) {
    MovedHit m = with_further_bounces(at[c], hits.L[c], hits.direct[c], ratio);
    sum += m.valid ? with_direct(hits.L[c], hits.direct[c], m.direct) : hits.L[c];
  }
  if (split) *split = GridChange();  // no cell moved: nothing for the noise test
  return sum * (kPi / float(hits.M * hits.N));
}

void TemporalCacheIntegrator::carry_secondary(const FrameContext& ctx, const FrameChange& change) {
  // trc's rule for the secondary records, checked every frame (cheap: only
  // the hits a mover may have shadowed are estimated again): a record lives
  // while the relative change of its E since birth, from its kept hits in
  // this frame's scene, stays below a_t. One on an instance that moved ends.
  secondary_.carry(scene_bounds(ctx), [&](const IrradianceRecord& r, const SecondaryLife& l) {
    if (l.instance >= 0 && size_t(l.instance) < change.moved.size() &&
        change.moved[size_t(l.instance)])
      return false;
    if (ctx.frame - l.born >= t_.delta_max || l.hits.L.empty()) return false;
    Color next = next_irradiance(ctx, r, l.hits, l.key, change, false);
    return std::abs(temporal_ratio(r.E, next) - 1.f) < t_.a_t;  // NaN: ended
  });
}

HemisphereSamples TemporalCacheIntegrator::gather_kept(const FrameContext& ctx, const V3f& p,
                                                       const V3f& n, const V3f& ng,
                                                       uint64_t key) const {
  HemisphereSamples hs;
  uint64_t rays = 0;
  gather(ctx, p, n, ng, key, hs, rays, true);
  return hs;
}

void TemporalCacheIntegrator::reset(const FrameContext&) {
  Imath::Box3f bounds;
  for (size_t i = 0; i < gb_.size(); ++i)
    if (gb_.diffuse[i] || gb_.glossy[i]) bounds.extendBy(gb_.p[i]);
  if (!bounds.isEmpty()) {  // room for motion; records beyond go to the octree's overflow list
    V3f grow = bounds.size() * 0.25f + V3f(1e-3f);
    bounds.min -= grow;
    bounds.max += grow;
  }
  store_ = std::make_unique<RecordStore>(bounds, p_.a);
  life_.clear();
  if (p_.radiance) rstore_ = std::make_unique<RadianceStore>(bounds, p_.rc_a);
  rlife_.clear();
}

bool TemporalCacheIntegrator::location_visible(const FrameContext& ctx, const V3f& p,
                                               const V3f& n) const {
  float x, y;
  if (!ctx.camera.project(p, x, y)) return false;
  int px = int(x), py = int(y);
  if (px < 0 || py < 0 || px >= gb_.width || py >= gb_.height) return false;
  size_t i = size_t(py) * size_t(gb_.width) + size_t(px);
  if (!gb_.diffuse[i] && !gb_.glossy[i]) return false;
  // The surface seen there is the record's: within two pixel footprints (the
  // record sat at some pixel's centre), facing the same way, and the record's
  // point still on it (within a tenth of a footprint of its tangent plane).
  // A surface that moved along its normal by less than two footprints would
  // otherwise have its replacement gather from inside the object or from the
  // air: on cube_in_a_box's moving cube that made trc's indirect light darker
  // there and the RMSE 3 % worse than ic's (measured; a tolerance of half a
  // footprint does not help, a fiftieth does as well as a tenth).
  const float d = gb_.footprint[i];
  return (gb_.p[i] - p).length() <= 2.f * d + 1e-5f && gb_.n[i].dot(n) > 0.9f &&
         std::abs(gb_.ng[i].dot(gb_.p[i] - p)) <= 0.1f * d + 1e-5f;
}

void TemporalCacheIntegrator::finish_life(uint32_t id, int end, const Color& gE, const V3f* g_r,
                                          const V3f* g_p) {
  const Life& l = life_[id];
  // Every part of the life (its radius shrank between them) on one line from the record at birth.
  for (int64_t pi : l.parts) {
    RecordVersion& v = versions_[size_t(pi)];
    float age = float(v.born - l.born);
    v.gE = gE;
    v.record.E = l.base.E + gE * age;
    for (int c = 0; c < 3; ++c) {
      v.g_r[c] = g_r[c];
      v.g_p[c] = g_p[c];
      v.record.grad_r[c] = l.base.grad_r[c] + g_r[c] * age;
      v.record.grad_p[c] = l.base.grad_p[c] + g_p[c] * age;
    }
  }
  versions_[size_t(open_[id])].end = end;
  open_[id] = -1;
}

void TemporalCacheIntegrator::close_version(uint32_t id, int end) {
  if (id >= open_.size() || open_[id] < 0) return;
  const Life& l = life_[id];  // no successor: no temporal gradient of E (see the header)
  finish_life(id, end, t_.gradients == TemporalGradients::Interpolated ? Color(0) : l.gE, l.g_r,
              l.g_p);
}

void TemporalCacheIntegrator::close_at_range_end(const FrameContext& ctx) {
  // Held at its birth value, a life open at the job's last frame lags the
  // light over the frames before it (no successor to interpolate toward).
  // Instead it takes the change of E from birth to the last frame, spread
  // over its age: a life with a re-check grid measures it as a re-check does
  // (the grid reprojected there, against the same grid at birth); a life
  // without one, more than 2 frames old, by its record gathered again there
  // from its own sample stream (exactly its birth value where nothing
  // changed); a younger one takes its one-frame estimate (paper eq. 15).
  std::vector<uint32_t> ids;
  for (uint32_t id = 0; id < open_.size(); ++id)
    if (open_[id] >= 0 && store_->alive(id) && ctx.frame > life_[id].born) ids.push_back(id);
  std::map<int, FrameChange> since_birth;
  for (uint32_t id : ids) {
    int born = life_[id].born;
    auto at = births_.find(born);
    if (!life_[id].hits.L.empty() && !since_birth.count(born) && at != births_.end())
      since_birth[born] = frame_change(at->second, prev_, *ctx.scene, true);
  }
  std::vector<Color> gE(ids.size(), Color(0));
  std::atomic<int> gathered{0};
  std::atomic<uint64_t> rays{0};
  in_batches(ids.size(), [&](size_t i) {
    const Life& l = life_[ids[i]];
    const IrradianceRecord& r = (*store_)[ids[i]];  // where it is now (riding or not)
    float age = float(ctx.frame - l.born);
    Color change(0);  // of E, from birth to the last frame
    if (!l.hits.L.empty()) {
      // Relative on the grid, which is another estimator than the record's
      // (a grid dark at birth: its E now).
      auto at = since_birth.find(l.born);
      const FrameChange* c = at != since_birth.end() && at->second.usable ? &at->second : nullptr;
      Color E =
          hemisphere_irradiance(reproject_hits(ctx, r.p, r.n, l.hits, l.key, c, l.instance >= 0));
      for (int k = 0; k < 3; ++k)
        change[k] = l.check_E0[k] > 0.f ? l.base.E[k] * (E[k] / l.check_E0[k] - 1.f) : E[k];
    } else if (age > 2.f) {
      // The record's own estimator: the difference, so a dark record that
      // light reached changes too.
      uint64_t local = 0;
      V3f ng = l.instance >= 0 ? normal_to_world(l.ng, placement_of(ctx, l.instance)) : l.ng;
      change = compute_record(ctx, r.p, r.n, ng, l.footprint, l.key, local).E - l.base.E;
      ++gathered;
      rays += local;
    } else {
      if (is_finite(l.gE)) gE[i] = l.gE;
      return;
    }
    for (int k = 0; k < 3; ++k) {
      float g = change[k] / age;
      gE[i][k] = std::isfinite(g) ? g : 0.f;  // a NaN estimate: the value held, as before
    }
  });
  end_gathered_ = gathered;
  end_rays_ = rays;
  for (size_t i = 0; i < ids.size(); ++i)
    finish_life(ids[i], ctx.frame + 1, gE[i], life_[ids[i]].g_r, life_[ids[i]].g_p);
}

void TemporalCacheIntegrator::split_shrunk_versions(int frame) {
  for (uint32_t id = 0; id < store_->id_bound() && id < open_.size(); ++id) {
    if (!store_->alive(id) || open_[id] < 0) continue;
    float R = (*store_)[id].R;
    RecordVersion& v = versions_[size_t(open_[id])];
    if (v.record.R == R) continue;
    if (v.born == frame) {  // shrunk in the frame it began: that part has the new radius
      v.record.R = R;
      continue;
    }
    // A new part of the same life from this frame on, with the smaller radius;
    // finish_life sets its values from the life's gradients.
    RecordVersion part = v;
    v.end = frame;
    part.born = frame;
    part.end = frame + 1;
    part.replaces = false;
    part.continues = true;
    part.record.R = R;
    part.record.frame = frame;
    open_[id] = int64_t(versions_.size());
    life_[id].parts.push_back(open_[id]);
    versions_.push_back(part);
  }
}

void TemporalCacheIntegrator::prepare_frame(const FrameContext& ctx) {
  coverage_after_shading_ = !shading_from_versions_;  // advance() deletes by it next frame
  if (shading_from_versions_) {
    load_versions(ctx);
    return;
  }
  advance(ctx);
}

void TemporalCacheIntegrator::advance(const FrameContext& ctx) {
  prepare_tables(*ctx.scene);
  auto t0 = std::chrono::steady_clock::now();
  fill_gbuffer(ctx);
  gbuffer_seconds_ = since(t0);
  frame_stats_ = {};
  bool recording = t_.gradients == TemporalGradients::Interpolated;
  bool sequential = store_ && ctx.frame == last_frame_ + 1 && t_.delta_max > 1;
  if (!sequential) {
    births_.clear();
    for (uint32_t id = 0; id < open_.size(); ++id) close_version(id, last_frame_ + 1);
    for (uint32_t id = 0; id < ropen_.size(); ++id) close_radiance_version(id, last_frame_ + 1);
    reset(ctx);
    open_.clear();
    ropen_.clear();
  }
  std::atomic<uint64_t> rays{0};
  t0 = std::chrono::steady_clock::now();
  paths_now_ = paths_on(*ctx.scene);

  // 0. Riding records move with their instances (the octree follows; each
  // keeps the radius its neighbours clamped it to).
  std::vector<char> moved(store_->id_bound(), 0);
  for (uint32_t id = 0; id < store_->id_bound(); ++id) {
    if (!store_->alive(id) || life_[id].instance < 0) continue;
    ++frame_stats_.riding;
    const IrradianceRecord& was = (*store_)[id];
    IrradianceRecord r = world_record(ctx, life_[id]);
    if (r.p == was.p && r.n == was.n) continue;
    r.R = was.R;
    r.coverage = was.coverage;
    store_->replace(id, r);
    moved[id] = 1;
  }

  // 1. E(t_K + 1) for last frame's records, from their kept hits, in this frame's scene.
  std::vector<uint32_t> pending;
  for (uint32_t id = 0; id < store_->id_bound(); ++id)
    if (store_->alive(id) && !life_[id].estimated && life_[id].born == ctx.frame - 1)
      pending.push_back(id);
  for (uint32_t id : pending) frame_stats_.hit_bytes_peak += life_[id].hits.hit_bytes();
  // E(t_K) is taken again from the kept grid, whose direct parts use the same
  // estimator (and samples) as the reprojection: unchanged light gives tau = 1.
  // Both on the coarse grid (every other row and column), as the re-checks:
  // on spheres, where most records are estimated every frame, that made trc
  // 15 % faster at the same error (RMSE within 0.1 %; docs/benchmarks.md).
  std::vector<Color> next(pending.size()), now(pending.size());
  std::vector<GridChange> split(pending.size());
  std::vector<HemisphereSamples> coarse(pending.size());
  auto te = std::chrono::steady_clock::now();
  FrameSnapshot now_state =
      t_.delta_max > 1 ? snapshot(ctx) : FrameSnapshot();  // taken once a frame
  FrameChange change = frame_change(prev_, now_state, *ctx.scene);
  animated_.clear();
  if (t_.mover_cover > 0.f)
    for (size_t i = 0; i < now_state.animated.size(); ++i)
      if (now_state.animated[i].r >= 0.f) animated_.push_back(int32_t(i));
  if (p_.secondary.on) {  // before any record is made this frame
    if (sequential && secondary_.keeps_hits())
      carry_secondary(ctx, change);
    else
      reset_secondary(ctx, t_.delta_max > 1);
  }
  // The trend rule only under the lights the lives were born under, last frame.
  const bool lights_stayed = sequential && same_lights(prev_.lights, now_state.lights);
  lights_still_ = lights_stayed;
  if (!lights_stayed) lights_since_ = ctx.frame;
  parallel_for(pending.size(), [&](size_t i) {
    const Life& l = life_[pending[i]];
    // Where the record is now: a riding record sees its hits from its new place.
    coarse[i] = coarse_grid(l.hits);
    next[i] = next_irradiance(ctx, (*store_)[pending[i]], coarse[i], record_key_of(l), change,
                              moved[pending[i]] != 0, t_.change_z > 0.f ? &split[i] : nullptr);
    now[i] = hemisphere_irradiance(coarse[i]);
  });
  frame_stats_.estimate_seconds = since(te);
  // Paths kept for replacements: at most a quarter of the hits' memory.
  const uint64_t limit = hit_budget_.limit();
  const uint64_t paths_cap = limit == UINT64_MAX ? uint64_t(2) << 30 : limit / 4;
  uint64_t paths_held = 0;
  for (const Life& l : life_) paths_held += l.paths.bytes();
  for (size_t i = 0; i < pending.size(); ++i) {
    Life& l = life_[pending[i]];
    const Color& E0 = now[i];
    // With /trc/change_z, only the change beyond the estimate's own noise: on
    // spheres 4 in 5 of the records whose change passed a_t had it within 2
    // standard errors (66 small movers crossing a few cells each way).
    const Color E1 = significant_change(E0, next[i], split[i], t_.change_z);
    l.tau = temporal_ratio(E0, E1);  // colour-aware: the largest channel change
    l.lifespan = lifespan(l.tau, t_.a_t, t_.delta_max);
    // Under the trend rule a short life is not decided yet: its re-check at
    // age 2 measures how far E bent from a line. A change of a_t or more in
    // one frame may be a jump, which no line draws: then the bend ends the
    // life at age 2, and frame 1 shows the line's middle. Most are not: on
    // spheres (66 movers) re-checking these too cut the record pass by 30 %
    // at a lower indirect RMSE (docs/benchmarks.md, session 47).
    if (trend_on() && lights_stayed && l.lifespan <= 2 && t_.delta_max > 2) l.lifespan = 3;
    l.estimated = true;
    // Paper eq. 15: the change of E from t_K to t_K + 1, per frame. In
    // interpolated mode this is the fallback of records no successor replaces.
    // Decision (measured, docs/benchmarks.md): the spatial gradients' change
    // (eqs. 16-17) is not extrapolated: taken from a reprojected grid it is
    // noise, and multiplied by ages up to delta_max it made the indirect
    // light's RMSE 17 times worse on cube_in_a_box.
    if (t_.gradients != TemporalGradients::None && std::isfinite(l.tau)) l.gE = E1 - E0;
    // A short life keeps its whole grid, with its paths, for its replacement.
    if (!l.hits.path_begin.empty() && l.lifespan <= kPathsWithin &&
        paths_held + l.hits.bytes() <= paths_cap) {
      paths_held += l.hits.bytes();
      l.paths = std::move(l.hits);
      l.hits = HemisphereSamples();
    }
    if (t_.recheck && l.lifespan > 2) {  // kept, coarse, for the re-check at age 2
      l.hits = std::move(coarse[i]);
      l.check_E0 = E0;
      if (trend_on()) l.seen = {{1, E1}};
      l.next_check = 2;
      l.lights_since = lights_mark();
    } else {
      l.hits = HemisphereSamples();
      coarse[i] = HemisphereSamples();  // not held through this frame's gathers
    }
    ++frame_stats_.estimated;
  }
  if ((t_.recheck || t_.reuse_paths) && t_.delta_max > 2) births_[ctx.frame] = now_state;
  if (t_.recheck && t_.delta_max > 2) recheck(ctx, now_state);
  if (!animated_.empty()) end_lives_movers_changed(ctx, now_state);

  // 2. Ends of life: replaced at the same location when they were seen last frame, else deleted.
  std::vector<uint32_t> replace;
  for (uint32_t id = 0; id < store_->id_bound(); ++id) {
    if (!store_->alive(id) || ctx.frame - life_[id].born < life_[id].lifespan) continue;
    if ((*store_)[id].coverage > 0 && location_visible(ctx, (*store_)[id].p, (*store_)[id].n)) {
      replace.push_back(id);
    } else {
      close_version(id, ctx.frame);
      store_->remove(id);
      life_[id].hits = HemisphereSamples();
      life_[id].paths = HemisphereSamples();
      life_[id].cover.clear();
      life_[id].next_check = 0;
      ++frame_stats_.deleted;
    }
  }
  std::vector<IrradianceRecord> fresh(replace.size());
  std::vector<HemisphereSamples> fresh_hits(replace.size());
  hit_budget_.set_held(kept_hit_bytes());  // last frame's full grids are dropped or coarse by now
  for (size_t i = 0; i < replace.size(); ++i) reserve_hits(ctx);
  std::vector<char> with_paths(replace.size(), 0);  // after every hit's reservation
  for (size_t i = 0; i < replace.size(); ++i)
    with_paths[i] = keeps_paths(replace[i]) && reserve_paths();
  // The movers since each kept-paths life's birth frame, once.
  std::map<int, std::unique_ptr<MoverReach>> reach_since;
  for (uint32_t id : replace) {
    const Life& l = life_[id];
    if (l.paths.path_begin.empty() || reach_since.count(l.born)) continue;
    auto at = births_.find(l.born);
    std::vector<MoverPose> movers;
    reach_since[l.born] =
        at != births_.end() && mover_poses(at->second, now_state, *ctx.scene, movers)
            ? std::make_unique<MoverReach>(std::move(movers))
            : nullptr;
  }
  in_batches(replace.size(), [&](size_t i) {
    const Life& l = life_[replace[i]];
    uint64_t local = 0;
    CellReuse reuse;
    reuse.keep_paths = with_paths[i] != 0;
    std::vector<uint8_t> same;
    auto reach = reach_since.find(l.born);
    if (!l.paths.path_begin.empty() && reach != reach_since.end() && reach->second) {
      same = unchanged_cells(l.paths, *reach->second);
      reuse.from = &l.paths;
      reuse.same = &same;
    }
    // The predecessor's own sample stream: where nothing changed, the
    // replacement has the very same value, so a replacement alone never pops.
    uint64_t key = l.key;
    // At the same location: in the world, or on its object where it rides.
    const IrradianceRecord& at = (*store_)[replace[i]];
    V3f ng = l.instance >= 0 ? normal_to_world(l.ng, placement_of(ctx, l.instance)) : l.ng;
    fresh[i] = compute_record(ctx, at.p, at.n, ng, l.footprint, key, local,
                              t_.delta_max > 1 ? &fresh_hits[i] : nullptr, &reuse);
    if (reuse.keep_paths) settle_paths(fresh_hits[i]);
    // No larger than its predecessor, whose radius its neighbours clamped: in
    // a place where nothing changed, the replacement is the same record; where
    // something came closer, it shrinks. Measured on cube_in_a_box (frames
    // 0-29, 80x60): capping at the slot's first radius instead (so radii grow
    // back) kept 20 % fewer records and had a 3 % higher indirect RMSE.
    fresh[i].R = std::min(fresh[i].R, (*store_)[replace[i]].R);
    rays += local;
  });
  for (size_t i = 0; i < replace.size(); ++i) {
    uint32_t id = replace[i];
    int inst = life_[id].instance;
    frame_stats_.reused_cells += fresh_hits[i].reused;
    frame_stats_.replaced_cells += uint64_t(p_.gather.M) * uint64_t(p_.gather.N);
    // A riding life's values are in its object's space (its gradients in its frame).
    IrradianceRecord base = fresh[i];
    if (inst >= 0) {  // the same object-space point and normal exactly, not up to rounding
      base = record_to_object(fresh[i], placement_of(ctx, inst));
      base.p = life_[id].base.p;
      base.n = life_[id].base.n;
    }
    if (recording && open_[id] >= 0) {
      // Interpolated temporal gradients (paper eqs. 18-20): from K to its replacement L.
      const Life& k = life_[id];
      float dt = float(ctx.frame - k.born);
      V3f g_r[3], g_p[3];
      for (int c = 0; c < 3; ++c) {
        g_r[c] = (base.grad_r[c] - k.base.grad_r[c]) / dt;
        g_p[c] = (base.grad_p[c] - k.base.grad_p[c]) / dt;
      }
      finish_life(id, ctx.frame, (base.E - k.base.E) / dt, g_r, g_p);
    }
    Life l;
    l.born = ctx.frame;
    l.lifespan = t_.delta_max;
    l.ng = life_[id].ng;
    l.footprint = life_[id].footprint;
    l.key = life_[id].key;
    l.instance = inst;
    l.base = base;
    l.hits = std::move(fresh_hits[i]);
    if (t_.mover_cover > 0.f && inst < 0) l.cover = covers(fresh[i].p, fresh[i].n, now_state);
    store_->replace(id, fresh[i]);
    life_[id] = std::move(l);
    if (recording) {
      open_[id] = int64_t(versions_.size());
      life_[id].parts = {open_[id]};
      RecordVersion v;
      v.slot = id;
      v.born = ctx.frame;
      v.end = ctx.frame + 1;
      v.record = base;
      v.instance = inst;
      v.replaces = true;
      versions_.push_back(v);
    }
    ++frame_stats_.replaced;
  }

  // 3. New records where nothing covers a pixel.
  std::mutex stash_mutex;
  std::map<size_t, HemisphereSamples> stash;
  using P = Placement<RecordStore>;
  // After a sequence's first frame (few, and mostly where a mover uncovered
  // something), new records keep their paths too (not riding ones).
  const bool creation_paths = sequential && paths_now_;
  P::Make make = [&](size_t pixel, IrradianceRecord& out) {
    int inst = gb_.instance[pixel];
    CellReuse keep;
    keep.keep_paths =
        creation_paths && !(t_.ride && inst >= 0 && ctx.scene->instance_animated(size_t(inst)) &&
                            ctx.scene->instance_rigid(size_t(inst)));
    reserve_hits(ctx);
    keep.keep_paths = keep.keep_paths && reserve_paths();
    uint64_t local = 0;
    HemisphereSamples hs;
    uint64_t key = record_key(ctx, pixel);
    out = compute_record(ctx, gb_.p[pixel], gb_.n[pixel], gb_.ng[pixel], gb_.footprint[pixel], key,
                         local, t_.delta_max > 1 ? &hs : nullptr, &keep);
    if (keep.keep_paths) settle_paths(hs);
    rays += local;
    std::lock_guard<std::mutex> lock(stash_mutex);
    stash[pixel] = std::move(hs);
    return true;
  };
  P::Inserted inserted = [&](size_t pixel, uint32_t id) {
    if (life_.size() <= id) life_.resize(size_t(id) + 1);
    Life l;
    l.born = ctx.frame;
    l.lifespan = t_.delta_max;
    l.ng = gb_.ng[pixel];
    l.footprint = gb_.footprint[pixel];
    l.key = record_key(ctx, pixel);
    l.base = (*store_)[id];
    int inst = gb_.instance[pixel];
    if (t_.ride && t_.delta_max > 1 && inst >= 0 && ctx.scene->instance_animated(size_t(inst)) &&
        ctx.scene->instance_rigid(size_t(inst))) {
      RecordPlacement at = placement_of(ctx, inst);
      l.instance = inst;
      l.base = record_to_object(l.base, at);
      l.ng = normal_to_object(l.ng, at);
    }
    l.hits = std::move(stash[pixel]);
    if (t_.mover_cover > 0.f && l.instance < 0)  // riding lives are not tested
      l.cover = covers((*store_)[id].p, (*store_)[id].n, now_state);
    life_[id] = std::move(l);
    if (recording) {
      if (open_.size() <= id) open_.resize(size_t(id) + 1, -1);
      open_[id] = int64_t(versions_.size());
      life_[id].parts = {open_[id]};
      RecordVersion v;
      v.slot = id;
      v.born = ctx.frame;
      v.end = ctx.frame + 1;
      v.record = life_[id].base;
      v.instance = life_[id].instance;
      versions_.push_back(v);
    }
  };
  P::Coverage coverage = coverage_fn<RecordStore>(ctx, gb_.diffuse);
  // Neighbour clamping shrinks records already placed, as in ic (delta_max = 1
  // is ic's policy exactly). Measured: keeping each radius for life instead
  // placed 18 % fewer records and made the indirect RMSE 6 % worse than ic's
  // from the first frames on. In interpolated mode a shrunk record's life
  // continues in a new version with the new radius.
  P::BatchDone merge = [&] { secondary_.commit(); };
  placement_ = P::place(*store_, gb_, gb_.diffuse, make, coverage, inserted, merge, true, 32, 32,
                        p_.secondary.on);
  if (recording) split_shrunk_versions(ctx.frame);
  frame_stats_.created = placement_.created;

  // 4. Every record extrapolated to this frame with its temporal gradients (paper eq. 14).
  // (The record pass shades nothing; it extrapolates anyway, for single-frame use.)
  for (uint32_t id = 0; id < store_->id_bound(); ++id) {
    if (!store_->alive(id)) continue;
    const Life& l = life_[id];
    if (ctx.frame > l.born) ++frame_stats_.reused;
    IrradianceRecord w = world_record(ctx, l);  // at the place step 0 (or its birth) put it
    IrradianceRecord& r = store_->at(id);
    r.E = w.E;
    for (int c = 0; c < 3; ++c) {
      r.grad_r[c] = w.grad_r[c];
      r.grad_p[c] = w.grad_p[c];
    }
  }
  record_rays_ = rays;
  // The births re-checks still need (a record re-checking was born at or after the oldest).
  int oldest = ctx.frame;
  for (uint32_t id = 0; id < store_->id_bound(); ++id)
    if (store_->alive(id) && (life_[id].next_check > 0 || !life_[id].paths.path_begin.empty())) {
      oldest = std::min(oldest, life_[id].born);
      if (life_[id].next_check > 0) frame_stats_.recheck_hit_bytes += life_[id].hits.hit_bytes();
      frame_stats_.path_bytes += life_[id].paths.bytes();
    }
  births_.erase(births_.begin(), births_.lower_bound(oldest));
  if (p_.radiance) advance_radiance(ctx, change);
  record_seconds_ = since(t0);
  last_frame_ = ctx.frame;
  prev_ = std::move(now_state);
}

uint64_t TemporalCacheIntegrator::kept_hit_bytes() const {
  uint64_t b = 0;
  for (const Life& l : life_) b += l.hits.bytes() + l.paths.bytes();
  for (const RadianceLife& l : rlife_) b += l.hits.bytes();
  return b + secondary_.hit_bytes();
}

void TemporalCacheIntegrator::recheck(const FrameContext& ctx, const FrameSnapshot& now) {
  auto t0 = std::chrono::steady_clock::now();
  std::vector<uint32_t> due;
  for (uint32_t id = 0; id < store_->id_bound(); ++id)
    if (store_->alive(id) &&
        check_due(life_[id].born, life_[id].next_check, life_[id].lights_since, ctx.frame))
      due.push_back(id);
  // Since each birth frame, once: hits whose direct light cannot differ between then and now keep
  // it.
  std::map<int, FrameChange> since_birth;
  // A light that moved changes every record's light along its path, which
  // bends where the sparse re-checks do not look: on moving_light the trend
  // rule raised the indirect RMSE by 2 % (5 % at 4 a_t). Under the lights of
  // their birth the lives' changes are the movers': the trend rule there.
  std::map<int, bool> by_trend;
  for (uint32_t id : due) {
    int born = life_[id].born;
    auto at = births_.find(born);
    if (!since_birth.count(born) && at != births_.end()) {
      since_birth[born] = frame_change(at->second, now, *ctx.scene, true);
      by_trend[born] = trend_on() && same_lights(at->second.lights, now.lights);
    }
  }
  std::vector<Color> E(due.size());
  parallel_for(due.size(), [&](size_t i) {
    const Life& l = life_[due[i]];
    auto change = since_birth.find(l.born);
    const FrameChange* c =
        change != since_birth.end() && change->second.usable ? &change->second : nullptr;
    const IrradianceRecord& r = (*store_)[due[i]];  // where it is now (riding or not)
    HemisphereSamples g = reproject_hits(ctx, r.p, r.n, l.hits, l.key, c, l.instance >= 0);
    E[i] = t_.change_z > 0.f ? significant_change(l.check_E0, hemisphere_irradiance(g),
                                                  grid_change(l.hits, g), t_.change_z)
                             : hemisphere_irradiance(g);
  });
  for (size_t i = 0; i < due.size(); ++i) {
    Life& l = life_[due[i]];
    int age = ctx.frame - l.born;
    // The change accumulated since birth, measured (cache/temporal.h): under
    // /trc/trend the bend from a line, and the distance from E(t_K) up to
    // kTrendReach a_t (over cube_in_a_box's 400 frames, with re-checks at
    // 1.5 times the age: 0.004888 at 1.5 a_t, 0.004891 at 2, against the
    // paper rule's 0.004889); else the distance.
    float total = std::abs(temporal_ratio(l.check_E0, E[i]) - 1.f);
    float change = by_trend[l.born] ? std::max(chord_deviation(l.check_E0, l.seen, age, E[i]),
                                               total / kTrendReach)
                                    : total;
    int span = recheck_span(l.born, l.lights_since, l.change_began, ctx.frame);
    Recheck rc = recheck_life(change, age, t_.a_t, t_.delta_max, by_trend[l.born], span);
    ++frame_stats_.rechecks;
    l.lifespan = rc.lifespan;  // ended: step 2 replaces it now
    l.next_check = rc.next_check;
    // Predicted again from here: at rest if the lights are now.
    l.lights_since = lights_mark();
    if (rc.ended) {
      ++frame_stats_.recheck_ended;
    } else {
      l.tau = rc.tau;
      // Extrapolated mode: E's rate from the whole age, not from one frame
      // (multiplied by ages up to delta_max, that one frame's noise drifts):
      // the coarse grid's relative change, per channel, applied to E(t_K).
      if (t_.gradients == TemporalGradients::Extrapolated)
        for (int c = 0; c < 3; ++c)
          l.gE[c] = l.check_E0[c] > 0.f
                        ? l.base.E[c] * (E[i][c] / l.check_E0[c] - 1.f) / float(span)
                        : 0.f;
    }
    if (l.next_check == 0) {
      l.hits = HemisphereSamples();
      l.seen.clear();
    } else if (trend_on()) {
      l.seen.emplace_back(age, E[i]);
    }
  }
  frame_stats_.recheck_seconds = since(t0);
}

std::vector<std::pair<int32_t, BoundingSphere>> TemporalCacheIntegrator::covers(
    const V3f& p, const V3f& n, const FrameSnapshot& now) const {
  // A mover that covered almost none of it stands as none: a crowd's far
  // members cost no memory, and the change they can show is off by at most this.
  // (Below the setting's half, so that it is not a change every frame.)
  const float kept = std::min(1e-3f, 0.5f * t_.mover_cover);
  std::vector<std::pair<int32_t, BoundingSphere>> out;
  for (int32_t i : animated_) {
    const BoundingSphere& m = now.animated[size_t(i)];
    if (sphere_cover(p, n, m.c, m.r) > kept) out.emplace_back(i, m);
  }
  return out;
}

void TemporalCacheIntegrator::end_lives_movers_changed(const FrameContext& ctx,
                                                       const FrameSnapshot& now) {
  const BoundingSphere none{V3f(0), -1.f};
  std::vector<char> ends(store_->id_bound(), 0);
  parallel_for(ends.size(), [&](size_t id) {
    if (!store_->alive(uint32_t(id))) return;
    const Life& l = life_[id];
    int age = ctx.frame - l.born;
    // Born now, ending anyway, or riding (not tested, a limit: its view is
    // reprojected from its new place, but what another mover hides is not).
    if (age < 1 || age >= l.lifespan || l.instance >= 0) return;
    const IrradianceRecord& r = (*store_)[uint32_t(id)];
    float worst = 0.f;
    size_t k = 0;  // l.cover and animated_ are by instance
    for (int32_t i : animated_) {
      while (k < l.cover.size() && l.cover[k].first < i) ++k;
      const BoundingSphere& then =
          k < l.cover.size() && l.cover[k].first == i ? l.cover[k].second : none;
      worst =
          std::max(worst, cover_change(r.p, r.n, then, now.animated[size_t(i)], t_.mover_cover));
      if (worst > t_.mover_cover) break;
    }
    ends[id] = worst > t_.mover_cover;
  });
  for (uint32_t id = 0; id < ends.size(); ++id) {
    if (!ends[id]) continue;
    Life& l = life_[id];
    l.lifespan = ctx.frame - l.born;  // step 2 replaces it now
    l.next_check = 0;
    l.hits = HemisphereSamples();  // no re-check will need them
    ++frame_stats_.cover_ended;
  }
}

void TemporalCacheIntegrator::count_coverage(const FrameContext& ctx) {
  // The record pass does not shade: coverage (for deletion) from the weights alone.
  count_record_coverage(ctx, *store_, gb_.diffuse);
  if (p_.radiance) count_record_coverage(ctx, *rstore_, gb_.glossy);
}

nlohmann::json TemporalCacheIntegrator::header(const FrameContext& any) const {
  nlohmann::json h;
  h["scene"] = any.scene->file;
  h["scene_hash"] = std::to_string(file_hash(any.scene->file));
  h["frames"] = {range_first_, range_last_};
  h["a"] = p_.a;
  h["a_t"] = t_.a_t;
  h["delta_max"] = t_.delta_max;
  h["resolution"] = {any.camera.width(), any.camera.height()};
  h["records"] = versions_.size();
  h["radiance"] = p_.radiance;
  if (p_.radiance) {
    h["rc_a"] = p_.rc_a;
    h["bands"] = p_.rc_order;
    h["radiance_records"] = rversions_.size();
  }
  return h;
}

void TemporalCacheIntegrator::record_pass(int first, int last,
                                          const std::function<FrameContext(int)>& frame_at) {
  versions_.clear();
  open_.clear();
  rversions_.clear();
  ropen_.clear();
  store_.reset();
  last_frame_ = -2;
  range_first_ = first;
  range_last_ = last;
  pass_frames_.clear();
  FrameContext ctx;
  for (int f = first; f <= last; ++f) {
    ctx = frame_at(f);
    // Before the pass's work: its file can be written, and replaces only a cache file.
    if (f == first && !t_.cache_out.empty() && ctx.job)
      check_output_path(t_.cache_out, kCacheMagic, ctx.job->settings_file, "/trc/cache_file");
    auto t0 = std::chrono::steady_clock::now();
    advance(ctx);
    count_coverage(ctx);
    pass_frames_[f] = {frame_stats_, rstats_, since(t0), record_rays_};
  }
  if (last >= first && store_ && t_.gradients == TemporalGradients::Interpolated) {
    auto t0 = std::chrono::steady_clock::now();
    close_at_range_end(ctx);
    pass_frames_[last].seconds += since(t0);  // the last frame's lives gathered again
    pass_frames_[last].rays += end_rays_;
  }
  for (uint32_t id = 0; id < open_.size(); ++id) close_version(id, last + 1);
  for (uint32_t id = 0; id < ropen_.size(); ++id) close_radiance_version(id, last + 1);
  if (!t_.cache_out.empty() && last >= first)
    write_cache_file(t_.cache_out, header(ctx), versions_, rversions_);
}

void TemporalCacheIntegrator::begin_sequence(const std::vector<int>& frames,
                                             const std::function<FrameContext(int)>& frame_at) {
  if (t_.gradients != TemporalGradients::Interpolated || frames.empty()) return;
  FrameContext any = frame_at(frames.front());
  if (!t_.cache_in.empty()) {
    CacheFileData d = read_cache_file(t_.cache_in);
    const auto& h = d.header;
    auto bad = [&](const std::string& what) { throw InputError(t_.cache_in, "", what); };
    if (!h.contains("scene") || !h.contains("frames") || !h.contains("scene_hash"))
      bad("cache file header is incomplete");
    if (h["scene_hash"].get<std::string>() != std::to_string(file_hash(any.scene->file)))
      bad("made for another scene (" + h["scene"].get<std::string>() + "), not " + any.scene->file);
    if (h["a"].get<float>() != p_.a || h["delta_max"].get<int>() != t_.delta_max ||
        h["a_t"].get<float>() != t_.a_t)
      bad("made with other cache settings (/ic/a, /trc/a_t, /trc/delta_max)");
    bool radiance = h.contains("radiance") && h["radiance"].get<bool>();
    if (radiance != p_.radiance ||
        (radiance && (h["rc_a"].get<float>() != p_.rc_a || h["bands"].get<int>() != p_.rc_order)))
      bad("made with other radiance settings (/trc/radiance, /rc/a, /rc/bands)");
    range_first_ = h["frames"][0].get<int>();
    range_last_ = h["frames"][1].get<int>();
    pass_frames_.clear();  // another process's pass: its figures are not known here
    for (int f : frames)
      if (f < range_first_ || f > range_last_)
        bad("covers frames " + std::to_string(range_first_) + "-" + std::to_string(range_last_) +
            ", not frame " + std::to_string(f));
    versions_ = std::move(d.versions);
    rversions_ = std::move(d.radiance);
  } else {
    // The record pass covers the job's whole range, so that any split of its
    // frames shades from the same records.
    auto t0 = std::chrono::steady_clock::now();
    record_pass(any.job->frame_start, any.job->frame_end, frame_at);
    log::info("record pass over frames " + std::to_string(any.job->frame_start) + "-" +
              std::to_string(any.job->frame_end) + ": " + std::to_string(versions_.size()) +
              " record versions in " + std::to_string(since(t0)) + " s (" +
              std::to_string(end_gathered_) + " gathered again at the last frame), written to " +
              t_.cache_out);
  }
  shading_from_versions_ = true;
}

void TemporalCacheIntegrator::load_versions(const FrameContext& ctx) {
  prepare_tables(*ctx.scene);
  auto t0 = std::chrono::steady_clock::now();
  fill_gbuffer(ctx);
  gbuffer_seconds_ = since(t0);
  frame_stats_ = {};
  reset(ctx);
  life_.clear();
  for (const RecordVersion& v : versions_) {
    if (v.born > ctx.frame || ctx.frame >= v.end) continue;
    if (v.instance >= 0 && (size_t(v.instance) >= ctx.scene->instances.size() ||
                            !ctx.scene->instance_animated(size_t(v.instance)) ||
                            !ctx.scene->instance_rigid(size_t(v.instance))))
      throw InputError(t_.cache_in.empty() ? t_.cache_out : t_.cache_in, "",
                       "a record rides on instance " + std::to_string(v.instance) +
                           ", which is not a rigidly animated instance of " + ctx.scene->file);
    IrradianceRecord r = v.at(ctx.frame);
    frame_stats_.riding += v.instance >= 0;
    store_->insert_at(v.slot,
                      v.instance >= 0 ? record_to_world(r, placement_of(ctx, v.instance)) : r);
    if (life_.size() <= v.slot) life_.resize(size_t(v.slot) + 1);
    life_[v.slot].born = v.born;
    life_[v.slot].lifespan = v.end - v.born;
    if (v.born != ctx.frame || v.continues)
      ++frame_stats_.reused;  // (a part's lifespan is its own)
    else if (v.replaces)
      ++frame_stats_.replaced;
    else
      ++frame_stats_.created;
  }
  placement_ = PlacementStats();
  placement_.created = frame_stats_.created;
  if (p_.radiance) load_radiance_versions(ctx);
  // The record keeping the pass did at this frame; the counts of records
  // made, replaced, reused and riding stay the versions' (counted above).
  auto it = pass_frames_.find(ctx.frame);
  pass_now_ = it != pass_frames_.end() ? it->second : PassFrame();
  const Keeping counted = frame_stats_;
  frame_stats_ = pass_now_.keeping;
  frame_stats_.created = counted.created;
  frame_stats_.replaced = counted.replaced;
  frame_stats_.reused = counted.reused;
  frame_stats_.riding = counted.riding;
  if (p_.radiance) {
    const RadianceKeeping rcounted = rstats_;
    rstats_ = pass_now_.radiance;
    rstats_.created = rcounted.created;
    rstats_.replaced = rcounted.replaced;
    rstats_.reused = rcounted.reused;
    rrecord_seconds_ = rstats_.seconds;  // the pass's radiance records at this frame
  }
  record_seconds_ = since(t0) - gbuffer_seconds_;
  record_rays_ = 0;
}

void TemporalCacheIntegrator::render_frame(const FrameContext& ctx, Film& film, FrameStats& stats,
                                           const ProgressFn& progress) {
  IrradianceCacheIntegrator::render_frame(ctx, film, stats, progress);
  // Lifespan AOV (paper Fig. 11): long lives green, short red, by each pixel's strongest record.
  std::vector<Color> view(gb_.size(), Color(0));
  std::vector<int> histogram(8, 0);
  for (uint32_t id = 0; id < store_->id_bound(); ++id)
    if (store_->alive(id))
      ++histogram[std::min<size_t>(7, size_t(std::log2(double(life_[id].lifespan))))];
  for (size_t i = 0; i < gb_.size(); ++i) {
    if (!gb_.diffuse[i] || strongest_.empty() || !store_->alive(strongest_[i]) ||
        strongest_[i] >= life_.size())
      continue;
    // On a log scale up to 64 frames (delta_max is a safety bound, often far above).
    float top = std::log2(float(std::clamp(t_.delta_max, 2, 64)));
    float f = std::min(1.f, std::log2(float(life_[strongest_[i]].lifespan)) / top);
    view[i] = Color(1 - f, f, 0);
  }
  film.extra.emplace_back("lifespan", std::move(view));
  stats.add("records_replaced", frame_stats_.replaced);
  stats.add("records_deleted", frame_stats_.deleted);
  stats.add("records_reused", frame_stats_.reused);
  stats.add("records_riding", frame_stats_.riding);
  stats.add("estimates", frame_stats_.estimated);
  stats.add("rechecks", frame_stats_.rechecks);
  stats.add("recheck_ended", frame_stats_.recheck_ended);
  stats.add("cover_ended", frame_stats_.cover_ended);
  stats.add("reused_cells", double(frame_stats_.reused_cells));
  stats.add("replaced_cells", double(frame_stats_.replaced_cells));
  stats.add("path_bytes", double(frame_stats_.path_bytes));
  stats.add("recheck_seconds", frame_stats_.recheck_seconds);
  stats.add("recheck_hit_bytes", double(frame_stats_.recheck_hit_bytes));
  stats.add("estimate_seconds", frame_stats_.estimate_seconds);
  stats.add("reprojection_hit_bytes", double(frame_stats_.hit_bytes_peak));
  if (shading_from_versions_) {
    // Interpolated mode: the record pass's own cost at this frame (0 when its
    // versions came from a cache file); record_seconds and record_rays are
    // the shading pass's, which only loads the versions.
    stats.add("record_pass_seconds", pass_now_.seconds);
    stats.add("record_pass_rays", double(pass_now_.rays));
  }
  if (p_.radiance) {
    stats.add("radiance_records_replaced", rstats_.replaced);
    stats.add("radiance_records_deleted", rstats_.deleted);
    stats.add("radiance_records_reused", rstats_.reused);
    stats.add("radiance_estimates", rstats_.estimated);
    stats.add("radiance_rechecks", rstats_.rechecks);
    stats.add("radiance_recheck_ended", rstats_.recheck_ended);
    stats.add("radiance_reprojection_hit_bytes", double(rstats_.hit_bytes_peak));
  }
  for (size_t b = 0; b < histogram.size(); ++b)
    stats.add("lifespan_" + std::to_string(1 << b) + "_" + std::to_string((2 << b) - 1),
              histogram[b]);
}

}  // namespace trc
