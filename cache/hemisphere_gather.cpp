#include "cache/hemisphere_gather.h"

namespace trc {

void gather_hemisphere(const Accel& accel, const V3f& p, const V3f& n, const V3f& ng,
                       const GatherParams& params, uint64_t key, const GatherShader& shade,
                       HemisphereSamples& out, uint64_t& rays) {
  out.resize(params.M, params.N);
  if (params.keep_hits) {
    out.hit_point.assign(out.dir.size(), V3f(0));
    out.hit_instance.assign(out.dir.size(), -1);
    out.hit_prim.assign(out.dir.size(), -1);
    out.hit_uv.assign(out.dir.size(), V2f(0));
    out.direct.assign(out.dir.size(), Color(0));
    out.shadow_end.assign(out.dir.size(), V3f(INFINITY));
    out.stream.clear();  // each cell's own stream
    out.origin = p;
    out.normal = n;
  }
  Frame frame(n);
  const size_t cells = out.dir.size();
  // Directions first: jitter from the record's own stream, one slot per cell.
  Sampler jitter(key);
  for (int j = 0; j < params.M; ++j)
    for (int k = 0; k < params.N; ++k) {
      float u = jitter.next(), v = jitter.next();
      out.dir[out.cell(j, k)] = hemisphere_direction(j, k, params.M, params.N, u, v);
    }
  Ray batch[16];
  Hit hits[16];
  size_t index[16];
  for (size_t start = 0; start < cells; start += 16) {
    int count = 0;
    for (size_t i = start; i < std::min(cells, start + 16); ++i) {
      V3f d = frame.to_world(out.dir[i]);
      if (d.dot(ng) <= 0.f) {  // below the true surface (shading normal tilt): no ray
        if (params.keep_hits) out.hit_instance[i] = kBelowSurface;
        continue;
      }
      batch[count] = spawn_ray(p, ng, d);
      index[count++] = i;
    }
    if (count == 0) continue;
    if (params.packets) {
      accel.intersect16(batch, count, hits);
    } else {
      for (int i = 0; i < count; ++i) hits[i] = accel.intersect(batch[i]);
    }
    rays += uint64_t(count);
    for (int i = 0; i < count; ++i) {
      if (!hits[i].valid()) {
        if (params.environment) out.L[index[i]] = params.environment->radiance(batch[i].d);
        continue;
      }
      size_t c = index[i];
      out.dist[c] = hits[i].t;
      Sampler s(hash_key(key, c + 1));
      GatherSample g = shade(batch[i], hits[i], c, s);
      // The one place a non-finite value from shading is stopped: the cell is
      // dropped (black) and counted, so no record, coefficient, estimate or
      // pixel ever sees it.
      if (!is_finite(g.L) || !is_finite(g.direct)) {
        g.L = g.direct = Color(0);
        ++out.dropped;
      }
      out.L[c] = g.L;
      if (params.keep_hits) {
        out.hit_point[c] = std::isfinite(g.x.x) ? g.x : batch[i].o + batch[i].d * hits[i].t;
        out.shadow_end[c] = g.emitter_point;
        out.hit_instance[c] = hits[i].instance;
        out.hit_prim[c] = hits[i].prim;
        out.hit_uv[c] = V2f(hits[i].u, hits[i].v);
        out.direct[c] = g.direct;
      }
    }
  }
}

}  // namespace trc
