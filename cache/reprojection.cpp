#include "cache/reprojection.h"

#include <algorithm>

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
