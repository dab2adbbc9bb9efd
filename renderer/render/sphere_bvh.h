// A bounding volume hierarchy over spheres, for "does any of them meet this
// query" tests that stop at the first one (pure geometry). The reprojection
// asks it for every kept gather hit whether a moving object came near the
// hit's shadow rays: a loop over the movers made that O(hits x movers) (4 %
// of spheres' record pass with 66 movers; a crowd of hundreds would be
// dominated by it).
//
// Conservative by construction: a node is skipped only when the query's box
// test says that its box, which holds every sphere below it grown by `pad`,
// cannot meet the query; the exact test of each sphere then decides. So any()
// answers as the loop over all spheres with the same exact test does,
// whatever the order.
#pragma once

#include <Imath/ImathBox.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "renderer/core/math.h"

namespace trc {

struct BoundingSphere {
  V3f c{0};
  float r = 0;
};

// The largest absolute coordinate: the scale at which float tests round.
inline float max_abs(const V3f& v) {
  return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

class SphereBvh {
 public:
  SphereBvh() = default;
  // Each sphere's box is grown by `pad` (absolute) and a relative 1e-5 of
  // its coordinates' size, so that box tests in float never skip a sphere
  // whose exact test, with its own margin below pad, would pass.
  SphereBvh(const std::vector<BoundingSphere>& spheres, float pad) {
    if (spheres.empty()) return;
    std::vector<Leaf> items(spheres.size());
    for (size_t i = 0; i < spheres.size(); ++i) {
      const BoundingSphere& s = spheres[i];
      float scale = std::max(max_abs(s.c), s.r);
      float g = s.r + pad + 1e-5f * scale;
      items[i] = {uint32_t(i), Imath::Box3f(s.c - V3f(g), s.c + V3f(g))};
    }
    nodes_.reserve(2 * items.size());
    nodes_.emplace_back();
    fill(0, items, 0, items.size());
    order_.reserve(items.size());
    for (const Leaf& l : items) order_.push_back(l.id);
  }

  size_t size() const { return order_.size(); }

  // True when test(i) holds for some sphere i inside a node whose box
  // meets(box) accepts.
  template <class Meets, class Test>
  bool any(Meets&& meets, Test&& test) const {
    if (nodes_.empty()) return false;
    uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (!meets(n.box)) continue;
      if (n.count > 0) {
        for (uint32_t k = 0; k < n.count; ++k)
          if (test(order_[n.first + k])) return true;
      } else {
        stack[top++] = n.first;  // the left child
        stack[top++] = n.first + 1;
      }
    }
    return false;
  }

 private:
  struct Leaf {
    uint32_t id;
    Imath::Box3f box;
  };
  struct Node {
    Imath::Box3f box;
    uint32_t first = 0;  // a leaf's first item in order_, else its left child (right: first + 1)
    uint32_t count = 0;  // items of a leaf; 0 for an inner node
  };
  static constexpr size_t kLeafSize = 4;

  // Node `at` (placed already) for items [b, e), split at the median of
  // the widest axis of their centres; its children next to each other, so
  // one index finds both. Depth is about log2(n / 4), far below the stack's 64.
  void fill(uint32_t at, std::vector<Leaf>& items, size_t b, size_t e) {
    Imath::Box3f box, centres;
    for (size_t i = b; i < e; ++i) {
      box.extendBy(items[i].box);
      centres.extendBy(items[i].box.center());
    }
    nodes_[at].box = box;
    if (e - b <= kLeafSize) {
      nodes_[at].first = uint32_t(b);
      nodes_[at].count = uint32_t(e - b);
      return;
    }
    int axis = int(centres.majorAxis());
    size_t mid = b + (e - b) / 2;
    std::nth_element(items.begin() + long(b), items.begin() + long(mid), items.begin() + long(e),
                     [axis](const Leaf& x, const Leaf& y) {
                       return x.box.center()[axis] < y.box.center()[axis];
                     });
    uint32_t left = uint32_t(nodes_.size());
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[at].first = left;
    fill(left, items, b, mid);
    fill(left + 1, items, mid, e);
  }

  std::vector<Node> nodes_;
  std::vector<uint32_t> order_;  // sphere ids, leaves' items in order
};

// Whether the segment [a, b] meets the box (slab test, closed box).
inline bool segment_meets_box(const V3f& a, const V3f& b, const Imath::Box3f& box) {
  float t0 = 0.f, t1 = 1.f;
  V3f d = b - a;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-30f) {
      if (a[k] < box.min[k] || a[k] > box.max[k]) return false;
      continue;
    }
    float inv = 1.f / d[k];
    float u = (box.min[k] - a[k]) * inv, v = (box.max[k] - a[k]) * inv;
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u);
    t1 = std::min(t1, v);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace trc
