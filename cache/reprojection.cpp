#include "cache/reprojection.h"

namespace trc {

HemisphereSamples reproject(const V3f& p, const V3f& n, const HemisphereSamples& s,
                            const NextHit& next) {
  const int M = s.M, N = s.N;
  HemisphereSamples out;
  out.resize(M, N);
  std::vector<char> filled(out.dir.size(), 0);
  Frame frame(n);
  // Background (misses) stays where it was, behind everything.
  for (size_t i = 0; i < s.dir.size(); ++i) {
    out.dir[i] = s.dir[i];
    if (s.hit_instance[i] < 0) filled[i] = 1;  // L = 0, dist = inf
  }
  for (size_t i = 0; i < s.dir.size(); ++i) {
    if (s.hit_instance[i] < 0) continue;
    MovedHit m = next(i);
    if (!m.valid) continue;
    size_t c = i;
    V3f local = s.dir[i];
    float dist = s.dist[i];
    if (!(m.x == s.hit_point[i])) {  // it moved: the cell of its new direction
      V3f d = m.x - p;
      dist = d.length();
      if (!(dist > 0.f)) continue;
      local = frame.to_local(d / dist);
      if (local.z <= 0.f) continue;  // moved below the record's horizon
      float s2 = std::min(1.f - 1e-7f, local.x * local.x + local.y * local.y);
      int j = std::min(M - 1, int(s2 * float(M)));
      float phi = std::atan2(local.y, local.x);
      if (phi < 0) phi += 2 * kPi;
      int k = std::min(N - 1, int(phi / (2 * kPi) * float(N)));
      c = out.cell(j, k);
    }
    if (filled[c] && out.dist[c] <= dist) continue;  // nearest wins
    Color L = s.L[i] - s.direct[i] + m.direct;
    out.L[c] = Color(std::max(L.x, 0.f), std::max(L.y, 0.f), std::max(L.z, 0.f));
    out.dist[c] = dist;
    out.dir[c] = local;
    filled[c] = 1;
  }
  // Holes: the farthest neighbour (8-connected, azimuth wraps), pass after pass.
  for (bool changed = true; changed;) {
  changed = false;
  HemisphereSamples before = out;
  std::vector<char> was = filled;
  for (int j = 0; j < M; ++j)
    for (int k = 0; k < N; ++k) {
      size_t c = out.cell(j, k);
      if (filled[c]) continue;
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
          if (!was[q]) continue;
          q_n[count++] = q;
          best = std::max(best, std::isfinite(before.dist[q]) ? before.dist[q] : 1e30f);
        }
      if (count == 0) continue;
      Color sum(0);
      int used = 0;
      for (int i = 0; i < count; ++i) {
        float d = std::isfinite(before.dist[q_n[i]]) ? before.dist[q_n[i]] : 1e30f;
        if (d < 0.8f * best) continue;
        sum += before.L[q_n[i]];
        ++used;
      }
      out.L[c] = sum / float(used);
      out.dist[c] = best >= 1e30f ? INFINITY : best;
      filled[c] = 1;
      changed = true;
    }
  }
  return out;
}

}  // namespace trc
