// Counter-based sample streams keyed by (seed, frame, pixel, sample) and
// a dimension counter. Every value is a pure function of its key, so the same
// job gives the same pixels whatever the thread count or farm split.
#pragma once

#include <cstdint>

namespace trc {

inline uint64_t mix64(uint64_t z) {  // splitmix64 finalizer: full avalanche
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

inline uint64_t hash_key(uint64_t a, uint64_t b) { return mix64(a ^ mix64(b)); }

class Sampler {
 public:
  Sampler(uint64_t seed, uint32_t frame, uint64_t pixel, uint32_t sample)
      : base_(hash_key(hash_key(hash_key(seed, frame), pixel), sample)) {}
  // Generic key for streams that are not pixels (cache records, light tables).
  explicit Sampler(uint64_t key) : base_(mix64(key)) {}

  // Moves to an absolute dimension, so each use of randomness has a fixed slot.
  void set_dimension(uint32_t d) { dim_ = d; }
  uint32_t dimension() const { return dim_; }

  float next() {
    // splitmix64 over the dimension: one avalanche per value.
    uint64_t h = mix64(base_ + 0x632be59bd9b4e019ull * ++dim_);
    return float(h >> 40) * 0x1p-24f;  // 24 bits: uniform in [0, 1), never 1
  }

 private:
  uint64_t base_;
  uint32_t dim_ = 0;
};

}  // namespace trc
