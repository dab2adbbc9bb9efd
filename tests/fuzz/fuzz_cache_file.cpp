// libFuzzer entry: trc::fuzz::cache_file (tests/fuzz/fuzz_targets.h).
#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  trc::fuzz::cache_file(data, size);
  return 0;
}
