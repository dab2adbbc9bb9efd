// Temporal radiance caching (Gautron et al. 2007), irradiance records: the
// `trc` integrator. Records live across frames in a persistent store: a
// record created at t_K is used while its temporal weight allows
// (w^t > 1/a_t) and t - t_K < delta_max. Its E(t_K + 1) is estimated by
// reprojecting its gather's hit points into the next frame (cache/reprojection.h),
// which gives tau, the lifespan and, in `extrapolated` mode, the temporal
// gradients (paper eqs. 15-17). When a record that contributed to the last
// frame ends its life, a new record replaces it at the same location; when it
// covered no pixel, it is deleted. delta_max = 1 is per-frame caching: the
// store is emptied every frame and the records are exactly `ic`'s.
//
// Interpolated temporal gradients (paper eqs. 18-20) need the replacing
// record before the frames in between are shaded, so that mode runs in two
// passes, explicit here and in the CLI: begin_sequence() runs the record pass
// over the whole job range (or loads it from a cache file) and writes the
// cache file; prepare_frame() then rebuilds any frame's records from the
// record versions alone. A record that is deleted has no successor and keeps
// its value: its extrapolated gradient, from one reprojected frame and
// multiplied by ages up to delta_max, added flicker (measured,
// tests/test_temporal_passes.cpp). One alive at the end of the range takes
// the change measured there, since its birth (close_at_range_end): held, it
// lagged a moving light over the job's last frames.
// A replacement draws its predecessor's samples: where the light did not
// change it has the very same value, so replacing alone never pops.
//
// Radiance records (glossy lobes, with /trc/radiance) live across frames the
// same way (temporal_radiance.cpp): reprojected hits give the coefficients at
// t_K + 1, tau is the bounded variant of eq. 21 (cache/temporal.h) on their
// luminance, and temporal gradients are per coefficient.
#pragma once

#include <map>
#include <mutex>

#include "cache/cache_file.h"
#include "cache/record_motion.h"
#include "cache/temporal.h"
#include "integrators/irradiance_cache.h"
#include "renderer/render/frame_change.h"

