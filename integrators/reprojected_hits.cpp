#include "integrators/reprojected_hits.h"

#include "cache/hemisphere_gather.h"
#include "renderer/render/direct.h"
#include "renderer/render/surface.h"

namespace trc {

// Direct light leaving a gather hit (instance, triangle, barycentrics) toward
// the record at p, with the accel at whatever frame it is: light sampling with
// the stream of the cell it was gathered in (a coarse grid renumbers cells), so
// an unchanged scene gives the same value again.
MovedHit direct_at_hit(const FrameContext& ctx, const V3f& p, const HemisphereSamples& hits,
                       size_t cell, uint64_t key) {
  MovedHit m;
  int inst = hits.hit_instance[cell];
  Hit h;
  h.instance = inst;
  h.prim = hits.hit_prim[cell];
  h.u = hits.hit_uv[cell].x;
  h.v = hits.hit_uv[cell].y;
  const Mesh& mesh = ctx.scene->meshes[size_t(ctx.scene->instances[size_t(inst)].mesh)];
  const std::vector<V3f>& v = ctx.accel->vertices(inst);
  size_t t = size_t(h.prim) * 3;
  V3f x = (1 - h.u - h.v) * v[mesh.indices[t]] + h.u * v[mesh.indices[t + 1]] +
          h.v * v[mesh.indices[t + 2]];
  V3f d = x - p;
  float len = d.length();
  if (!(len > 0.f)) return m;
  Ray ray;
  ray.o = p;
  ray.d = d / len;
  SurfacePoint sp = make_surface(*ctx.scene, *ctx.accel, ray, h);
  Sampler s(hit_direct_key(key, hits.stream_cell(cell)));
  RayCount count;
  m.direct =
      kept_hit_direct(*ctx.scene, *ctx.accel, ctx.lights, sp, -ray.d, s, count, &m.emitter_point);
  m.x = sp.p;
  m.valid = std::isfinite(m.direct.x + m.direct.y + m.direct.z);
  return m;
}

// Whether a kept hit's direct light cannot have changed: by its own shadow
// rays where the gather noted where they end, else for any light sample.
bool direct_kept(const FrameChange& change, const HemisphereSamples& hits, size_t cell) {
  if (hits.shadow_end.empty() || hits.shadow_end[cell].x == INFINITY)
    return change.direct_unchanged(hits.hit_instance[cell], hits.hit_point[cell]);
  return change.direct_unchanged(hits.hit_instance[cell], hits.hit_point[cell],
                                 hits.shadow_end[cell]);
}

HemisphereSamples reproject_hits(const FrameContext& next, const V3f& p, const V3f& n,
                                 const HemisphereSamples& hits, uint64_t key,
                                 const FrameChange* change, bool record_moved, bool grow_nearer) {
  // A record that stayed sees its hits from where its gather started (a few
  // float steps toward the eye from p: gather_origin), so that an unchanged
  // hit is shaded from the very same direction again; one that moved, from p.
  const V3f from = record_moved || hits.hit_point.empty() ? p : hits.origin;
  NextHit moved = [&](size_t cell) {
    // A glossy hit's direct part (the pair estimator: its emitter point is not
    // noted) leaves toward the record, which moved.
    bool toward_moved =
        record_moved && (hits.shadow_end.empty() || hits.shadow_end[cell].x == INFINITY);
    if (change && !toward_moved && direct_kept(*change, hits, cell)) {
      MovedHit m;  // what direct_at_hit would give again: same point, lights and shadow rays
      m.valid = true;
      m.x = hits.hit_point[cell];
      m.direct = hits.direct[cell];
      return m;
    }
    return direct_at_hit(next, from, hits, cell, key);
  };
  // Each hit's direct light first, so that the further bounces of every hit
  // change in the ratio the direct light of all of them did (cache/reprojection.h).
  // Held as they were, the further bounces made a moving light's E(t + 1)
  // change by 0.73 of what a fresh gather measured (moving_light at 5 fps;
  // tests/test_temporal_cache.cpp), and lives ran on.
  std::vector<MovedHit> at(hits.L.size());
  Color d0(0), d1(0);
  for (size_t c = 0; c < hits.L.size(); ++c) {
    if (hits.hit_instance[c] < 0) continue;
    at[c] = moved(c);
    if (!at[c].valid) continue;
    d0 += hits.direct[c];
    d1 += at[c].direct;
  }
  Color ratio = further_bounce_ratio(d0, d1);
  NextHit scaled = [&](size_t cell) {
    return with_further_bounces(at[cell], hits.L[cell], hits.direct[cell], ratio);
  };
  const Environment* env = next.lights.environment();
  Sky sky;
  if (env && !env->is_uniform()) sky = [env](const V3f& d) { return env->radiance(d); };
  return reproject(from, n, hits, scaled, record_moved, sky, grow_nearer);
}

}  // namespace trc
