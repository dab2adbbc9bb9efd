#include "cache/record_store.h"

namespace trc {

uint32_t RecordStore::add(IrradianceRecord r, bool shrink_neighbours) {
  // Neighbour clamping against every record whose influence sphere meets the new one's.
  std::vector<uint32_t> near;
  octree_.query_sphere(r.p, a_ * r.R, [&](uint32_t id) { near.push_back(id); });
  for (uint32_t id : near) {
    const IrradianceRecord& o = records_[id];
    float d = (o.p - r.p).length();
    if (d < a_ * (o.R + r.R)) r.R = std::min(r.R, o.R + d);
  }
  for (uint32_t id : shrink_neighbours ? near : std::vector<uint32_t>()) {
    IrradianceRecord& o = records_[id];
    float d = (o.p - r.p).length();
    // Shrinking keeps the sphere inside its loose node: no re-insertion needed.
    if (d < a_ * (o.R + r.R)) o.R = std::min(o.R, r.R + d);
  }
  uint32_t id;
  if (!free_.empty()) {
    id = *free_.begin();
    free_.erase(free_.begin());
    records_[id] = r;
    alive_[id] = true;
  } else {
    id = uint32_t(records_.size());
    records_.push_back(r);
    alive_.push_back(true);
  }
  octree_.insert(id, r.p, a_ * r.R);
  return id;
}

void RecordStore::remove(uint32_t id) {
  octree_.remove(id);
  alive_[id] = false;
  free_.insert(id);
}

void RecordStore::clear() {
  octree_.clear();
  records_.clear();
  alive_.clear();
  free_.clear();
}

}  // namespace trc
