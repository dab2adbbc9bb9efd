// The stratified cosine-weighted hemisphere of M x N cells (M in elevation,
// N in azimuth) that records are gathered over, and its integration into
// irradiance, gradients and the harmonic-mean distance (pure math).
//   sin^2(theta) = (j + u) / M,  phi = 2 pi (k + v) / N,   E = pi / (M N) sum L
// Gradients: rotation by Ward & Heckbert 1992 (from the sample directions),
// translation by Krivanek et al. 2005 (from the cell boundaries, with the
// distances). See design/formulas.md.
#pragma once

#include <cmath>
#include <vector>

#include "renderer/accel/ray.h"
#include "renderer/core/math.h"

namespace trc {

// A kept cell whose direction was below the true surface: no ray, L = 0.
constexpr int kBelowSurface = -2;

struct HemisphereSamples {
  int M = 0, N = 0;
  std::vector<V3f> dir;     // local (z = normal), per cell j * N + k
  std::vector<Color> L;     // radiance arriving along the cell's sample
  std::vector<float> dist;  // hit distance, INFINITY for a miss
  uint32_t dropped = 0;     // cells whose shaded radiance was NaN or infinite, taken as 0
  uint32_t reused = 0;      // cells taken from an earlier gather (GatherParams::from), not traced
  // Kept for the E(t+1) reprojection only (GatherParams::keep_hits): where
  // each cell's ray hit, which instance, and the direct part of L. Transient.
  std::vector<V3f> hit_point;
  std::vector<int> hit_instance;  // -1 for a miss (the sky), kBelowSurface for no ray
  std::vector<int> hit_prim;
  std::vector<V2f> hit_uv;  // barycentrics: the same surface point on the moved object
  std::vector<Color> direct;
  std::vector<V3f>
      shadow_end;  // where the direct light's emitter sample landed (NaN: none; inf: unknown)
  // The cell of the gather whose sample stream each cell's direct light was
  // drawn from (empty: its own). A coarse grid renumbers its cells, and an
  // unchanged hit must be re-estimated with its own samples to give the same value.
  std::vector<uint32_t> stream;
  V3f origin{0},
      normal{0, 0, 1};  // where the gather was made (with the hits): a riding record moves
  // Kept paths (GatherParams::keep_paths): every ray each cell traced, its
  // gather ray first; cell c's are path[path_begin[c] .. path_begin[c + 1]).
  std::vector<uint32_t> path_begin;
  std::vector<RaySegment> path;

  void resize(int m, int n) {
    M = m;
    N = n;
    dropped = 0;
    reused = 0;
    dir.resize(size_t(m) * size_t(n));
    L.assign(dir.size(), Color(0));
    dist.assign(dir.size(), INFINITY);
  }
  size_t cell(int j, int k) const { return size_t(j) * size_t(N) + size_t(k); }
  size_t stream_cell(size_t c) const { return stream.empty() ? c : size_t(stream[c]); }
  // Everything the grid holds: its cells and the kept hits.
  size_t bytes() const {
    return dir.capacity() * sizeof(V3f) + L.capacity() * sizeof(Color) +
           dist.capacity() * sizeof(float) + hit_bytes();
  }
  size_t hit_bytes() const {
    return hit_point.capacity() * sizeof(V3f) + hit_instance.capacity() * sizeof(int) +
           hit_prim.capacity() * sizeof(int) + hit_uv.capacity() * sizeof(V2f) +
           direct.capacity() * sizeof(Color) + shadow_end.capacity() * sizeof(V3f) +
           stream.capacity() * sizeof(uint32_t) + path_bytes();
  }
  size_t path_bytes() const {
    return path_begin.capacity() * sizeof(uint32_t) + path.capacity() * sizeof(RaySegment);
  }
};

// Bytes a cell takes with its hits kept (every vector of HemisphereSamples):
// what a gather of M x N cells that keeps its hits allocates.
constexpr size_t kKeptCellBytes = 3 * sizeof(V3f) + 2 * sizeof(Color) + sizeof(float) +
                                  2 * sizeof(int) + sizeof(V2f) + sizeof(uint32_t);
// What a cell's kept paths take on average (CellReuse::keep_paths), with
// room: at 4 bounces a cell logs about 4.4 rays (124 bytes) on the tests'
// cube, after its gather shrinks the list to fit (settle_paths counts more).
constexpr size_t kPathCellBytes = 5 * sizeof(RaySegment) + sizeof(uint32_t);

// Direction of cell (j, k) with jitter (u, v) in [0, 1)^2, local frame.
inline V3f hemisphere_direction(int j, int k, int M, int N, float u, float v) {
  float s2 = (float(j) + u) / float(M);
  float sin_t = std::sqrt(s2), cos_t = std::sqrt(std::max(0.f, 1.f - s2));
  float phi = 2.f * kPi * (float(k) + v) / float(N);
  return V3f(sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t);
}

struct HemisphereIntegral {
  Color E{0};
  float harmonic_distance = INFINITY;  // N M / sum(1/d); INFINITY when nothing was hit
  V3f grad_r[3];                       // local frame
  V3f grad_p[3];                       // local frame, z = 0
};

HemisphereIntegral integrate_hemisphere(const HemisphereSamples& s);
// Every other row and column of a grid with kept hits (cells (2j, 2k)): an
// (M/2) x (N/2) grid of the same kind, each cell's sample inside its coarse
// cell, at a quarter of the memory. A record keeps it to re-check its light.
HemisphereSamples coarse_grid(const HemisphereSamples& s);
// Its E alone (the same sum, so the same bits), for the temporal ratio.
Color hemisphere_irradiance(const HemisphereSamples& s);
// hemisphere_irradiance(after) - hemisphere_irradiance(before) for two grids
// of one record (the same size), split by cell: `fixed`, the cells whose hit
// is where it was (the same distance: only its light changed), and `moved`,
// the others (a mover left, came, or moved in it), with the standard error
// of that part taking each such cell's change as an independent draw:
// pi / (M N) sqrt(sum of (L_after - L_before)^2). Per channel.
struct GridChange {
  Color fixed{0}, moved{0}, moved_noise{0};
  int moved_cells = 0;  // how many cells the moved part sums
};
GridChange grid_change(const HemisphereSamples& before, const HemisphereSamples& after);

}  // namespace trc
