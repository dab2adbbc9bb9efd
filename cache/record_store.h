// The records alive and their octree. Ids are stable while a record lives
// and are reused after removal (lowest free id first, so the ids a job
// produces do not depend on thread count).
#pragma once

#include <Imath/ImathBox.h>

#include <set>
#include <vector>

#include "cache/octree.h"
#include "cache/record.h"

namespace trc {

class RecordStore {
 public:
  RecordStore(const Imath::Box3f& bounds, float a) : octree_(bounds), a_(a) {}

  // Inserts with neighbour clamping (Krivanek et al. 2006): the new radius and
  // (when `shrink_neighbours`) its neighbours' obey R_i <= R_j + |p_i - p_j|.
  // Returns the id.
  uint32_t add(IrradianceRecord r, bool shrink_neighbours = true);
  void remove(uint32_t id);
  void clear();

  const IrradianceRecord& operator[](uint32_t id) const { return records_[id]; }
  IrradianceRecord& at(uint32_t id) { return records_[id]; }
  bool alive(uint32_t id) const { return id < alive_.size() && alive_[id]; }
  size_t size() const { return octree_.size(); }
  uint32_t id_bound() const { return uint32_t(records_.size()); }  // ids are below this
  float accuracy() const { return a_; }
  const SphereOctree& octree() const { return octree_; }
  size_t memory_bytes() const {
    return records_.capacity() * sizeof(IrradianceRecord) + alive_.capacity() / 8 + octree_.memory_bytes();
  }

 private:
  SphereOctree octree_;
  std::vector<IrradianceRecord> records_;
  std::vector<bool> alive_;
  std::set<uint32_t> free_;
  float a_;
};

}  // namespace trc
