// Animation channels (glTF samplers bound to a node property) and their
// evaluation at a time in seconds. Pure functions of the keys.
#pragma once

#include <string>
#include <vector>

#include "renderer/core/math.h"

namespace trc {

enum class Interpolation { Linear, Step, CubicSpline };
enum class TrsPath { Translation, Rotation, Scale, Weights };

struct Track {
  int node = -1;
  int clip = 0;  // the glTF animation it belongs to
  TrsPath path = TrsPath::Translation;
  Interpolation interpolation = Interpolation::Linear;
  std::vector<float> times;   // strictly increasing, seconds
  std::vector<float> values;  // per key: 3 (or 4 for rotation) floats; x3 for CUBICSPLINE
                              // stored as in-tangent, value, out-tangent
  int width = 0;              // Weights: the morph target count
  int components() const {
    return path == TrsPath::Rotation ? 4 : path == TrsPath::Weights ? width : 3;
  }
};

// Value of a translation or scale track at time t (clamped outside the keys).
V3f sample_vec3(const Track& track, float t);
// Value of a rotation track at time t: slerp on LINEAR (shortest arc), Hermite
// on CUBICSPLINE then normalized, as glTF 2.0 specifies.
Quatf sample_quat(const Track& track, float t);
// Morph target weights of a Weights track at time t (width values).
std::vector<float> sample_weights(const Track& track, float t);

}  // namespace trc
