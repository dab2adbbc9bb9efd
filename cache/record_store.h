// The records alive and their octree, for any record kind with p, n, R.
// Ids are stable while a record lives and are reused after removal (lowest
// free id first, so the ids a job produces do not depend on thread count).
#pragma once

#include <Imath/ImathBox.h>

#include <algorithm>
#include <set>
#include <vector>

#include "cache/octree.h"
#include "cache/record.h"

namespace trc {

template <class Rec>
class BasicRecordStore {
 public:
  using Record = Rec;
  BasicRecordStore(const Imath::Box3f& bounds, float a) : octree_(bounds), a_(a) {}

  // Inserts with neighbour clamping (Krivanek et al. 2006): the new radius and
  // (when `shrink_neighbours`) its neighbours' obey R_i <= R_j + |p_i - p_j|.
  // Returns the id.
  uint32_t add(Rec r, bool shrink_neighbours = true) {
    std::vector<uint32_t> near;
    octree_.query_sphere(r.p, a_ * r.R, [&](uint32_t id) { near.push_back(id); });
    // In id order: the radius shrinks as it goes, so the result must not depend
    // on how the octree happens to be laid out.
    std::sort(near.begin(), near.end());
    for (uint32_t id : near) {
      const Rec& o = records_[id];
      float d = (o.p - r.p).length();
      if (d < a_ * (o.R + r.R)) r.R = std::min(r.R, o.R + d);
    }
    if (shrink_neighbours)
      for (uint32_t id : near) {
        Rec& o = records_[id];
        float d = (o.p - r.p).length();
        // Shrinking keeps the sphere inside its loose node: no re-insertion needed.
        if (d < a_ * (o.R + r.R)) o.R = std::min(o.R, r.R + d);
      }
    uint32_t id;
    if (!free_.empty()) {
      id = *free_.begin();
      free_.erase(free_.begin());
      records_[id] = std::move(r);
      alive_[id] = true;
    } else {
      id = uint32_t(records_.size());
      records_.push_back(std::move(r));
      alive_.push_back(true);
    }
    octree_.insert(id, records_[id].p, a_ * records_[id].R);
    return id;
  }
  // A new record in the place of `id` (same id; the paper's replacement at
  // the same location). No neighbour clamping: the neighbourhood was settled.
  void replace(uint32_t id, Rec r) {
    records_[id] = std::move(r);
    octree_.update(id, records_[id].p, a_ * records_[id].R);
  }
  // Puts a record at a given id (loading a record pass's state); no clamping.
  void insert_at(uint32_t id, Rec r) {
    if (records_.size() <= id) {
      for (uint32_t i = uint32_t(records_.size()); i < id; ++i) free_.insert(i);
      records_.resize(size_t(id) + 1);
      alive_.resize(size_t(id) + 1, false);
    }
    free_.erase(id);
    records_[id] = std::move(r);
    alive_[id] = true;
    octree_.insert(id, records_[id].p, a_ * records_[id].R);
  }
  void remove(uint32_t id) {
    octree_.remove(id);
    alive_[id] = false;
    free_.insert(id);
  }
  void clear() {
    octree_.clear();
    records_.clear();
    alive_.clear();
    free_.clear();
  }

  const Rec& operator[](uint32_t id) const { return records_[id]; }
  Rec& at(uint32_t id) { return records_[id]; }
  bool alive(uint32_t id) const { return id < alive_.size() && alive_[id]; }
  size_t size() const { return octree_.size(); }
  uint32_t id_bound() const { return uint32_t(records_.size()); }  // ids are below this
  float accuracy() const { return a_; }
  const SphereOctree& octree() const { return octree_; }
  // Records (with what they own on the heap) and the octree.
  size_t memory_bytes() const {
    size_t b = records_.capacity() * sizeof(Rec) + alive_.capacity() / 8 + octree_.memory_bytes();
    for (const Rec& r : records_) b += heap_bytes(r);
    return b;
  }

 private:
  SphereOctree octree_;
  std::vector<Rec> records_;
  std::vector<bool> alive_;
  std::set<uint32_t> free_;
  float a_;
};

using RecordStore = BasicRecordStore<IrradianceRecord>;

}  // namespace trc