namespace trc {

enum class TemporalGradients { None, Extrapolated, Interpolated };

struct TemporalParams {
  float a_t = 0.05f;
  int delta_max = 1000;  // a safety bound: re-checks end the lives
  TemporalGradients gradients = TemporalGradients::Interpolated;
  std::string cache_out;  // interpolated mode: where the record pass writes its file ("" = none)
  std::string cache_in;   // interpolated mode: shade from this file instead of a record pass
  bool radiance = false;  // radiance records for glossy lobes, across frames (else traced, as ic)
  bool ride = true;       // irradiance records on animated instances move with them (else fixed)
  bool recheck = true;    // irradiance lives re-estimated at ages 2, 4, 8, ... (else one estimate)
  float change_z =
      0.f;  // the movers' part of a record's change counts beyond z std errors (0: all)
  float mover_cover = 0.07f;  // a life ends when a mover's cover of it changed by more (0: off)
  bool reuse_paths = true;    // a replacement keeps the cells no mover came near (cache/path_reuse)
  // Interpolated mode with re-checks, under the lights of its birth: every
  // life is re-checked at age 2, then at 1.5 times its age, and its re-checks
  // measure how far E bent from a line (chord_deviation), not how far it
  // went from E(t_K).
  bool trend = true;
};
// Under TemporalParams::trend a life still ends once E went this many a_t
// from E(t_K): what bends between re-checks is not seen.
constexpr float kTrendReach = 1.5f;

void add_trc_settings(SettingsRegistry& reg);
TemporalParams trc_params(const Settings& s, const Job& job);

class TemporalCacheIntegrator : public IrradianceCacheIntegrator {
 public:
  TemporalCacheIntegrator(const IcParams& ic, const TemporalParams& t);
  std::string name() const override { return "trc"; }
  void begin_sequence(const std::vector<int>& frames,
                      const std::function<FrameContext(int)>& frame_at) override;
  void prepare_frame(const FrameContext& ctx) override;
  // The record pass alone over frames [first, last], writing cache_out when set.
  void record_pass(int first, int last, const std::function<FrameContext(int)>& frame_at);
  const std::vector<RecordVersion>& versions() const { return versions_; }
  void render_frame(const FrameContext& ctx, Film& film, FrameStats& stats,
                    const ProgressFn& progress) override;
  // What a record knows about time; per id, alongside the store.
  struct Life {
    int32_t born = 0;  // t_K
    int lifespan = 1;  // frames it is used, its creation frame included
    float tau = 1;
    bool estimated = false;  // E(t_K + 1) known
    IrradianceRecord base;   // the record at t_K (the store holds it extrapolated to the frame)
    Color gE{0};
    V3f g_r[3] = {V3f(0), V3f(0), V3f(0)};  // temporal gradients (per frame)
    V3f g_p[3] = {V3f(0), V3f(0), V3f(0)};
    V3f ng{0, 0, 1};
    // Riding (TemporalParams::ride): the animated instance it was born on, and
    // then base and ng are in that instance's object space. -1: fixed in the world.
    int instance = -1;
    // Re-checks (TemporalParams::recheck): the age of the next one (0: none),
    // and E(t_K) on the coarse grid its hits are kept in until then.
    int next_check = 0;
    Color check_E0{0};
    // Where its prediction was made under lights at rest, the frame since
    // which they had held (lights_since_); -1 where they moved. Such a life is
    // re-checked at once when they move, and its rate is then the change
    // since they did (change_began: the frame before; -1: since birth).
    int32_t lights_since = -1;
    int32_t change_began = -1;
    // TemporalParams::trend: E on that grid at the ages measured so far (1 and the re-checks').
    std::vector<std::pair<int, Color>> seen;

    float footprint = 0;
    uint64_t key = 0;  // the record's sample stream
    std::vector<int64_t>
        parts;  // interpolated mode: its versions (a new one each time its radius shrank)
    HemisphereSamples hits;  // transient: until E(t_K + 1) is estimated
    // TemporalParams::mover_cover: the bounding spheres at t_K of the
    // animated instances that could cover some of the record then, by
    // instance (fixed records only; riding ones keep none).
    std::vector<std::pair<int32_t, BoundingSphere>> cover;
    // TemporalParams::reuse_paths: its full gather with every cell's rays,
    // kept from E(t_K + 1) to its replacement (fixed lives predicted to end
    // within kPathsWithin frames, while the paths' share of memory allows).
    HemisphereSamples paths;
  };
  const std::vector<Life>& lives() const { return life_; }
  // A life keeps its paths for its replacement only when its estimate ends
  // it within this many frames: the short lives near movers are replaced
  // again and again, and a long one would hold them for one replacement.
  static constexpr int kPathsWithin = 32;

  // A radiance record's life (temporal_radiance.cpp).
  struct RadianceLife {
    int32_t born = 0;
    int lifespan = 1;
    float tau = 1;
    bool estimated = false;
    RadianceRecord base;   // at t_K
    std::vector<Color> g;  // temporal gradient per coefficient (empty: none)
    V3f ng{0, 0, 1};
    float footprint = 0;
    uint64_t key = 0;
    // Re-checks, as for irradiance lives: the age of the next one (0: none), and
    // the coefficients at t_K on the coarse grid its hits are kept in until then.
    int next_check = 0;
    std::vector<Color> check_lambda0;
    int32_t lights_since = -1;  // as for irradiance lives
    int32_t change_began = -1;
    HemisphereSamples hits;  // transient
  };
  const std::vector<RadianceLife>& radiance_lives() const { return rlife_; }
  const std::vector<RadianceVersion>& radiance_versions() const { return rversions_; }
  // Coefficients at t_K + 1 of a radiance record from its kept hits (tests).
  std::vector<Color> estimate_next_radiance(const FrameContext& next, const RadianceRecord& r,
                                            const HemisphereSamples& hits, uint64_t key,
                                            const FrameChange* change = nullptr) const;

