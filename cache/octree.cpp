#include "cache/octree.h"

#include "renderer/core/error.h"

namespace trc {

SphereOctree::SphereOctree(const Imath::Box3f& bounds, int max_depth) : max_depth_(max_depth) {
  Node root;
  V3f size = bounds.isEmpty() ? V3f(1) : bounds.size();
  root.center = bounds.isEmpty() ? V3f(0) : bounds.center();
  root.half = 0.5f * std::max(size.x, std::max(size.y, size.z)) * 1.01f + 1e-4f;
  std::fill(std::begin(root.child), std::end(root.child), kNone);
  nodes_.push_back(root);
}

void SphereOctree::clear() {
  Node root = nodes_[0];
  root.items.clear();
  std::fill(std::begin(root.child), std::end(root.child), kNone);
  nodes_.assign(1, root);
  where_.clear();
  overflow_.clear();
  count_ = 0;
}

void SphereOctree::insert(uint32_t id, const V3f& c, float radius) {
  if (id >= where_.size()) where_.resize(size_t(id) + 1);
  TRC_CHECK(where_[id].node == kNone, "octree id " + std::to_string(id) + " inserted twice");
  ++count_;
  const Node& root = nodes_[0];
  if (std::abs(c.x - root.center.x) > root.half || std::abs(c.y - root.center.y) > root.half ||
      std::abs(c.z - root.center.z) > root.half || !(radius < 1e30f)) {
    where_[id] = {kOverflow, uint32_t(overflow_.size())};
    overflow_.push_back({id, c, radius});
    return;
  }
  int32_t ni = 0;
  for (int depth = 0; depth < max_depth_; ++depth) {
    const Node& n = nodes_[size_t(ni)];
    float child_half = 0.5f * n.half;
    if (radius > child_half) break;  // the child's loose bounds could not hold the sphere
    int octant =
        (c.x > n.center.x ? 1 : 0) | (c.y > n.center.y ? 2 : 0) | (c.z > n.center.z ? 4 : 0);
    if (n.child[octant] == kNone) {
      Node child;
      child.half = child_half;
      child.center = n.center + V3f(octant & 1 ? child_half : -child_half,
                                    octant & 2 ? child_half : -child_half,
                                    octant & 4 ? child_half : -child_half);
      std::fill(std::begin(child.child), std::end(child.child), kNone);
      int32_t new_index = int32_t(nodes_.size());
      nodes_.push_back(std::move(child));  // invalidates n
      nodes_[size_t(ni)].child[octant] = new_index;
    }
    ni = nodes_[size_t(ni)].child[octant];
  }
  Node& n = nodes_[size_t(ni)];
  where_[id] = {ni, uint32_t(n.items.size())};
  n.items.push_back(
      {id, c,
       radius * (1.f + 1e-4f) + 1e-6f * (std::abs(c.x) + std::abs(c.y) + std::abs(c.z) + 1.f)});
}

void SphereOctree::remove(uint32_t id) {
  TRC_CHECK(contains(id), "octree id " + std::to_string(id) + " is not present");
  Slot s = where_[id];
  std::vector<Item>& items = s.node == kOverflow ? overflow_ : nodes_[size_t(s.node)].items;
  Item last = items.back();
  items[s.index] = last;
  where_[last.id].index = s.index;
  items.pop_back();
  where_[id] = Slot();
  --count_;
}

size_t SphereOctree::memory_bytes() const {
  size_t b = nodes_.capacity() * sizeof(Node) + where_.capacity() * sizeof(Slot) +
             overflow_.capacity() * sizeof(Item);
  for (const Node& n : nodes_) b += n.items.capacity() * sizeof(Item);
  return b;
}

}  // namespace trc
