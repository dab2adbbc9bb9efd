// What changed from one frame to the next, for the reprojection's shortcut:
// the direct light leaving a static surface point x is the same next frame
// when the lights are the same and no moving object came near any of x's
// shadow rays. Conservative: a shadow ray from x ends at some point of the
// lights' bounding sphere (c, r), so at a fraction s of the way it is within
// s r of the segment [x, c]; a moving object whose bounding sphere (at either
// frame) clears that cone cannot have touched it.
#pragma once

#include <vector>

#include "renderer/render/integrator.h"
#include "renderer/render/sphere_bvh.h"

namespace trc {

// What of a frame the next one is compared with (copies: the accel moves on).
struct FrameSnapshot {
  int frame = -1;
  SceneState state;
  FrameLights lights;
  std::vector<BoundingSphere> animated;  // per instance; r < 0 for static ones
};
FrameSnapshot snapshot(const FrameContext& ctx);

struct FrameChange {
  bool usable = false;        // consecutive frames, same lights, none directional, no environment
  std::vector<char> moved;    // per instance: its transform changed
  BoundingSphere lights;      // every light position and emitter
  std::vector<V3f> punctual;  // the punctual lights' positions
  std::vector<BoundingSphere> movers;  // moved instances, at both frames (set_movers)
  SphereBvh mover_tree;                // over movers, for the tests below
  // Sets movers and their tree (after `lights`, whose radius pads the tree).
  void set_movers(std::vector<BoundingSphere> m);
  // True when the direct light leaving point x of `instance` cannot differ,
  // for any light sample (the cone to the lights' ball).
  bool direct_unchanged(int instance, const V3f& x) const;
  // The same for the one estimate whose emitter sample landed at
  // `emitter_point` (NaN: none drawn): only its own shadow rays are tested,
  // to that point and to each punctual light.
  bool direct_unchanged(int instance, const V3f& x, const V3f& emitter_point) const;
};
// The exact tests of one mover, which the movers' tree only spares where
// they cannot pass: whether m comes near the cone of segments from x to the
// lights' ball, and near the segments from x to `emitter_point` (NaN: none)
// and to each punctual light. Each with a margin for ray offsets and rounding.
bool mover_near_cone(const BoundingSphere& m, const V3f& x, const BoundingSphere& lights);
bool mover_near_segments(const BoundingSphere& m, const V3f& x, const V3f& emitter_point,
                         const std::vector<V3f>& punctual);

// Between two snapshots of `scene` (usable only for consecutive frames, or
// with `any_frames` for any two: the direct light at `after` depends on the
// scene at `after` alone, so what moved in between and came back is not a
// change, and a mover is tested where it is at either frame).
FrameChange frame_change(const FrameSnapshot& before, const FrameSnapshot& after,
                         const Scene& scene, bool any_frames = false);

bool same_lights(const FrameLights& a, const FrameLights& b);
// The instances that moved (or deformed) between two snapshots of `scene`,
// each as one sphere around it at both frames (and, with `moved`, per
// instance whether it did). False, with none, when the snapshots cannot be
// compared (no frame, other instances) or their lights differ.
bool movers_between(const FrameSnapshot& before, const FrameSnapshot& after, const Scene& scene,
                    std::vector<BoundingSphere>& movers, std::vector<char>* moved = nullptr);

}  // namespace trc
