#include "cache/reprojection.h"

#include <algorithm>

namespace trc {

namespace {

// Continuous grid coordinates of a local direction: (M sin^2 theta, N phi / 2 pi).
V2f grid_coords(const V3f& local, int M, int N) {
  float s2 = std::min(1.f - 1e-7f, local.x * local.x + local.y * local.y);
  if (local.z <= 0.f) s2 = 1.f - 1e-7f;  // below the horizon: on it
  float phi = std::atan2(local.y, local.x);
  if (phi < 0) phi += 2 * kPi;
  return V2f(s2 * float(M), phi / (2 * kPi) * float(N));
}

// Hit i, written into every cell of the new grid whose centre lies in its old
// cell's footprint seen from p (nearest first) when it came nearer and may
// `grow`; else into the cell of its new direction.
void splat_footprint(const V3f& p, const Frame& to, const HemisphereSamples& s, size_t i,
                     const MovedHit& m, HemisphereSamples& out, std::vector<char>& filled,
                     bool grow) {
  const int M = s.M, N = s.N;
  V3f d = m.x - p;
  float dist = d.length();
  if (!(dist > 0.f)) return;
  V3f centre = to.to_local(d / dist);
  if (centre.z <= 0.f) return;  // moved below the record's horizon
  V2f c = grid_coords(centre, M, N);
  Color L = with_direct(s.L[i], s.direct[i], m.direct);
  auto put = [&](int jj, int kk, const V3f& dir) {
    size_t q = out.cell(jj, ((kk % N) + N) % N);
    if (filled[q] && out.dist[q] <= dist) return;  // nearest wins
    out.L[q] = L;
    out.dist[q] = dist;
    out.dir[q] = dir;
    filled[q] = 1;
  };
  int jc = std::min(M - 1, int(c.x)), kc = std::min(N - 1, int(c.y));
  // No nearer than before: its footprint is no larger than a cell (the
  // centre's cell alone, as for a record that stays), at a quarter of the cost.
  float r = (s.hit_point[i] - s.origin).length();
  if (!grow || dist >= r) {
    put(jc, kc, centre);
    return;
  }
  // The old cell's corners, at the hit's old distance from the old origin, moved with the hit.
  Frame from(s.normal);
  int j = int(i / size_t(N)), k = int(i % size_t(N));
  V3f shift = m.x - s.hit_point[i];
  V2f g[4];  // the corners in order around the cell: (0,0), (1,0), (1,1), (0,1)
  const int ca[4] = {0, 1, 1, 0}, cb[4] = {0, 0, 1, 1};
  float u0 = c.x, u1 = c.x, v0 = c.y, v1 = c.y;
  for (int q = 0; q < 4; ++q) {
    V3f corner =
        s.origin + from.to_world(hemisphere_direction(j, k, M, N, float(ca[q]), float(cb[q]))) * r;
    V3f d = corner + shift - p;
    float len = d.length();
    if (!(len > 0.f)) {
      put(jc, kc, centre);
      return;
    }
    g[q] = grid_coords(to.to_local(d / len), M, N);
    if (g[q].y - c.y > 0.5f * float(N)) g[q].y -= float(N);  // azimuth unwrapped around the centre
    if (c.y - g[q].y > 0.5f * float(N)) g[q].y += float(N);
    u0 = std::min(u0, g[q].x), u1 = std::max(u1, g[q].x);
    v0 = std::min(v0, g[q].y), v1 = std::max(v1, g[q].y);
  }
  // Inside the footprint's quadrilateral (two triangles, either winding), not
  // its box: footprints of one surface then tile the grid without overlapping,
  // so the nearer ones do not take their neighbours' cells.
  auto side = [](const V2f& a, const V2f& b, const V2f& x) {
    return (b.x - a.x) * (x.y - a.y) - (b.y - a.y) * (x.x - a.x);
  };
  auto in_triangle = [&](const V2f& a, const V2f& b, const V2f& t, const V2f& x) {
    float s0 = side(a, b, x), s1 = side(b, t, x), s2 = side(t, a, x);
    return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
  };
  // Cells whose centres are inside; the centre's own cell always. Near the
  // pole a footprint can wrap the azimuth: there only the centre's cell.
  int ja = std::max(0, int(std::ceil(u0 - 0.5f))), jb = std::min(M - 1, int(std::floor(u1 - 0.5f)));
  int ka = int(std::ceil(v0 - 0.5f)), kb = int(std::floor(v1 - 0.5f));
  if (kb - ka >= N / 2) ka = kb = kc;
  for (int jj = ja; jj <= jb; ++jj)
    for (int kk = ka; kk <= kb; ++kk) {
      V2f x(float(jj) + 0.5f, float(kk) + 0.5f);
      if ((jj != jc || ((kk % N) + N) % N != kc) &&
          (in_triangle(g[0], g[1], g[2], x) || in_triangle(g[0], g[2], g[3], x)))
        put(jj, kk, hemisphere_direction(jj, ((kk % N) + N) % N, M, N, 0.5f, 0.5f));
    }
  put(jc, kc, centre);
}

}  // namespace

HemisphereSamples reproject(const V3f& p, const V3f& n, const HemisphereSamples& s,
                            const NextHit& next, bool record_moved, const Sky& sky,
                            bool grow_nearer) {
  const int M = s.M, N = s.N;
  HemisphereSamples out;
  out.resize(M, N);
  std::vector<char> filled(out.dir.size(), 0);
  Frame frame(n);
  // Background (misses) stays where it was, behind everything, with the
  // environment's radiance (dist = inf).
  for (size_t i = 0; i < s.dir.size(); ++i) {
    out.dir[i] = s.dir[i];
    if (s.hit_instance[i] >= 0) continue;
    filled[i] = 1;
    bool escaped = s.hit_instance[i] != kBelowSurface;  // not a cell the gather skipped
    out.L[i] = record_moved && sky && escaped ? sky(frame.to_world(s.dir[i])) : s.L[i];
  }
  for (size_t i = 0; i < s.dir.size(); ++i) {
    if (s.hit_instance[i] < 0) continue;
    MovedHit m = next(i);
    if (!m.valid) continue;
    // A hit that moved (or any, seen by a record that moved) goes to the cell
    // of its new direction and, coming nearer with `grow_nearer`, covers its
    // footprint: an object approaching fills the solid angle a new gather
    // would see, not one cell per old hit with the holes between filled from
    // the background behind it.
    if (record_moved || !(m.x == s.hit_point[i])) {
      splat_footprint(p, frame, s, i, m, out, filled, record_moved || grow_nearer);
      continue;
    }
    size_t c = i;
    V3f local = s.dir[i];
    float dist = s.dist[i];
    if (filled[c] && out.dist[c] <= dist) continue;  // nearest wins
    out.L[c] = with_direct(s.L[i], s.direct[i], m.direct);
    out.dist[c] = dist;
    out.dir[c] = local;
    filled[c] = 1;
  }
  // Holes: the farthest neighbour (8-connected, azimuth wraps), pass after
  // pass; each pass reads only cells filled before it (kept in a work list).
  std::vector<size_t> holes, left;
  for (size_t c = 0; c < filled.size(); ++c)
    if (!filled[c]) holes.push_back(c);
  struct Fill {
    size_t c;
    Color L;
    float dist;
  };
  std::vector<Fill> fills;
  while (!holes.empty()) {
    fills.clear();
    left.clear();
    for (size_t c : holes) {
      int j = int(c / size_t(N)), k = int(c % size_t(N));
      // The farthest layer among the filled neighbours (the local background),
      // averaged over its members: on one continuous surface that is a plain
      // average, behind a moving object it is what was uncovered.
      float best = -1;
      size_t q_n[8];
      int count = 0;
      for (int dj = -1; dj <= 1; ++dj)
        for (int dk = -1; dk <= 1; ++dk) {
          int jj = j + dj, kk = (k + dk + N) % N;
          if (jj < 0 || jj >= M || (dj == 0 && dk == 0)) continue;
          size_t q = out.cell(jj, kk);
          if (!filled[q]) continue;
          q_n[count++] = q;
          best = std::max(best, std::isfinite(out.dist[q]) ? out.dist[q] : 1e30f);
        }
      if (count == 0) {
        left.push_back(c);
        continue;
      }
      Color sum(0);
      int used = 0;
      for (int i = 0; i < count; ++i) {
        float d = std::isfinite(out.dist[q_n[i]]) ? out.dist[q_n[i]] : 1e30f;
        if (d < 0.8f * best) continue;
        sum += out.L[q_n[i]];
        ++used;
      }
      fills.push_back({c, sum / float(used), best >= 1e30f ? INFINITY : best});
    }
    if (fills.empty()) break;  // nothing filled anywhere near (cannot happen with any filled cell)
    for (const Fill& f : fills) {
      out.L[f.c] = f.L;
      out.dist[f.c] = f.dist;
      filled[f.c] = 1;
    }
    holes.swap(left);
  }
  return out;
}

}  // namespace trc
