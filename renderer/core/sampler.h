// Counter-based sample streams keyed by (seed, frame, pixel, sample) and
// a dimension counter. Every value is a pure function of its key, so the same
// job gives the same pixels whatever the thread count or farm split.
//
// Two kinds of camera-sample stream:
//   random: independent uniform numbers (splitmix64 of key and dimension).
//   sobol:  a pixel's `count` samples, padded per dimension pair: the pair
//           (2k+1, 2k+2) of sample s is point perm_k(s) of the (0,2)-sequence
//           (van der Corput, Sobol's second dimension), Owen-scrambled by a
//           hash of (pixel, k). Each pair of a pixel's samples is then a
//           randomized (0,2)-net for power-of-two counts (every elementary
//           interval of area 1/count holds one point), unbiased per value,
//           and the per-pair index permutation decorrelates the pairs (the
//           design of pbrt-v4's PaddedSobolSampler; scrambling after Burley,
//           "Practical Hash-based Owen Scrambling", JCGT 2020).
// Callers put each 2D use (pixel jitter, a light's point, a BSDF direction)
// on one pair: dimensions 1-2, then 3-4, ... (the first next() is dimension 1).
#pragma once

#include <cstdint>

namespace trc {

inline uint64_t mix64(uint64_t z) {  // splitmix64 finalizer: full avalanche
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

inline uint64_t hash_key(uint64_t a, uint64_t b) {
  return mix64(a ^ mix64(b));
}

enum class SamplerKind { Random, Sobol };

namespace lds {

inline uint32_t reverse_bits(uint32_t v) {
  v = ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
  v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
  v = ((v >> 4) & 0x0f0f0f0fu) | ((v & 0x0f0f0f0fu) << 4);
  v = ((v >> 8) & 0x00ff00ffu) | ((v & 0x00ff00ffu) << 8);
  return (v >> 16) | (v << 16);
}

// Point i of Sobol's second dimension as 32 fixed-point bits, bit-reversed
// (so bit 0 is the point's first binary digit): its direction numbers are the
// rows of Pascal's triangle mod 2 (v_{k+1} = v_k ^ v_k >> 1, here mirrored).
// Linear over GF(2) in i's bits, so two byte tables cover indices < 2^16.
inline uint32_t sobol2_reversed_slow(uint32_t i) {
  uint32_t r = 0;
  for (uint32_t v = 1u; i; i >>= 1, v ^= v << 1) r ^= v & (0u - (i & 1u));
  return r;
}
struct Sobol2Tables {
  uint32_t t[2][256];
  Sobol2Tables() {
    for (uint32_t b = 0; b < 256; ++b)
      t[0][b] = sobol2_reversed_slow(b), t[1][b] = sobol2_reversed_slow(b << 8);
  }
};
inline const Sobol2Tables kSobol2Tables;
inline uint32_t sobol2_reversed(uint32_t i) {
  if (i >> 16) return sobol2_reversed_slow(i);
  return kSobol2Tables.t[0][i & 255u] ^ kSobol2Tables.t[1][i >> 8];
}
inline uint32_t sobol2(uint32_t i) {
  return reverse_bits(sobol2_reversed(i));
}

// Laine-Karras hash on a bit-reversed value: each step changes a bit only by
// the bits below it (additions and products carry upward), so in the
// original order every digit is permuted by a function of the digits above
// it: Owen's nested scrambling. Burley's constants.
inline uint32_t laine_karras(uint32_t v, uint32_t seed) {
  v += seed;
  v ^= v * 0x6c50b47cu;
  v ^= v * 0xb82f1e52u;
  v ^= v * 0xc7afe638u;
  v ^= v * 0x8d22f6e6u;
  return v;
}
inline uint32_t owen_scramble(uint32_t v, uint32_t seed) {
  return reverse_bits(laine_karras(reverse_bits(v), seed));
}

// A pseudo-random permutation of [0, n), element i: an invertible mix on the
// smallest power-of-two range holding n (xor, odd multiplier, xorshift: each
// a bijection mod 2^bits), walked until it lands below n. Short on purpose:
// it only decorrelates one dimension pair from the next.
inline uint32_t permute(uint32_t i, uint32_t n, uint64_t key) {
  if (n <= 1) return 0;
  uint32_t bits = 32 - uint32_t(__builtin_clz(n - 1));
  uint32_t mask = bits >= 32 ? 0xffffffffu : (1u << bits) - 1;
  uint32_t k0 = uint32_t(key), k1 = uint32_t(key >> 32) | 1u, shift = (bits + 1) / 2;
  do {
    i = ((i ^ k0) * k1) & mask;
    i ^= i >> shift;
  } while (i >= n);
  return i;
}

}  // namespace lds

class Sampler {
 public:
  // Random stream of one camera sample.
  Sampler(uint64_t seed, uint32_t frame, uint64_t pixel, uint32_t sample)
      : base_(hash_key(hash_key(hash_key(seed, frame), pixel), sample)) {}
  // Generic random stream for what is not a camera sample (records, light tables).
  explicit Sampler(uint64_t key) : base_(mix64(key)) {}
  // Camera sample `sample` of the `count` a pixel takes, of the given kind.
  // With `skip` > 0, of the `count` that follow the pixel's first `skip`:
  // sobol takes the sequence's points skip .. skip + count - 1 in every
  // dimension pair, so the two sets together are its first skip + count
  // points (a noisy pixel's added samples fill in between the ones it has).
  static Sampler camera(SamplerKind kind, uint64_t seed, uint32_t frame, uint64_t pixel,
                        uint32_t sample, uint32_t count, uint32_t skip = 0) {
    Sampler s(seed, frame, pixel, skip + sample);
    if (kind == SamplerKind::Sobol) {
      s.sobol_ = true;
      s.base_ =
          hash_key(hash_key(seed ^ 0x736f626f6cull, frame), pixel);  // "sobol": no sample index
      s.index_ = sample;
      s.count_ = count;
      s.skip_ = skip;
    }
    return s;
  }

  // Moves to an absolute dimension, so each use of randomness has a fixed slot:
  // the next value is dimension d + 1.
  void set_dimension(uint32_t d) { dim_ = d; }
  uint32_t dimension() const { return dim_; }
  // Skips to the first dimension of the next pair (a no-op when already there).
  void align_pair() { dim_ += dim_ & 1u; }

  float next() {
    ++dim_;
    if (!sobol_) {
      // splitmix64 over the dimension: one avalanche per value.
      uint64_t h = mix64(base_ + 0x632be59bd9b4e019ull * dim_);
      return float(h >> 40) * 0x1p-24f;  // 24 bits: uniform in [0, 1), never 1
    }
    if (dim_ == pending_dim_) return pending_;  // the second value of the pair just drawn
    float v[2];
    sobol_pair((dim_ - 1) >> 1, v);
    if ((dim_ - 1) & 1u) return v[1];  // a jump straight to a pair's second value
    pending_ = v[1];
    pending_dim_ = dim_ + 1;
    return v[0];
  }

 private:
  // Both values of dimension pair k (dimensions 2k+1, 2k+2) for this sample.
  void sobol_pair(uint32_t k, float* out) const {
    uint64_t h = mix64(base_ + 0x9e3779b97f4a7c15ull * (uint64_t(k) + 1));
    uint32_t i = skip_ + lds::permute(index_, count_, h * 0xd1342543de82ef95ull);
    // Van der Corput's point i is reverse_bits(i): scrambled in the reversed domain directly.
    uint32_t a = lds::reverse_bits(lds::laine_karras(i, uint32_t(h)));
    uint32_t b = lds::reverse_bits(lds::laine_karras(lds::sobol2_reversed(i), uint32_t(h >> 32)));
    out[0] = float(a >> 8) * 0x1p-24f;
    out[1] = float(b >> 8) * 0x1p-24f;
  }

  uint64_t base_;
  uint32_t dim_ = 0;
  bool sobol_ = false;
  uint32_t index_ = 0, count_ = 1, skip_ = 0;
  uint32_t pending_dim_ = 0;  // dimension whose value is in pending_ (0: none)
  float pending_ = 0;
};

}  // namespace trc
