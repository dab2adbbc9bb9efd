// A loose octree of spheres (records' spheres of influence), keyed by radius:
// an item lives in the deepest node whose half-size is at least its radius,
// so it lies inside the node's loose bounds (twice the cell). Removal and
// update are O(1) through a back reference per id. Each item keeps its
// sphere beside its id, so a query calls back only for the spheres that
// (within float rounding) contain the point: the records' weight tests, not
// the traversal, set the cost.
//
// Concurrency: query(), any() and query_sphere() are const and may run on many
// threads at once; insert/remove/update must not overlap them. Callers add
// records in deterministic batches between query phases.
#pragma once

#include <Imath/ImathBox.h>

#include <cstdint>
#include <vector>

#include "renderer/core/math.h"

namespace trc {

class SphereOctree {
 public:
  explicit SphereOctree(const Imath::Box3f& bounds, int max_depth = 20);

  void insert(uint32_t id, const V3f& center, float radius);
  void remove(uint32_t id);
  void update(uint32_t id, const V3f& center, float radius) {
    remove(id);
    insert(id, center, radius);
  }
  bool contains(uint32_t id) const { return id < where_.size() && where_[id].node != kNone; }
  void clear();

  // fn(id) for every item whose sphere contains p, and maybe a few just
  // outside it (a relative slack of 1e-4: a superset, whatever the rounding).
  template <class F>
  void query(const V3f& p, F&& fn) const {
    query_sphere(p, 0.f, fn);
  }
  // Whether pred(id) holds for some item whose sphere contains p (the same
  // superset as query's); stops at the first that does.
  template <class F>
  bool any(const V3f& p, F&& pred) const {
    for (const Item& it : overflow_)
      if (pred(it.id)) return true;
    return visit(0, p, 0.f, pred);
  }
  // fn(id) for every item whose sphere intersects the sphere (c, r), likewise.
  template <class F>
  void query_sphere(const V3f& c, float r, F&& fn) const {
    for (const Item& it : overflow_) fn(it.id);
    auto never_stop = [&fn](uint32_t id) {
      fn(id);
      return false;
    };
    visit(0, c, r, never_stop);
  }

  size_t size() const { return count_; }
  size_t memory_bytes() const;

 private:
  static constexpr int32_t kNone = -1;
  static constexpr int32_t kOverflow = -2;
  struct Item {
    uint32_t id;
    V3f center;
    float reach;  // the radius grown by the slack
  };
  struct Node {
    V3f center;
    float half;
    int32_t child[8];
    std::vector<Item> items;
  };
  struct Slot {
    int32_t node = kNone;
    uint32_t index = 0;
  };

  // The one traversal: pred(id) for every item whose sphere meets (p, r),
  // until one returns true (then true).
  template <class F>
  bool visit(int32_t ni, const V3f& p, float r, F& pred) const {
    const Node& n = nodes_[size_t(ni)];
    float reach = 2.f * n.half + r;  // loose bounds, grown by the query radius
    if (std::abs(p.x - n.center.x) > reach || std::abs(p.y - n.center.y) > reach ||
        std::abs(p.z - n.center.z) > reach)
      return false;
    for (const Item& it : n.items) {
      float d = it.reach + r;
      if ((p - it.center).length2() <= d * d && pred(it.id)) return true;
    }
    for (int32_t c : n.child)
      if (c != kNone && visit(c, p, r, pred)) return true;
    return false;
  }

  std::vector<Node> nodes_;
  std::vector<Slot> where_;     // per id
  std::vector<Item> overflow_;  // items outside the root cell (never filtered)
  int max_depth_;
  size_t count_ = 0;
};

}  // namespace trc
