#include "renderer/render/camera.h"

#include <cmath>

namespace trc {

Camera::Camera(const CameraDesc& desc, const M44f& m, int width, int height)
    : tan_half_(std::tan(0.5f * desc.yfov)),
      aspect_(float(width) / float(height)),
      znear_(desc.znear > 0 ? desc.znear : 0.01f),
      w_(width),
      h_(height) {
  V3f x = normalize_or(V3f(m[0][0], m[0][1], m[0][2]), V3f(1, 0, 0));
  V3f y = normalize_or(V3f(m[1][0], m[1][1], m[1][2]), V3f(0, 1, 0));
  V3f z = normalize_or(x.cross(y), V3f(0, 0, 1));
  y = z.cross(x);
  to_world_ = M44f(x.x, x.y, x.z, 0, y.x, y.y, y.z, 0, z.x, z.y, z.z, 0, m[3][0], m[3][1], m[3][2], 1);
}

Ray Camera::generate(float x, float y) const {
  float sx = (2.f * x / float(w_) - 1.f) * tan_half_ * aspect_;
  float sy = (1.f - 2.f * y / float(h_)) * tan_half_;
  Ray r;
  r.o = to_world_.translation();
  r.d = transform_dir(to_world_, V3f(sx, sy, -1.f)).normalized();
  r.tnear = 0;  // glTF's znear clips rasterizers; a path tracer starts at the pinhole
  return r;
}

M44f Camera::world_to_ndc() const {
  // Camera space (looking down -z) to NDC: x' = x / (-z tan aspect), y' = y / (-z tan).
  M44f proj(1.f / (tan_half_ * aspect_), 0, 0, 0, 0, 1.f / tan_half_, 0, 0, 0, 0, -1, -1, 0, 0,
            -2.f * znear_, 0);
  return world_to_camera() * proj;
}

}  // namespace trc