  // E(t_K + 1) of a record from its kept hits, with the accel at frame t_K + 1
  // (exposed for tests: the reprojection's accuracy). With `change`, hits
  // whose direct light cannot have changed keep it (no shadow rays); without,
  // every hit's direct light is estimated again (the same values).
  HemisphereIntegral estimate_next(const FrameContext& next, const IrradianceRecord& r,
                                   const V3f& ng, const HemisphereSamples& hits, uint64_t key,
                                   const FrameChange* change = nullptr, bool moved = false) const;
  // A life's record at `frame`, in the world (extrapolated by its temporal
  // gradients; a riding record placed by its instance's matrix in ctx's accel).
  IrradianceRecord world_record(const FrameContext& ctx, const Life& l) const;
  // E(t_K + 1) alone, as the record keeping needs it: when no hit's object
  // moved, the grid keeps its cells and only the direct light of hits near a
  // mover is estimated again; otherwise estimate_next's reprojection. Equal to
  // hemisphere_irradiance(hits) bit for bit when nothing changed.
  // `r` is the record where it is at `next`; `moved`: it rode there from
  // where its hits were gathered. With `split`, also its change from
  // hemisphere_irradiance(hits), split as grid_change splits it.
  Color next_irradiance(const FrameContext& next, const IrradianceRecord& r,
                        const HemisphereSamples& hits, uint64_t key, const FrameChange& change,
                        bool moved = false, GridChange* split = nullptr) const;
  // Whether the surface at a record's location is what the camera sees there
  // in the frame last prepared (the paper's occlusion query): else an ending
  // record is deleted, not replaced, and placement covers its pixels afresh.
  bool location_visible(const FrameContext& ctx, const V3f& p, const V3f& n) const;
  // What changed from the last frame prepared to `next`.
  FrameChange change_to(const FrameContext& next) const {
    return frame_change(prev_, snapshot(next), *next.scene);
  }
  // A record's grid gathered afresh at ctx with its hits kept, so its direct
  // parts are the reprojection's estimator (tests: the true E(t+1) on the same estimator).
  // The secondary cache into this frame: its records whose light stayed within a_t.
  void carry_secondary(const FrameContext& ctx, const FrameChange& change);
  HemisphereSamples gather_kept(const FrameContext& ctx, const V3f& p, const V3f& n, const V3f& ng,
                                uint64_t key) const;

 private:
  void reset(const FrameContext& ctx);
  // One frame of record keeping: estimates, ends of life, new records.
  void advance(const FrameContext& ctx);
  void close_version(uint32_t id, int end);
  // Closes the lives still open at the record pass's last frame, each with the
  // change of E measured there (no successor to interpolate toward).
  void close_at_range_end(const FrameContext& ctx);
  int end_gathered_ = 0;   // lives close_at_range_end gathered again (the log)
  uint64_t end_rays_ = 0;  // and their rays
  // Ends a life's versions at `end` with these temporal gradients (per frame).
  void finish_life(uint32_t id, int end, const Color& gE, const V3f* g_r, const V3f* g_p);
  void split_shrunk_versions(int frame);
  // The radiance half of advance() and load_versions().
  void advance_radiance(const FrameContext& ctx, const FrameChange& change);
  void close_radiance_version(uint32_t id, int end);
  void load_radiance_versions(const FrameContext& ctx);
  void count_coverage(const FrameContext& ctx);
  // The world placement of instance `inst` in ctx's accel.
  static RecordPlacement placement_of(const FrameContext& ctx, int inst);

