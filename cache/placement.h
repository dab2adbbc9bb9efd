// Where new records go, deterministically and independently of the thread
// count: coarse-to-fine passes over the G-buffer (steps 32, 16, ..., 1
// pixels). At each pass the grid pixels that no record covers (S(p) empty:
// zero weight) become candidates, taken in a fixed pseudo-random order in
// batches whose records are computed in parallel and inserted in order; a
// candidate covered by a record inserted earlier in its batch is discarded.
// Final passes fill holes that neighbour clamping opened.
//
// Coverage comes from a CoverageFn: the octree look-up, or the splat
// rasterizer's zero-weight pixels (the paper's way); both apply the same
// weight test, so they place the same records.
#pragma once

#include <functional>

#include "cache/gbuffer.h"
#include "cache/record_store.h"

namespace trc {

struct PlacementStats {
  int created = 0;
  int discarded = 0;  // computed, then found covered by a record of the same batch
  int holes = 0;      // pixels still uncovered at the end
};

// make(pixel, record) computes a record at G-buffer pixel `pixel`; it is called
// from many threads and must depend on nothing but the pixel (and the frame).
using MakeRecord = std::function<bool(size_t pixel, IrradianceRecord& out)>;
// For each listed pixel, whether some record of the store covers it.
using CoverageFn = std::function<std::vector<char>(const RecordStore&, const std::vector<size_t>& pixels)>;

// Coverage by octree look-ups.
CoverageFn octree_coverage(const GBuffer& gb);

PlacementStats place_records(RecordStore& store, const GBuffer& gb, const MakeRecord& make,
                             const CoverageFn& coverage, int coarsest_step = 32, int batch = 32);

}  // namespace trc
