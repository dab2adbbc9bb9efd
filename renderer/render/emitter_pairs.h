// Partners for one-sided emitters (/lights/pick "facing"): each emissive
// triangle of a mesh is paired with one of the same mesh that faces most
// nearly the other way (a lamp's far side with its near side). A power pick
// that draws an emitter whose back the shading point sees gives the sample
// to its partner instead, which then likely faces the point: on a closed
// one-sided lamp (an emissive sphere) a far point wastes almost no sample,
// where the power pick wastes half. The redirect depends on the point only
// through which side of a plane it is on, so a pixel's picks stay the same
// from frame to frame as the point moves (unlike a tree's, whose
// probabilities move with it), and the noise does not flicker more.
#pragma once

#include <vector>

#include "renderer/core/math.h"

namespace trc {

// One emitter as the pairing sees it: its normal in its mesh's own space (so
// that the pairs do not change as the mesh moves), its group (its instance:
// pairs never cross), and whether it can take part (one-sided, power > 0).
struct PairCandidate {
  V3f n;
  int group = 0;
  bool pairable = false;
  bool operator==(const PairCandidate& o) const {
    return n == o.n && group == o.group && pairable == o.pairable;
  }
};

// partner[i]: the emitter paired with i, or -1. An involution (partner of
// partner is i), deterministic (emitters taken in index order; ties to the
// lower index); a pair's normals are within 60 degrees of opposite (dot <
// -0.5); an emitter whose normal is not finite is left alone. Near O(n):
// normals are bucketed on a cube map, and each emitter looks at a bounded
// number of candidates in the bucket of its opposite direction and its
// neighbours.
std::vector<int> facing_partners(const std::vector<PairCandidate>& emitters);

// A session's pairs, made once: FrameLights is built every frame, but the
// candidates (mesh-space normals, instances, which have power) change only
// when a lamp's power does. Pairs again whenever the candidates differ.
class PairCache {
 public:
  const std::vector<int>& partners(const std::vector<PairCandidate>& c) {
    if (builds_ == 0 || c != candidates_) {
      candidates_ = c;
      partners_ = facing_partners(c);
      ++builds_;
    }
    return partners_;
  }
  int builds() const { return builds_; }

 private:
  std::vector<PairCandidate> candidates_;
  std::vector<int> partners_;
  int builds_ = 0;
};

}  // namespace trc
