#include "renderer/render/camera.h"

#include <cmath>

namespace trc {

Camera::Camera(const CameraDesc& desc, const M44f& m, int width, int height)
    : tan_half_(std::tan(0.5f * desc.yfov)),
      aspect_(float(width) / float(height)),
      znear_(desc.znear > 0 ? desc.znear : 0.01f),
      w_(width),
      h_(height) {
  if (desc.fov_on_shorter_side && aspect_ < 1.f) tan_half_ /= aspect_;
  V3f x = normalize_or(V3f(m[0][0], m[0][1], m[0][2]), V3f(1, 0, 0));
  V3f y = normalize_or(V3f(m[1][0], m[1][1], m[1][2]), V3f(0, 1, 0));
  V3f z = normalize_or(x.cross(y), V3f(0, 0, 1));
  y = z.cross(x);
  to_world_ =
      M44f(x.x, x.y, x.z, 0, y.x, y.y, y.z, 0, z.x, z.y, z.z, 0, m[3][0], m[3][1], m[3][2], 1);
  from_world_ = to_world_.inverse();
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

bool Camera::project(const V3f& p, float& x, float& y) const {
  V3f c = transform_point(from_world_, p);  // camera space, looking down -z
  if (c.z >= -1e-6f) return false;
  float sx = c.x / (-c.z * tan_half_ * aspect_), sy = c.y / (-c.z * tan_half_);
  x = 0.5f * (sx + 1.f) * float(w_);
  y = 0.5f * (1.f - sy) * float(h_);
  return true;
}

M44f Camera::world_to_ndc() const {
  // Camera space (looking down -z) to NDC: x' = x / (-z tan aspect), y' = y / (-z tan).
  M44f proj(1.f / (tan_half_ * aspect_), 0, 0, 0, 0, 1.f / tan_half_, 0, 0, 0, 0, -1, -1, 0, 0,
            -2.f * znear_, 0);
  return world_to_camera() * proj;
}

}  // namespace trc
