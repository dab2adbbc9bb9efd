// The C allocator's policy for a process that renders frame after frame.
#pragma once

namespace trc {

// Keeps the memory a frame frees for the next frame, instead of handing it
// back to the kernel. Every frame allocates and frees the same large buffers
// (G-buffer strips, per-sample shading, adaptive pixels' samples); with
// glibc's defaults each frame faulted their pages in again, serialised in
// the kernel (docs/benchmarks.md: 29 % of trc's shading pass on a small
// frame). Fixed thresholds: blocks up to 32 MiB (the ceiling of glibc's own
// dynamic threshold) come from the heaps, and the heaps' tops keep up to
// 256 MiB free. A worker thread's heap holds at most 64 MiB, and glibc
// unmaps such a heap once it is empty, so a worker's larger peak still
// faults. The cost: the process keeps its peak heap until it exits. Call
// once, first in main(). False where the allocator takes no such settings
// (not glibc): nothing changes then.
bool keep_freed_memory();

}  // namespace trc
