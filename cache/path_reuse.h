// Which cells of a record's kept gather (hits and paths kept) a gather of the
// same record at a later frame would trace again ray for ray (pure geometry).
//
// A cell's path depends on the scene only through what its rays meet. Where
// none of them comes near an instance that moved between the two frames (a
// sphere around it at both, from movers_between), each ray meets the same
// surface or escapes as it did, so the path draws the same samples from its
// cell's stream and gives the same radiance bit for bit. The caller checks
// the rest of that premise: the same lights, the same key, and a gather made
// from the same origin and normal (hemisphere_gather's `from`).
#pragma once

#include <cstdint>
#include <vector>

#include "cache/hemisphere.h"
#include "renderer/render/frame_change.h"
#include "renderer/render/sphere_bvh.h"

namespace trc {

// A mover at one frame: the snapshot's sphere around it and, for a rigid
// one, its mesh's object-space box and the matrix into that space (a box
// fits a cube 2.7 times tighter than its sphere).
struct MoverPose {
  BoundingSphere sphere;
  bool boxed = false;
  M44f to_object;
  Imath::Box3f box;
  float margin = 0;  // the box test's, in object space: a world margin through to_object
};
// The instances that moved (or deformed) between two snapshots, each at both
// frames: a path at `after` is the one at `before` when it meets neither
// (what the mover did in between does not matter). False, with none, where
// the snapshots cannot be compared or their lights differ (movers_between).
bool mover_poses(const FrameSnapshot& before, const FrameSnapshot& after, const Scene& scene,
                 std::vector<MoverPose>& out);

class MoverReach {
 public:
  explicit MoverReach(std::vector<MoverPose> movers);
  // Whether the segment comes within a mover's sphere (with a margin for ray
  // offsets and rounding). A ray to infinity is tested to beyond every mover.
  bool near(const RaySegment& s) const;

 private:
  // Up to this many poses a loop: the tree's boxes cost more than the tests they spare.
  static constexpr size_t kLoopPoses = 16;
  bool near_pose(const MoverPose& m, const V3f& a, const V3f& b, float scale) const;
  std::vector<MoverPose> movers_;
  SphereBvh tree_;
  BoundingSphere all_;  // around every mover
};

// Per cell of `g` (its path_begin and path filled): 1 when none of its rays
// is near a mover.
std::vector<uint8_t> unchanged_cells(const HemisphereSamples& g, const MoverReach& reach);

}  // namespace trc
