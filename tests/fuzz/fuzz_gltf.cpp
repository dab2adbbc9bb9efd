// libFuzzer entry: trc::fuzz::gltf (tests/fuzz/fuzz_targets.h).
#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  trc::fuzz::gltf(data, size);
  return 0;
}
