// The gather hits a temporal record keeps until E(t_K + 1) is known, and
// their direct light at any frame: shared by trc's irradiance and radiance
// records. The gather took each hit's direct part with the estimator the
// reprojection uses next frame (kept_hit_direct, same stream: FirstHitLight),
// so an unchanged scene gives the same values again and tau = 1.
#pragma once

#include "cache/hemisphere.h"
#include "cache/reprojection.h"
#include "renderer/render/frame_change.h"

namespace trc {

// Direct light leaving hit `cell` toward the record at p, with the accel at
// whatever frame `ctx` is.
MovedHit direct_at_hit(const FrameContext& ctx, const V3f& p, const HemisphereSamples& hits,
                       size_t cell, uint64_t key);
// Whether a kept hit's direct light cannot have changed (see FrameChange).
bool direct_kept(const FrameChange& change, const HemisphereSamples& hits, size_t cell);
// The grid of a record at (p, n) reprojected into frame `next` (with
// `change`, hits whose direct light cannot have changed keep it). A record
// that moved (`record_moved`: it rides with its object; (p, n) is where it is
// at `next`) sees every hit from its new place, and a glossy hit's direct
// light toward it is estimated again (it depends on the direction).
// `grow_nearer`: see reproject.
HemisphereSamples reproject_hits(const FrameContext& next, const V3f& p, const V3f& n,
                                 const HemisphereSamples& hits, uint64_t key,
                                 const FrameChange* change, bool record_moved = false,
                                 bool grow_nearer = true);

}  // namespace trc
