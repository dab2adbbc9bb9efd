#include "renderer/render/light_bvh.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "renderer/core/sampler.h"

namespace trc {
namespace {

constexpr int kBuckets = 12;
// The walk's first levels take the rescaled u (a pixel's stratified values
// stay stratified over the tree's top); deeper ones a hash of u. Rescaling
// all the way, a change of a child's share near the root by e moves the
// final number by e over the pick's probability, so as the camera moved a
// sample landed on another triangle every frame: japanese_interior's trc
// flicker was 0.00448 against the power pick's 0.00357. With a hash (the
// same value every frame, as u is), a deep level's choice changes only for
// the samples within e of its split. Measured (docs/benchmarks.md), levels
// rescaled: all, japanese_interior flicker 0.00448, RMSE 0.00759, 64 lamps
// RMSE 0.0355; 6: 0.00386, 0.00776, 0.0358; 3: 0.00380, 0.00776, 0.0666
// (the lamps' choice among near ones lost its stratification).
constexpr int kRescaledLevels = 6;
// Past this depth splits are by count, so a trail fits in 64 bits (32 + log2 n).
constexpr int kSahDepth = 32;

// pbrt-v4's split cost: power times the solid angle the bounds' normals and
// emission cover, times the box's area, and a penalty for thin boxes split
// along their thin axis.
float split_cost(const LightBounds& b, const Imath::Box3f& parent, int axis) {
  if (b.phi == 0.f) return 0.f;
  float to = std::acos(std::clamp(b.cos_o, -1.f, 1.f));
  float te = std::acos(std::clamp(b.cos_e, -1.f, 1.f));
  float tw = std::min(to + te, kPi);
  float sin_o = safe_sqrt(1.f - b.cos_o * b.cos_o);
  float m_omega =
      2.f * kPi * (1.f - b.cos_o) +
      kPi / 2.f * (2.f * tw * sin_o - std::cos(to - 2.f * tw) - 2.f * to * sin_o + b.cos_o);
  V3f pd = parent.max - parent.min;
  float kr = pd[axis] > 0.f ? std::max(pd.x, std::max(pd.y, pd.z)) / pd[axis] : 1.f;
  V3f d = b.box.max - b.box.min;
  float area = 2.f * (d.x * d.y + d.y * d.z + d.z * d.x);
  return b.phi * m_omega * kr * area;
}

V3f centroid(const LightBounds& b) {
  return (b.box.min + b.box.max) * 0.5f;
}

// Which of the kBuckets slices of the centroids' box `cbox` along `axis` holds b.
int bucket_of(const LightBounds& b, const Imath::Box3f& cbox, int axis) {
  float ext = cbox.max[axis] - cbox.min[axis];
  int k = int(float(kBuckets) * ((centroid(b)[axis] - cbox.min[axis]) / ext));
  return std::clamp(k, 0, kBuckets - 1);
}

}  // namespace

LightBvh::LightBvh(const std::vector<LightBounds>& emitters) {
  trail_.assign(emitters.size(), 0);
  in_tree_.assign(emitters.size(), 0);
  std::vector<std::pair<int, LightBounds>> items;
  for (size_t i = 0; i < emitters.size(); ++i) {
    const LightBounds& b = emitters[i];
    if (b.phi > 0.f && std::isfinite(b.phi) && !b.box.isEmpty()) items.emplace_back(int(i), b);
  }
  if (items.empty()) return;
  nodes_.reserve(2 * items.size() - 1);
  build(items, 0, items.size(), 0, 0);
}

int LightBvh::build(std::vector<std::pair<int, LightBounds>>& items, size_t begin, size_t end,
                    uint64_t trail, int depth) {
  depth_ = std::max(depth_, depth);
  if (end - begin == 1) {
    int n = int(nodes_.size());
    Node leaf = pack(items[begin].second);
    leaf.index = uint32_t(items[begin].first);
    leaf.leaf = 1;
    nodes_.push_back(leaf);
    trail_[size_t(leaf.index)] = trail;
    in_tree_[size_t(leaf.index)] = 1;
    return n;
  }
  LightBounds all;
  Imath::Box3f cbox;
  for (size_t i = begin; i < end; ++i) {
    all = bounds_union(all, items[i].second);
    cbox.extendBy(centroid(items[i].second));
  }
  // The cheapest of the bucket splits along the three axes.
  float best = INFINITY;
  int best_axis = -1, best_bucket = -1;
  V3f ext = cbox.max - cbox.min;
  for (int axis = 0; axis < 3 && depth < kSahDepth; ++axis) {
    if (!(ext[axis] > 0.f)) continue;
    LightBounds bucket[kBuckets];
    for (size_t i = begin; i < end; ++i) {
      LightBounds& bk = bucket[bucket_of(items[i].second, cbox, axis)];
      bk = bounds_union(bk, items[i].second);
    }
    // above[k]: buckets k + 1 and up; the split after bucket k has below = 0..k.
    LightBounds above[kBuckets], below;
    for (int k = kBuckets - 2; k >= 0; --k) above[k] = bounds_union(above[k + 1], bucket[k + 1]);
    for (int split = 0; split < kBuckets - 1; ++split) {
      below = bounds_union(below, bucket[split]);
      if (below.phi == 0.f || above[split].phi == 0.f) continue;
      float cost = split_cost(below, all.box, axis) + split_cost(above[split], all.box, axis);
      if (cost < best) best = cost, best_axis = axis, best_bucket = split;
    }
  }
  size_t mid;
  if (best_axis >= 0) {
    int axis = best_axis;
    auto it = std::partition(items.begin() + long(begin), items.begin() + long(end),
                             [&](const std::pair<int, LightBounds>& item) {
                               return bucket_of(item.second, cbox, axis) <= best_bucket;
                             });
    mid = size_t(it - items.begin());
  } else {  // deep, or all centroids at one point: halves by count along the longest axis
    int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
    mid = (begin + end) / 2;
    std::nth_element(items.begin() + long(begin), items.begin() + long(mid),
                     items.begin() + long(end), [&](const auto& a, const auto& b) {
                       float ca = centroid(a.second)[axis], cb = centroid(b.second)[axis];
                       return ca < cb || (ca == cb && a.first < b.first);
                     });
  }
  int n = int(nodes_.size());
  nodes_.push_back(pack(all));
  build(items, begin, mid, trail, depth + 1);
  uint32_t second = uint32_t(build(items, mid, end, trail | (uint64_t(1) << depth), depth + 1));
  nodes_[size_t(n)].index = second;
  return n;
}

LightBvh::Node LightBvh::pack(const LightBounds& b) {
  Node n;
  n.c = centroid(b);
  n.r = (b.box.max - b.box.min).length() * 0.5f;
  n.w = b.w;
  n.cos_o = b.cos_o;
  n.sin_o = safe_sqrt(1.f - b.cos_o * b.cos_o);
  n.phi = b.phi;
  n.two_sided = b.two_sided;
  return n;
}

// How much light a node's emitters may send to point p of geometric normal
// n (a reflecting surface: only its front side receives), after pbrt-v4's
// LightBounds::Importance, for triangles (cos_e = 0: each emits over its
// hemisphere). A bound's shape, not a value: power times the largest cosine
// at the emitters (the angle from the normals' cone to p, less the box's
// spread seen from p) and at p (from n to the box, less that spread), over
// the squared distance to the box's centre (at least its squared
// half-diagonal: a point in the box gets no infinite weight). Zero only
// where neither cosine can be positive. The same function in pick() and
// pmf() (compiled without FMA contraction: CMakeLists.txt), so both give
// the same float.
float LightBvh::importance(const Node& b, const V3f& p, const V3f& n) {
  V3f v = p - b.c;  // centre to p
  float d2 = v.length2();
  if (d2 <= b.r * b.r) return b.phi / std::max(d2, b.r * b.r);  // p in the bounding sphere
  float inv_d = 1.f / std::sqrt(d2);
  float sin_b = b.r * inv_d, cos_b = safe_sqrt(1.f - sin_b * sin_b);
  float cos_w = b.w.dot(v) * inv_d;
  if (b.two_sided) cos_w = std::abs(cos_w);
  float cos_l = 1.f;
  if (cos_w < b.cos_o) {  // p outside the normals' cone: by how much, less the box's spread
    float sin_w = safe_sqrt(1.f - cos_w * cos_w);
    float cos_x = cos_w * b.cos_o + sin_w * b.sin_o, sin_x = sin_w * b.cos_o - cos_w * b.sin_o;
    cos_l = cos_x > cos_b ? 1.f : cos_x * cos_b + sin_x * sin_b;
    if (cos_l <= 0.f) return 0.f;
  }
  float cos_i = -n.dot(v) * inv_d;  // at p: from n to the box's centre, less its spread
  float cos_p = 1.f;
  if (cos_i < cos_b) {
    float sin_i = safe_sqrt(1.f - cos_i * cos_i);
    cos_p = cos_i * cos_b + sin_i * sin_b;
    if (cos_p <= 0.f) return 0.f;
  }
  return b.phi * cos_l * cos_p * (inv_d * inv_d);
}

int LightBvh::pick(float u, const V3f& p, const V3f& n, float& pmf, float* rescaled) const {
  pmf = 0.f;
  if (nodes_.empty()) return -1;
  float prob = 1.f;
  size_t i = 0;
  uint32_t bits;
  std::memcpy(&bits, &u, 4);
  for (int level = 0;; ++level) {
    if (level >= kRescaledLevels)
      u = float(mix64(hash_key(bits, uint64_t(level))) >> 40) * 0x1p-24f;
    const Node& node = nodes_[i];
    if (node.leaf) {
      // A lone emitter is the root: it too must be able to light p.
      if (i == 0 && !(importance(node, p, n) > 0.f)) return -1;
      pmf = prob;
      if (rescaled) *rescaled = std::min(u, 0x1.fffffep-1f);
      return int(node.index);
    }
    size_t c0 = i + 1, c1 = node.index;
    float w0 = importance(nodes_[c0], p, n), w1 = importance(nodes_[c1], p, n);
    if (!(w0 + w1 > 0.f)) return -1;
    float p0 = w0 / (w0 + w1);
    if (u < p0) {
      u = std::min(u / p0, 0x1.fffffep-1f);
      prob *= p0;
      i = c0;
    } else {
      float p1 = 1.f - p0;
      u = std::min((u - p0) / p1, 0x1.fffffep-1f);
      prob *= p1;
      i = c1;
    }
  }
}

float LightBvh::pmf(int emitter, const V3f& p, const V3f& n) const {
  if (emitter < 0 || size_t(emitter) >= in_tree_.size() || !in_tree_[size_t(emitter)]) return 0.f;
  uint64_t trail = trail_[size_t(emitter)];
  float prob = 1.f;
  size_t i = 0;
  for (int level = 0;; ++level) {
    const Node& node = nodes_[i];
    if (node.leaf) return i == 0 && !(importance(node, p, n) > 0.f) ? 0.f : prob;
    size_t c0 = i + 1, c1 = node.index;
    float w0 = importance(nodes_[c0], p, n), w1 = importance(nodes_[c1], p, n);
    if (!(w0 + w1 > 0.f)) return 0.f;
    float p0 = w0 / (w0 + w1);
    if ((trail >> level) & 1) {
      prob *= 1.f - p0;
      i = c1;
    } else {
      prob *= p0;
      i = c0;
    }
  }
}

}  // namespace trc
