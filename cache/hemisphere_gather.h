// Samples a record's hemisphere with Embree: M x N stratified cosine-weighted
// rays from one origin, traced as 16-wide packets (or one by one), each hit
// shaded by a callback of the integrator. The only place the cache calls
// back into an integrator.
#pragma once

#include <cstdint>
#include <functional>

#include "cache/hemisphere.h"
#include "renderer/accel/accel.h"
#include "renderer/core/sampler.h"
#include "renderer/render/environment.h"

namespace trc {

// Radiance arriving at the record along `ray` whose first hit is `hit`
// (valid), in cell `cell`, with a sampler private to the cell: the total, and
// its part that is the hit's direct light (reprojection re-estimates that
// part). With kept hits, also the hit's surface point and where its direct
// light's emitter sample landed (FrameChange's shadow-ray test).
struct GatherSample {
  Color L{0};
  Color direct{0};
  V3f x{NAN, NAN, NAN};                             // the hit point (NaN: take o + t d)
  V3f emitter_point{INFINITY, INFINITY, INFINITY};  // NaN: no emitter sample; inf: not known
};
using GatherShader =
    std::function<GatherSample(const Ray& ray, const Hit& hit, size_t cell, Sampler& sampler)>;

// The stream of a kept hit's direct light: the gather draws it, and the next
// frame's re-estimate at the same hit draws it again.
inline uint64_t hit_direct_key(uint64_t record_key, size_t cell) {
  return hash_key(record_key ^ 0x6469726563ull, cell);  // "direc"
}

// What a kept gather does beyond its hits. With keep_paths, every ray each
// cell traces is logged into out.path (a RayLog around its shading). Cells
// taken from an earlier gather of the same record instead of traced: where
// same[c] is set, cell c's radiance, hit and path are `from`'s, which the
// caller knows a new trace would repeat ray for ray (cache/path_reuse.h).
// Used only when `from` kept its hits and paths and was made with the same
// origin, normal and size (and, the caller's part, the same key and lights).
struct CellReuse {
  bool keep_paths = false;
  const HemisphereSamples* from = nullptr;
  const std::vector<uint8_t>* same = nullptr;
};

struct GatherParams {
  int M = 64, N = 64;
  bool packets = true;
  bool keep_hits = false;  // fill the samples' hit points for the E(t+1) reprojection
  const Environment* environment = nullptr;  // a ray that escapes takes its radiance
  // With keep_hits: the cells' paths and the cells taken from an earlier gather.
  CellReuse reuse;
};

// Fills `out` (local directions, radiance, distances). A cell whose shaded
// radiance is not finite is taken as black and counted in out.dropped. `key` seeds every
// sample of the record, so its value depends on nothing but the key.
void gather_hemisphere(const Accel& accel, const V3f& p, const V3f& n, const V3f& ng,
                       const GatherParams& params, uint64_t key, const GatherShader& shade,
                       HemisphereSamples& out, uint64_t& rays);

}  // namespace trc
