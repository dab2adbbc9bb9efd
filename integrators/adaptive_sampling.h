// How many times its samples a noisy pixel takes again (pure math).
#pragma once

#include <algorithm>
#include <cmath>

namespace trc {

// A pixel's noise falls as one over the square root of its sample count, so
// spp (err / threshold)^2 samples bring it to the threshold: the multiple of
// spp that takes, rounded up, at least 2 (fewer would not be worth shading the
// pixel again) and at most `factor`. One noise estimate from spp samples is
// itself noisy; the cap bounds what a wrong one costs.
inline int adaptive_multiple(double err, double threshold, int factor) {
  if (!(threshold > 0) || !(err > threshold) || factor <= 1) return 1;
  double need = std::ceil((err / threshold) * (err / threshold));
  return int(std::clamp(need, 2.0, double(factor)));
}

}  // namespace trc
