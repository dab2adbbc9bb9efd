// Where new records go, deterministically and independently of the thread
// count: coarse-to-fine passes over the G-buffer (steps 32, 16, ..., 1
// pixels); at each pass the pixels not covered by any record (S(p) empty)
// become candidates, taken in a fixed pseudo-random order in batches whose
// records are computed in parallel and inserted in order. A candidate covered
// by a record inserted earlier in its batch is discarded. Final passes fill
// holes that neighbour clamping opened.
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

PlacementStats place_records(RecordStore& store, const GBuffer& gb, const MakeRecord& make,
                             int coarsest_step = 32, int batch = 32);

}  // namespace trc
