// Pinhole camera from a glTF perspective camera: looks down its node's -Z,
// +Y up; the vertical field of view is the camera's, the aspect the image's.
#pragma once

#include "renderer/accel/ray.h"
#include "renderer/scene/scene.h"

namespace trc {

class Camera {
 public:
  Camera() = default;
  Camera(const CameraDesc& desc, const M44f& node_world, int width, int height);

  // Primary ray through image position (x, y) in pixels, y down.
  Ray generate(float x, float y) const;
  const M44f& camera_to_world() const { return to_world_; }
  const M44f& world_to_camera() const { return from_world_; }
  // Image position (pixels, y down) of a world point; false when it is not in
  // front of the camera.
  bool project(const V3f& p, float& x, float& y) const;
  // World size of one pixel at distance `dist` along the view axis.
  float pixel_footprint(float dist) const { return dist * 2.f * tan_half_ / float(h_); }
  // World to normalized device coordinates (x, y in [-1, 1]), as EXR's worldToNDC.
  M44f world_to_ndc() const;
  V3f position() const { return to_world_.translation(); }
  float tan_half_fov() const { return tan_half_; }
  int width() const { return w_; }
  int height() const { return h_; }

 private:
  M44f to_world_;  // rigid: scale removed from the node's matrix
  M44f from_world_;
  float tan_half_ = 0.4f, aspect_ = 1, znear_ = 0.01f;
  int w_ = 1, h_ = 1;
};

}  // namespace trc
