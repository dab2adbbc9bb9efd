// E(t_K + 1) by reprojection (paper 4.7 and 5): each hit point of a record's
// gather moves with its object from t_K to t_K + 1 (the same surface point,
// by its triangle and barycentrics, on the moved object), its direct light is
// re-estimated there (next frame's lights and objects; the rest of its
// radiance is kept), and it is written into the record's M x N grid at the
// cell of its new direction, nearest first (a z-buffer on distance). Empty
// cells take the farthest of their neighbours (the local background, as in
// the Render Cache; averaged over the neighbours within 20 % of that depth, so
// that inside one surface a hole is not biased toward its far side),
// repeatedly until none is left next to a filled one.
// Integrating the grid gives E(t_K + 1) and its gradients. Escaped rays keep
// the environment's radiance, behind everything.
// With `grow_nearer`, a hit on a mover that came nearer covers its
// footprint (below) even when the record stayed: an object approaching a
// record takes the solid angle a new gather would see. With one cell per old
// hit it kept the solid angle it had at t_K, the holes around it took the
// background, and E(t_K + 1) missed most of the change: records beside a
// cube that slid up to them lived on, up to 7.7 % too bright where it
// stopped and turned back (issue 16, item 4). A footprint is the cells whose centres lie
// inside the quadrilateral of its old cell's corners, so that the footprints
// of one surface tile the grid.
// A record that rides with a moving object (issue 16) is at another (p, n)
// next frame: with `record_moved`, every hit, moved or not, is seen from the
// record's new place, and as it comes nearer its cell grows: each hit covers
// the cells whose centres fall in its own cell's footprint as seen from there
// (the cell's corners at the hit's distance, moved with the hit; nearest
// first), so a surface approached is magnified, not holed and then filled
// with the background.
#pragma once

#include <algorithm>
#include <functional>

#include "cache/hemisphere.h"

namespace trc {

struct MovedHit {
  bool valid = false;
  V3f x{0, 0, 0};  // the cell's hit point, next frame; equal to the kept one when it did not move
  Color direct;    // its direct light toward the record, next frame
  V3f emitter_point{NAN, NAN, NAN};  // where that estimate's emitter sample landed (NaN: none)
};
// A cell's radiance with its direct part replaced, clamped at >= 0; exactly
// L when the direct part did not change (not L up to rounding).
inline Color with_direct(const Color& L, const Color& old_direct, const Color& new_direct) {
  if (new_direct == old_direct) return L;
  Color x = L - old_direct + new_direct;
  return Color(std::max(x.x, 0.f), std::max(x.y, 0.f), std::max(x.z, 0.f));
}

// The light a kept hit reflects beyond its direct part (its further bounces)
// was measured at the gather. It comes from the same lights by longer paths,
// so it is taken to change in the ratio the direct light of all the record's
// hits changed, per channel: d0 and d1 are the sums of their direct parts then
// and now. Exactly 1 where nothing changed (d1 == d0).
inline Color further_bounce_ratio(const Color& d0, const Color& d1) {
  Color s(1);
  for (int c = 0; c < 3; ++c)
    if (d1[c] != d0[c] && d0[c] > 0.f && d1[c] >= 0.f && std::isfinite(d1[c] / d0[c]))
      s[c] = d1[c] / d0[c];
  return s;
}
// A moved hit's direct part, shifted so that with_direct() gives its new
// direct light plus its further bounces in `ratio`: m itself where ratio is 1.
inline MovedHit with_further_bounces(MovedHit m, const Color& L, const Color& old_direct,
                                     const Color& ratio) {
  if (m.valid && ratio != Color(1)) {
    Color further = L - old_direct;
    for (int c = 0; c < 3; ++c) m.direct[c] += std::max(further[c], 0.f) * (ratio[c] - 1.f);
  }
  return m;
}

// For a cell of the t_K grid with a hit: where that point is next frame.
using NextHit = std::function<MovedHit(size_t cell)>;

// The environment's radiance along a world direction (a record's escaped rays).
using Sky = std::function<Color(const V3f& world_dir)>;

// Escaped cells keep their radiance (the environment is static), unless the
// record moved and `sky` is given: then each takes the sky along its cell's
// direction from the record's new frame (a map turns with a turning record).
HemisphereSamples reproject(const V3f& p, const V3f& n, const HemisphereSamples& at_tk,
                            const NextHit& next, bool record_moved = false,
                            const Sky& sky = nullptr, bool grow_nearer = true);

}  // namespace trc
