// The C allocator's policy for a process that renders frame after frame.
#pragma once

namespace trc {

// Keeps the memory a frame frees for the next frame, instead of handing it
// back to the kernel. Every frame allocates and frees the same large buffers
// (G-buffer strips, per-sample shading, a pixel's adaptive samples); glibc by
// default maps each block over its (dynamic) mmap threshold with mmap of its
// own and unmaps it on free, and trims the heaps' tops, so every frame
// touched fresh pages again. Those page faults, serialised in the kernel,
// were 29 % of `trc`'s shading pass on cube_in_a_box at 80x60 (3.70 s
// against 2.62 s for 100 frames; 146,000 minor faults against 15,300).
// Fixed thresholds: blocks up to 32 MiB (glibc's largest mmap threshold)
// come from the heaps, and a heap keeps up to 256 MiB free at its top. The
// cost is that a process holds its peak heap until it exits, which a
// renderer reaches in its first frame anyway. Call once, first thing in
// main(). Returns false where the allocator takes no such settings (not
// glibc, or a sanitizer's allocator): nothing changes then.
bool keep_freed_memory();

}  // namespace trc
