// Translation-rotation-scale transforms (glTF node TRS) as Imath matrices.
#pragma once

#include "renderer/core/math.h"

namespace trc {

struct Trs {
  V3f translation{0, 0, 0};
  Quatf rotation{1, 0, 0, 0};  // (w, x, y, z); glTF stores [x, y, z, w]
  V3f scale{1, 1, 1};
};

// glTF's T * R * S for column vectors is S * R * T for Imath's row vectors.
inline M44f trs_matrix(const Trs& trs) {
  M44f s;
  s.setScale(trs.scale);
  M44f r = trs.rotation.normalized().toMatrix44();
  M44f t;
  t.setTranslation(trs.translation);
  return s * r * t;
}

// glTF matrices are column-major for column vectors; read row by row they are
// exactly the transposed matrix that Imath's row vectors need.
inline M44f matrix_from_gltf(const double* m) {
  M44f r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r[i][j] = float(m[i * 4 + j]);
  return r;
}

}  // namespace trc
