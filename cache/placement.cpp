#include "cache/placement.h"

#include <algorithm>

#include "cache/interpolation.h"
#include "renderer/core/parallel.h"
#include "renderer/core/sampler.h"

namespace trc {
namespace {

// Records for `candidates` (uncovered when listed), batch by batch.
void fill(RecordStore& store, const GBuffer& gb, const MakeRecord& make, std::vector<size_t>& cand,
          int batch, bool shrink_neighbours, PlacementStats& stats) {
  // A fixed pseudo-random order spreads each batch over the image, so few of
  // its records end up covering each other.
  std::sort(cand.begin(), cand.end(), [](size_t a, size_t b) {
    uint64_t ha = mix64(a), hb = mix64(b);
    return ha != hb ? ha < hb : a < b;
  });
  for (size_t start = 0; start < cand.size(); start += size_t(batch)) {
    std::vector<size_t> todo;
    for (size_t i = start; i < std::min(cand.size(), start + size_t(batch)); ++i)
      if (!covered(store, gb.p[cand[i]], gb.n[cand[i]])) todo.push_back(cand[i]);
    std::vector<IrradianceRecord> recs(todo.size());
    std::vector<char> ok(todo.size(), 0);
    parallel_for(todo.size(), [&](size_t i) { ok[i] = make(todo[i], recs[i]); });
    for (size_t i = 0; i < todo.size(); ++i) {
      if (!ok[i]) continue;
      if (covered(store, gb.p[todo[i]], gb.n[todo[i]])) {
        ++stats.discarded;
        continue;
      }
      store.add(recs[i], shrink_neighbours);
      ++stats.created;
    }
  }
}

std::vector<size_t> uncovered(const RecordStore& store, const GBuffer& gb, int step) {
  // Every grid pixel, coarser ones included: those are covered unless
  // neighbour clamping shrank their records since.
  std::vector<size_t> grid;
  for (int y = 0; y < gb.height; y += step)
    for (int x = 0; x < gb.width; x += step) {
      size_t i = size_t(y) * size_t(gb.width) + size_t(x);
      if (gb.diffuse[i]) grid.push_back(i);
    }
  std::vector<char> need(grid.size(), 0);
  parallel_for((grid.size() + 255) / 256, [&](size_t b) {
    for (size_t i = b * 256; i < std::min(grid.size(), (b + 1) * 256); ++i)
      need[i] = !covered(store, gb.p[grid[i]], gb.n[grid[i]]);
  });
  std::vector<size_t> out;
  for (size_t i = 0; i < grid.size(); ++i)
    if (need[i]) out.push_back(grid[i]);
  return out;
}

}  // namespace

PlacementStats place_records(RecordStore& store, const GBuffer& gb, const MakeRecord& make,
                             int coarsest_step, int batch) {
  PlacementStats stats;
  for (int step = coarsest_step; step >= 1; step /= 2) {
    std::vector<size_t> cand = uncovered(store, gb, step);
    fill(store, gb, make, cand, batch, true, stats);
  }
  // Holes that shrinking neighbours opened; the last pass shrinks no one, so
  // it cannot open new ones: every pixel it visits ends covered.
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<size_t> cand = uncovered(store, gb, 1);
    if (cand.empty()) break;
    fill(store, gb, make, cand, batch, pass < 2, stats);
  }
  stats.holes = int(uncovered(store, gb, 1).size());
  return stats;
}

}  // namespace trc
