#include "cache/hemisphere_gather.h"

#include "renderer/accel/ray_log.h"

namespace trc {

namespace {
// Whether `from` can give cells to a gather at (p, n) of M x N cells.
bool can_reuse(const GatherParams& params, const V3f& p, const V3f& n) {
  const HemisphereSamples* f = params.reuse.from;
  if (!f || !params.reuse.same || !params.keep_hits) return false;
  size_t cells = size_t(params.M) * size_t(params.N);
  return f->M == params.M && f->N == params.N && f->origin == p && f->normal == n &&
         params.reuse.same->size() == cells && f->path_begin.size() == cells + 1 &&
         f->hit_instance.size() == cells && f->shadow_end.size() == cells;
}
}  // namespace

void gather_hemisphere(const Accel& accel, const V3f& p, const V3f& n, const V3f& ng,
                       const GatherParams& params, uint64_t key, const GatherShader& shade,
                       HemisphereSamples& out, uint64_t& rays) {
  out.resize(params.M, params.N);
  const size_t cells = out.dir.size();
  const bool paths = params.keep_hits && params.reuse.keep_paths;
  const bool reuse = can_reuse(params, p, n);
  if (params.keep_hits) {
    out.hit_point.assign(cells, V3f(0));
    out.hit_instance.assign(cells, -1);
    out.hit_prim.assign(cells, -1);
    out.hit_uv.assign(cells, V2f(0));
    out.direct.assign(cells, Color(0));
    out.shadow_end.assign(cells, V3f(INFINITY));
    out.stream.clear();  // each cell's own stream
    out.origin = p;
    out.normal = n;
  }
  out.path_begin.clear();
  out.path.clear();
  if (paths) {
    out.path_begin.assign(cells + 1, 0);
    out.path.reserve(4 * cells);  // about 3.4 rays a cell at 4 bounces
  }
  Frame frame(n);
  // Directions first: jitter from the record's own stream, one slot per cell.
  Sampler jitter(key);
  for (int j = 0; j < params.M; ++j)
    for (int k = 0; k < params.N; ++k) {
      float u = jitter.next(), v = jitter.next();
      out.dir[out.cell(j, k)] = hemisphere_direction(j, k, params.M, params.N, u, v);
    }
  Ray batch[16];
  Hit hits[16];
  enum : char { kTraced, kBelow, kReused };
  char kind[16];
  for (size_t start = 0; start < cells; start += 16) {
    const size_t end = std::min(cells, start + 16);
    int count = 0;
    for (size_t i = start; i < end; ++i) {
      char& k = kind[i - start];
      if (reuse && (*params.reuse.same)[i]) {
        k = kReused;
        continue;
      }
      V3f d = frame.to_world(out.dir[i]);
      if (d.dot(ng) <= 0.f) {  // below the true surface (shading normal tilt): no ray
        if (params.keep_hits) out.hit_instance[i] = kBelowSurface;
        k = kBelow;
        continue;
      }
      k = kTraced;
      batch[count++] = spawn_ray(p, ng, d);
    }
    if (count > 0) {
      if (params.packets) {
        accel.intersect16(batch, count, hits);
      } else {
        for (int i = 0; i < count; ++i) hits[i] = accel.intersect(batch[i]);
      }
      rays += uint64_t(count);
    }
    // The cells in order, so that each one's logged rays follow the last one's.
    int i = 0;
    for (size_t c = start; c < end; ++c) {
      if (paths) out.path_begin[c] = uint32_t(out.path.size());
      if (kind[c - start] == kReused) {
        const HemisphereSamples& f = *params.reuse.from;
        out.L[c] = f.L[c];
        out.dist[c] = f.dist[c];
        out.hit_point[c] = f.hit_point[c];
        out.hit_instance[c] = f.hit_instance[c];
        out.hit_prim[c] = f.hit_prim[c];
        out.hit_uv[c] = f.hit_uv[c];
        out.direct[c] = f.direct[c];
        out.shadow_end[c] = f.shadow_end[c];
        if (paths)
          out.path.insert(out.path.end(), f.path.begin() + f.path_begin[c],
                          f.path.begin() + f.path_begin[c + 1]);
        ++out.reused;
        continue;
      }
      if (kind[c - start] == kBelow) continue;
      const Ray& ray = batch[i];
      const Hit& hit = hits[i++];
      if (paths) out.path.push_back({ray.o, ray.d, hit.valid() ? hit.t : ray.tfar});
      if (!hit.valid()) {
        if (params.environment) out.L[c] = params.environment->radiance(ray.d);
        continue;
      }
      out.dist[c] = hit.t;
      Sampler s(hash_key(key, c + 1));
      GatherSample g;
      if (paths) {
        RayLog log(out.path);
        g = shade(ray, hit, c, s);
      } else {
        g = shade(ray, hit, c, s);
      }
      // The one place a non-finite value from shading is stopped: the cell is
      // dropped (black) and counted, so no record, coefficient, estimate or
      // pixel ever sees it.
      if (!is_finite(g.L) || !is_finite(g.direct)) {
        g.L = g.direct = Color(0);
        ++out.dropped;
      }
      out.L[c] = g.L;
      if (params.keep_hits) {
        out.hit_point[c] = std::isfinite(g.x.x) ? g.x : ray.o + ray.d * hit.t;
        out.shadow_end[c] = g.emitter_point;
        out.hit_instance[c] = hit.instance;
        out.hit_prim[c] = hit.prim;
        out.hit_uv[c] = V2f(hit.u, hit.v);
        out.direct[c] = g.direct;
      }
    }
  }
  if (paths) {
    out.path_begin[cells] = uint32_t(out.path.size());
    out.path.shrink_to_fit();  // what it holds is what the budget counts
  }
}

}  // namespace trc
