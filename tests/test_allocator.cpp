// The allocator policy of renderer/core/allocator.h: the buffers a frame
// frees serve the next frame without touching fresh pages again.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "renderer/core/allocator.h"

namespace {

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// One frame's worth of buffers, as the shading pass has them: a worker
// thread's (its own heap) and the main thread's, a few MiB each, filled
// and freed.
void frame() {
  std::thread worker([] {
    std::vector<float> strip(1 << 20, 1.f);
    std::vector<float> shade(3 << 19, 2.f);
    std::vector<char> cells(5 << 20, 1);
  });
  worker.join();
  std::vector<float> gbuffer(1 << 20, 1.f);
  std::vector<double> weights(1 << 19, 2.0);
}

long faults_per_frame(int frames) {
  long f0 = minor_faults();
  for (int i = 0; i < frames; ++i) frame();
  return (minor_faults() - f0) / frames;
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitizerAllocator = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitizerAllocator = true;
#else
constexpr bool kSanitizerAllocator = false;
#endif
#else
constexpr bool kSanitizerAllocator = false;
#endif

// The measure in a process of its own (a re-executed test binary): earlier
// tests' frees would have moved glibc's dynamic thresholds already.
void measure_and_exit() {
  // glibc's defaults: each frame faults most of its 4,600 pages in again
  // (about 3,800 a frame here; fewer where transparent huge pages are
  // always on), reported for the record only.
  frame();
  frame();
  long before = faults_per_frame(4);
  bool applied = trc::keep_freed_memory();
  frame();  // the heaps grow to the frame's peak once
  frame();
  long after = faults_per_frame(8);
  std::fprintf(stderr, "applied %d, faults a frame: %ld before, %ld after\n", int(applied), before,
               after);
  std::_Exit(applied && after < 50 ? 0 : 1);
}

}  // namespace

TEST(Allocator, AFramesFreedBuffersServeTheNextWithoutPageFaults) {
  if (kSanitizerAllocator) GTEST_SKIP() << "AddressSanitizer's allocator takes no mallopt settings";
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(measure_and_exit(), testing::ExitedWithCode(0), "applied 1");
}
