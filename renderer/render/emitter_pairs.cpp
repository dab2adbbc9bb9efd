#include "renderer/render/emitter_pairs.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace trc {

namespace {

constexpr int kPerBucket = 4;    // cube-map cells sized for about this many normals each
constexpr int kMaxCells = 1024;  // cells per face side, at most
constexpr int kScan = 64;  // entries of a bucket one emitter looks at, at most (bounds the cost)
constexpr float kOpposite = -0.5f;

struct Cell {
  int face, u, v;
};

// The cube-map cell of direction n, with `cells` per face side. n and -n
// fall in mirrored cells of mirrored faces (the same axis wins for both,
// and the cell index is odd-symmetric).
Cell cell_of(const V3f& n, int cells) {
  float a[3] = {std::abs(n.x), std::abs(n.y), std::abs(n.z)};
  int axis = a[0] >= a[1] && a[0] >= a[2] ? 0 : (a[1] >= a[2] ? 1 : 2);
  float m = a[axis] > 0.f ? a[axis] : 1.f;
  float s = n[axis] < 0.f ? -1.f : 1.f;
  // The two other components in the face's own frame, so that -n maps to the same (u, v).
  float x = s * n[(axis + 1) % 3] / m, y = s * n[(axis + 2) % 3] / m;
  auto index = [cells](float c) {
    return std::clamp(int(std::floor((c + 1.f) * 0.5f * float(cells))), 0, cells - 1);
  };
  return {2 * axis + (s < 0.f ? 1 : 0), index(x), index(y)};
}

uint64_t key(int group, int cells, const Cell& c) {
  return (uint64_t(uint32_t(group)) << 32) | uint64_t((c.face * cells + c.u) * cells + c.v);
}

}  // namespace

std::vector<int> facing_partners(const std::vector<PairCandidate>& emitters) {
  const int n = int(emitters.size());
  std::vector<int> partner(size_t(n), -1);
  auto usable = [&](int i) {
    const PairCandidate& e = emitters[size_t(i)];
    return e.pairable && std::isfinite(e.n.x) && std::isfinite(e.n.y) && std::isfinite(e.n.z);
  };
  // Each group's cube map is sized to its count: a finer map finds nearer
  // opposites among many small triangles, and buckets stay short.
  std::unordered_map<int, int> cells;
  for (int i = 0; i < n; ++i)
    if (usable(i)) ++cells[emitters[size_t(i)].group];
  for (auto& [group, c] : cells)
    c = std::clamp(int(std::ceil(std::sqrt(double(c) / (6.0 * kPerBucket)))), 1, kMaxCells);
  // Each bucket in increasing index order; `start` skips its leading paired entries.
  struct Bucket {
    std::vector<int> items;
    size_t start = 0;
  };
  std::unordered_map<uint64_t, Bucket> buckets;
  for (int i = 0; i < n; ++i) {
    if (!usable(i)) continue;
    const PairCandidate& e = emitters[size_t(i)];
    int r = cells[e.group];
    buckets[key(e.group, r, cell_of(e.n, r))].items.push_back(i);
  }
  for (int i = 0; i < n; ++i) {
    if (!usable(i) || partner[size_t(i)] >= 0) continue;
    const PairCandidate& e = emitters[size_t(i)];
    const int r = cells[e.group];
    Cell c = cell_of(-e.n, r);
    int best = -1;
    float best_dot = kOpposite;
    for (int du = -1; du <= 1; ++du)
      for (int dv = -1; dv <= 1; ++dv) {
        Cell at{c.face, c.u + du, c.v + dv};
        if (at.u < 0 || at.v < 0 || at.u >= r || at.v >= r) continue;
        auto b = buckets.find(key(e.group, r, at));
        if (b == buckets.end()) continue;
        Bucket& bk = b->second;
        while (bk.start < bk.items.size() && partner[size_t(bk.items[bk.start])] >= 0) ++bk.start;
        size_t end = std::min(bk.items.size(), bk.start + size_t(kScan));
        for (size_t k = bk.start; k < end; ++k) {
          int j = bk.items[k];
          if (partner[size_t(j)] >= 0 || j == i) continue;
          float d = e.n.dot(emitters[size_t(j)].n);
          if (d < best_dot || (d == best_dot && best >= 0 && j < best)) best_dot = d, best = j;
        }
      }
    if (best >= 0) partner[size_t(i)] = best, partner[size_t(best)] = i;
  }
  return partner;
}

}  // namespace trc
