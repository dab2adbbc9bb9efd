// A secondary irradiance cache: the light that reaches a record's gather
// hits from their own further bounces, interpolated from coarser records
// placed at gather hits on demand (Ward's ambient bounces; the two-level
// caches of production renderers) instead of one fresh path per hit. Its
// records are ordinary irradiance records (Ward's weight, rotation and
// translation gradients, neighbour clamping) with world-space radius clamps,
// since a gather hit has no pixel footprint.
//
// Determinism. Primary records are gathered in parallel batches; while a
// batch runs the shared store is read-only. Each primary gather looks up the
// shared store together with its own view: the secondary records that this
// gather itself made, from keys of its own. Between batches commit() merges
// the submitted views in key order, and drops a record that the store
// already covers at its own point by then. So what a gather sees depends on
// the batches before it and its own samples, never on the thread count.
#pragma once

#include <Imath/ImathBox.h>

#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "cache/hemisphere.h"
#include "cache/record_grid.h"
#include "cache/record_store.h"

namespace trc {

struct SecondaryParams {
  bool on = false;     // /ic/further_bounces = "cache"; else each gather hit continues a path
  float a = 0.4f;      // accuracy of the secondary records (Ward's a)
  int M = 16, N = 16;  // their hemisphere cells
  // Clamps of a record's reach a R, as fractions of the scene's bounding-box
  // diagonal (the primary records clamp theirs in pixels).
  float min_radius = 0.02f, max_radius = 0.25f;
};

struct SecondaryStats {
  uint64_t lookups = 0;  // gather hits that took their further bounces from the cache
  uint64_t made = 0;     // secondary records gathered (those merged away included)
  uint64_t kept = 0;     // of them, merged into the shared store
  uint64_t rays = 0;     // traced by their gathers (also counted in the records' rays)
  uint64_t carried = 0;  // trc: records carried into this frame from the last
  uint64_t ended = 0;    // trc: records whose light changed by a_t or more since birth
};

// What a secondary record needs to outlive its frame (trc): its gather's
// kept hits, its sample stream and the instance it lies on.
struct SecondaryLife {
  HemisphereSamples hits;  // empty unless the cache keeps hits
  uint64_t key = 0;
  int instance = -1;
  int born = 0;
};

class SecondaryCache {
 public:
  // Gathers a secondary record at (p, n) from the sample stream `key`, adding
  // its rays; with `keep`, its hits go there.
  using Make =
      std::function<IrradianceRecord(const V3f& p, const V3f& n, const V3f& ng, uint64_t key,
                                     uint64_t& rays, HemisphereSamples* keep)>;

  // Empties the cache over a scene of these bounds. With `keep_hits`, each
  // record keeps its gather's hits, for carry().
  void reset(const Imath::Box3f& scene_bounds, const SecondaryParams& p, bool keep_hits = false);
  // The next frame (trc): the records for which keep(record, life) holds stay,
  // in their order, over the new frame's bounds; the others are gone. Never
  // while a gather runs; keep() may be called from many threads at once.
  using Keep = std::function<bool(const IrradianceRecord&, const SecondaryLife&)>;
  void carry(const Imath::Box3f& scene_bounds, const Keep& keep);
  bool keeps_hits() const { return keep_hits_; }
  // What the records' kept hits hold (the shared store's; not a view's).
  uint64_t hit_bytes() const;
  size_t size() const { return store_ ? store_->size() : 0; }
  // World-space radius clamps (the parameters' fractions of the diagonal).
  float min_radius() const { return r_min_; }
  float max_radius() const { return r_max_; }

  // One primary gather's window on the cache; used by one thread.
  class View {
   public:
    View() = default;

   private:
    friend class SecondaryCache;
    uint64_t key_ = 0;
    std::vector<IrradianceRecord> local_;  // few: scanned whole
    std::vector<SecondaryLife> lives_;     // beside local_
    uint64_t lookups_ = 0, rays_ = 0;
  };
  View view(uint64_t key) const;

  // Irradiance at (p, n) from the shared records and the view's, weighted
  // together; where none covers the point, a record is made there (stream
  // derived from the view's key and `salt`) and joins the view. Adds the
  // rays traced to `rays`.
  // `instance` and `frame`: where the point lies, and when (a new record's life).
  Color irradiance(View& v, const V3f& p, const V3f& n, const V3f& ng, int instance, int frame,
                   uint64_t salt, const Make& make, uint64_t& rays) const;

  // Hands a finished view over (any thread); commit() merges it.
  void submit(View&& v);
  // Merges the submitted views in key order. Never while a gather runs.
  void commit();

  // Counters since the last call.
  SecondaryStats take_stats();

 private:
  void index(const Imath::Box3f& scene_bounds);  // bounds_ and an empty store and grid over them
  void add(const IrradianceRecord& r, SecondaryLife&& life);
  std::unique_ptr<RecordStore> store_;  // records, and neighbour clamping as they merge
  std::vector<SecondaryLife> lives_;    // per id
  RecordGrid grid_;                     // the look-ups' index: cells twice the smallest reach
  Imath::Box3f bounds_;
  float a_ = 0.4f, r_min_ = 0, r_max_ = 0, min_fraction_ = 0.02f;
  bool keep_hits_ = false;
  std::mutex mutex_;
  std::vector<View> pending_;
  SecondaryStats stats_;
};

}  // namespace trc
