// Many-light sampling by a tree of light bounds, after pbrt-v4's
// BVHLightSampler: each pick walks from the root and takes a child in
// proportion to its importance() at the shading point, so a point gets its
// samples from the emitters that can light it (near, facing it, in front of
// it) rather than in proportion to power alone. The lantern of
// japanese_interior is 2,200 one-sided triangles: by power, half of its
// samples landed on triangles that face away from the point lit.
// Built once a frame from the frame's emitters (pure: no scene, no rays).
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/render/light_bounds.h"

namespace trc {

class LightBvh {
 public:
  LightBvh() = default;
  // One bounds per emitter; those of zero (or non-finite) power are never picked.
  explicit LightBvh(const std::vector<LightBounds>& emitters);

  bool empty() const { return nodes_.empty(); }
  // An emitter for point p (geometric normal n), with its probability; -1
  // when none can light p. With `rescaled`, a fresh uniform number in
  // [0, 1) for the point on the emitter: u's position within its share at
  // the last level (the first levels rescale u, deeper ones hash it: see
  // kRescaledLevels), so the same u gives the same number.
  int pick(float u, const V3f& p, const V3f& n, float& pmf, float* rescaled = nullptr) const;
  // The probability that pick() at (p, n) returns `emitter`: the same
  // products, so the same float for the same inputs.
  float pmf(int emitter, const V3f& p, const V3f& n) const;
  int depth() const { return depth_; }

 private:
  // What importance() reads of a node, precomputed and packed in 48 bytes.
  struct Node {
    V3f c;        // the box's centre
    float r = 0;  // its half-diagonal (the bounding sphere about c)
    V3f w;        // the normals' cone
    float cos_o = 1, sin_o = 0;
    float phi = 0;
    uint32_t index = 0;  // leaf: the emitter; interior: the second child (the first is next)
    uint8_t leaf = 0, two_sided = 0;
  };
  static Node pack(const LightBounds& b);
  static float importance(const Node& node, const V3f& p, const V3f& n);
  int build(std::vector<std::pair<int, LightBounds>>& items, size_t begin, size_t end,
            uint64_t trail, int depth);

  std::vector<Node> nodes_;
  std::vector<uint64_t> trail_;   // per emitter: the children taken from the root, LSB first
  std::vector<uint8_t> in_tree_;  // per emitter: 0 when never picked (no power)
  int depth_ = 0;
};

}  // namespace trc