  void load_versions(const FrameContext& ctx);
  nlohmann::json header(const FrameContext& any) const;
  static uint64_t record_key_of(const Life& l) { return l.key; }
  // Records that live are keyed by their frame always: a replacement keeps
  // its predecessor's stream, and a new record never shares a live one's. With
  // delta_max 1 (no lives) the records are per-frame caching's.
  uint64_t key_frame(const FrameContext& ctx) const override {
    return t_.delta_max > 1 ? uint64_t(ctx.frame) : IrradianceCacheIntegrator::key_frame(ctx);
  }
  TemporalParams t_;
  std::vector<Life> life_;
  std::vector<RecordVersion> versions_;  // interpolated mode: every record's life
  std::vector<int64_t> open_;            // per id, its version being recorded (-1: none)
  std::vector<RadianceLife> rlife_;
  std::vector<RadianceVersion> rversions_;
  std::vector<int64_t> ropen_;
  struct RadianceKeeping {
    int created = 0, replaced = 0, deleted = 0, reused = 0, estimated = 0;
    int rechecks = 0, recheck_ended = 0;
    size_t hit_bytes_peak = 0;
    double seconds = 0;
  } rstats_;
  // Re-checks of the radiance lives whose age has come (step 1b of advance_radiance).
  void recheck_radiance(const FrameContext& ctx);
  FrameSnapshot prev_;  // the last frame advanced, for the reprojection's shortcut
  // The frame since which this frame's lights have held (the first frame
  // whose lights differ from the frame before's), and whether they are last
  // frame's. Lives are cleared with a reset, so the frame names the epoch.
  int lights_since_ = 0;
  bool lights_still_ = false;
  // A life's lights_since for a prediction made now.
  int32_t lights_mark() const { return lights_still_ ? lights_since_ : -1; }
  // Whether the lights a life was predicted under at rest moved since.
  bool lights_moved(int32_t since) const { return since >= 0 && since != lights_since_; }
  // A re-check's span (recheck_life) for a life of this birth, lights_since
  // and change_began, which it updates: where the lights it was predicted
  // under at rest moved since, the change began the frame before they did.
  int recheck_span(int born, int32_t since, int32_t& change_began, int frame) const {
    if (lights_moved(since)) change_began = std::max(born, lights_since_ - 1);
    return frame - (change_began >= 0 ? change_began : born);
  }
  // Whether a re-checking life is due now: its age has come, or the lights
  // it was predicted under at rest moved since.
  bool check_due(int born, int next_check, int32_t since, int frame) const {
    return next_check > 0 && (frame - born == next_check || lights_moved(since));
  }
  std::map<int, FrameSnapshot>
      births_;  // the frames re-checking (or path-keeping) lives were born at
  // Re-checks of the lives whose age has come (step 1b of advance()).
  void recheck(const FrameContext& ctx, const FrameSnapshot& now);
  // The movers' covers of a fixed record at (p, n) in `now` (Life::cover).
  std::vector<std::pair<int32_t, BoundingSphere>> covers(const V3f& p, const V3f& n,
                                                         const FrameSnapshot& now) const;
  std::vector<int32_t> animated_;  // this frame's animated instances (with mover_cover)
  // Step 1c of advance(): lives whose movers' cover changed by more than
  // mover_cover since birth end now.
  void end_lives_movers_changed(const FrameContext& ctx, const FrameSnapshot& now);
  // What the kept gather hits hold: the records', the radiance records' and
  // the secondary cache's.
  uint64_t kept_hit_bytes() const;
  // Before gathering a record that keeps its hits (delta_max > 1).
  // Paths only spare rays: where the hits need the memory, the lives' kept
  // paths go first (safe from the placement's workers: no one reads them
  // there), and only then does the job stop.
  void reserve_hits(const FrameContext& ctx) {
    if (t_.delta_max <= 1) return;
    const uint64_t bytes = uint64_t(p_.gather.M) * uint64_t(p_.gather.N) * kKeptCellBytes;
    if (hit_budget_.try_reserve(bytes, 1.0)) return;
    {
      std::lock_guard<std::mutex> lock(paths_mutex_);
      uint64_t freed = 0;
      for (Life& l : life_) {
        freed += l.paths.bytes();
        l.paths = HemisphereSamples();
      }
      hit_budget_.release(freed);
    }
    hit_budget_.reserve(bytes, ctx.frame);
  }
  std::mutex paths_mutex_;
  bool paths_now_ = false;  // this frame's paths_on()
  // A gather's paths (kPathCellBytes a cell), after its hits were reserved:
  // granted only while all that is held stays within kPathsShare of the
  // budget, so that the hits keep the rest. True when the gather may keep them.
  bool reserve_paths() {
    return t_.delta_max > 1 &&
           hit_budget_.try_reserve(uint64_t(p_.gather.M) * uint64_t(p_.gather.N) * kPathCellBytes,
                                   kPathsShare);
  }
  static constexpr double kPathsShare = 0.5;
  // After a gather whose reservation counted its paths (kPathCellBytes a
  // cell): what they take beyond that is reserved now, or they are dropped.
  void settle_paths(HemisphereSamples& hs) {
    const uint64_t counted = uint64_t(hs.L.size()) * kPathCellBytes, used = hs.path_bytes();
    if (used > counted && !hit_budget_.try_reserve(used - counted, kPathsShare)) {
      hs.path = std::vector<RaySegment>();
      hs.path_begin = std::vector<uint32_t>();
    }
  }
  // Whether this job's gathers keep their paths at all: not with more than
  // kPathMovers animated instances, where testing every ray against each of
  // them costs more than the rays it spares (spheres, 66 movers: its record
  // pass 10 % slower, with a third of the replacements' cells taken).
  static constexpr size_t kPathMovers = 8;
  bool paths_on(const Scene& scene) const {
    if (!t_.reuse_paths || t_.delta_max <= 2 || p_.secondary.on) return false;
    size_t animated = 0;
    for (size_t i = 0; i < scene.instances.size(); ++i) animated += scene.instance_animated(i);
    return animated <= kPathMovers;
  }
  // Re-checks may measure the bend from a line (TemporalParams::trend).
  bool trend_on() const {
    return t_.trend && t_.recheck && t_.gradients == TemporalGradients::Interpolated;
  }
  // Whether replacing life `id` keeps the new gather's paths.
  bool keeps_paths(uint32_t id) const { return life_[id].instance < 0 && paths_now_; }
  bool shading_from_versions_ = false;
  int range_first_ = 0, range_last_ = -1;
  int last_frame_ = -1;
  struct Keeping {
    int created = 0, replaced = 0, deleted = 0, reused = 0, estimated = 0;
    int riding = 0;                       // records alive on animated instances, moved with them
    int rechecks = 0, recheck_ended = 0;  // re-estimates at ages 2, 4, 8...; lives they ended
    int cover_ended = 0;                  // lives ended by a mover's changed cover
    double recheck_seconds = 0;
    size_t recheck_hit_bytes = 0;  // hits kept for them, after the frame
    size_t hit_bytes_peak = 0;
    double estimate_seconds = 0;
    uint64_t reused_cells = 0, replaced_cells = 0;  // replacements' cells taken, and all of them
    size_t path_bytes = 0;                          // paths kept for replacements, after the frame
  } frame_stats_;
  // Interpolated mode: what the record pass did at each frame, reported with
  // that frame's shading (the shading pass itself only loads versions). Kept
  // only when this process ran the pass; a cache file read in has none.
  struct PassFrame {
    Keeping keeping;
    RadianceKeeping radiance;
    // The pass's wall time and rays at this frame (the G-buffer and coverage
    // included; at the last frame, the lives gathered again there too).
    double seconds = 0;
    uint64_t rays = 0;
  };
  std::map<int, PassFrame> pass_frames_;
  PassFrame pass_now_;  // the frame being shaded's, or zeros
};

}  // namespace trc
