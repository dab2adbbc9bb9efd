// Where new records go, deterministically and independently of the thread
// count: coarse-to-fine passes over the G-buffer (steps 32, 16, ..., 1
// pixels). At each pass the grid pixels that need a record (the mask) and
// that no record covers (S(p) empty: zero weight) become candidates, taken in
// a fixed pseudo-random order in batches whose records are computed in
// parallel and inserted in order; a candidate covered by a record inserted
// earlier in its batch is discarded. Final passes fill holes that neighbour
// clamping opened.
//
// Coverage comes from a coverage function: the octree look-up, or the splat
// rasterizer's zero-weight pixels (the paper's way); both apply the same
// weight test, so they place the same records. Works for any record kind.
#pragma once

#include <algorithm>
#include <functional>

#include "cache/gbuffer.h"
#include "cache/interpolation.h"
#include "cache/record_store.h"
#include "cache/weighting.h"
#include "renderer/core/parallel.h"
#include "renderer/core/sampler.h"

namespace trc {

struct PlacementStats {
  int created = 0;
  int discarded = 0;  // computed, then found covered by a record of the same batch
  int holes = 0;      // pixels still uncovered at the end
};

template <class Store>
struct Placement {
  using Rec = typename Store::Record;
  // make(pixel, record) computes a record at G-buffer pixel `pixel`; it is called
  // from many threads and must depend on nothing but the pixel (and the frame).
  using Make = std::function<bool(size_t pixel, Rec& out)>;
  // For each listed pixel, whether some record of the store covers it.
  using Coverage =
      std::function<std::vector<char>(const Store&, const std::vector<size_t>& pixels)>;

  static Coverage octree_coverage(const GBuffer& gb) {
    return [&gb](const Store& store, const std::vector<size_t>& pixels) {
      std::vector<char> out(pixels.size(), 0);
      parallel_for((pixels.size() + 255) / 256, [&](size_t b) {
        for (size_t i = b * 256; i < std::min(pixels.size(), (b + 1) * 256); ++i)
          out[i] = covered(store, gb.p[pixels[i]], gb.n[pixels[i]]);
      });
      return out;
    };
  }

  // Told which id each inserted record got, by pixel.
  using Inserted = std::function<void(size_t pixel, uint32_t id)>;
  // Called after each batch's parallel section (the secondary cache's merge point).
  using BatchDone = std::function<void()>;

  // `shrink`: neighbour clamping may shrink records already placed (ic, and
  // trc's irradiance records); trc's radiance records keep their radius for life.
  // `ramp`: the first batches hold 1, 2, 4, ... records up to `batch`, so that
  // what the first records share (the secondary cache) is made once, not
  // once per record of a wide first batch.
  static PlacementStats place(Store& store, const GBuffer& gb, const std::vector<uint8_t>& mask,
                              const Make& make, const Coverage& coverage,
                              const Inserted& inserted = {}, const BatchDone& batch_done = {},
                              bool shrink = true, int coarsest_step = 32, int batch = 32,
                              bool ramp = false) {
    PlacementStats stats;
    int width = ramp ? 1 : batch;  // the next batch's size
    // The full-resolution look-up, again only once a record was added: the
    // store changes by nothing else, and a frame that adds none (most of a
    // temporal sequence's) would otherwise test every pixel three times.
    std::vector<size_t> full;
    int full_at = -1;  // stats.created when `full` was taken
    auto uncovered_full = [&] {
      if (full_at != stats.created) {
        full = uncovered(store, gb, mask, coverage, 1);
        full_at = stats.created;
      }
      return full;
    };
    for (int step = coarsest_step; step >= 1; step /= 2) {
      std::vector<size_t> cand =
          step == 1 ? uncovered_full() : uncovered(store, gb, mask, coverage, step);
      fill(store, gb, make, cand, batch, width, shrink, inserted, batch_done, stats);
    }
    // Holes that shrinking neighbours opened; the last pass shrinks no one, so
    // it cannot open new ones: every pixel it visits ends covered.
    for (int pass = 0; pass < 3; ++pass) {
      std::vector<size_t> cand = uncovered_full();
      if (cand.empty()) break;
      fill(store, gb, make, cand, batch, width, shrink && pass < 2, inserted, batch_done, stats);
    }
    stats.holes = int(uncovered_full().size());
    return stats;
  }

 private:
  static bool covered_by(const Store& store, const std::vector<uint32_t>& ids, const GBuffer& gb,
                         size_t px) {
    float w;
    for (uint32_t id : ids)
      if (record_weight(store[id], gb.p[px], gb.n[px], store.accuracy(), w)) return true;
    return false;
  }

  static void fill(Store& store, const GBuffer& gb, const Make& make, std::vector<size_t>& cand,
                   int batch, int& width, bool shrink_neighbours, const Inserted& inserted,
                   const BatchDone& batch_done, PlacementStats& stats) {
    // A fixed pseudo-random order spreads each batch over the image, so few of
    // its records end up covering each other.
    std::sort(cand.begin(), cand.end(), [](size_t a, size_t b) {
      uint64_t ha = mix64(a), hb = mix64(b);
      return ha != hb ? ha < hb : a < b;
    });
    std::vector<uint32_t>
        added;  // this pass's records: the only ones that can cover a candidate now
    for (size_t start = 0, end; start < cand.size(); start = end) {
      end = std::min(cand.size(), start + size_t(width));
      width = std::min(batch, 2 * width);
      std::vector<size_t> todo;
      for (size_t i = start; i < end; ++i)
        if (!covered_by(store, added, gb, cand[i])) todo.push_back(cand[i]);
      std::vector<Rec> recs(todo.size());
      std::vector<char> ok(todo.size(), 0);
      parallel_for(todo.size(), [&](size_t i) { ok[i] = make(todo[i], recs[i]); });
      if (batch_done) batch_done();
      for (size_t i = 0; i < todo.size(); ++i) {
        if (!ok[i]) continue;
        if (covered_by(store, added, gb, todo[i])) {
          ++stats.discarded;
          continue;
        }
        added.push_back(store.add(std::move(recs[i]), shrink_neighbours));
        if (inserted) inserted(todo[i], added.back());
        ++stats.created;
      }
    }
  }

  static std::vector<size_t> uncovered(const Store& store, const GBuffer& gb,
                                       const std::vector<uint8_t>& mask, const Coverage& coverage,
                                       int step) {
    // Every grid pixel, coarser ones included: those are covered unless
    // neighbour clamping shrank their records since.
    std::vector<size_t> grid;
    for (int y = 0; y < gb.height; y += step)
      for (int x = 0; x < gb.width; x += step) {
        size_t i = size_t(y) * size_t(gb.width) + size_t(x);
        if (mask[i]) grid.push_back(i);
      }
    std::vector<char> cov = coverage(store, grid);
    std::vector<size_t> out;
    for (size_t i = 0; i < grid.size(); ++i)
      if (!cov[i]) out.push_back(grid[i]);
    return out;
  }
};

}  // namespace trc
