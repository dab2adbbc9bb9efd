// The one Embree wrapper. One Embree geometry per instance (glTF node x
// primitive) in a single scene, so every hit names its node. The emissive
// instances are also in a second scene over the same buffers, for the rays
// that can only gather emission (intersect_emitters).
//
// Per-frame update policy (measured with Embree 3.13 on the project machine):
// a scene commit without RTC_SCENE_FLAG_DYNAMIC rebuilds everything (25 ms at
// 200K triangles); with RTC_SCENE_FLAG_DYNAMIC only changed geometries are
// rebuilt (0.3-2 ms). Two-level instancing commits in microseconds but traces
// 17-23 % slower, and frames here take seconds of tracing: a 20 % slower trace
// costs far more than 2 ms of rebuild. So: flat world-space geometry,
// static meshes built once at high quality, animated meshes transformed on the
// CPU each frame and refit (RTC_BUILD_QUALITY_REFIT: rigid motion keeps the
// topology, so the refit tree stays tight).
// alphaMode MASK materials are cut out by an Embree filter function on their
// geometries: every ray (camera, gather, shadow) passes where alpha < cutoff.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "renderer/accel/ray.h"
#include "renderer/scene/scene.h"

namespace trc {

struct RecordedRay {  // for the raw-throughput benchmark
  Ray ray;
  bool shadow;
  bool emitters = false;  // traced against the emitters' scene alone
};

class Accel {
 public:
  struct Mask {  // what an alphaMode MASK geometry's filter function reads
    const Scene* scene = nullptr;
    const Mesh* mesh = nullptr;
    float cutoff = 0.5f;
  };
  // With `emitter_scene`, the emissive instances get a scene of their own
  // too (intersect_emitters; /lights/emitter_scene).
  explicit Accel(const Scene& scene, bool emitter_scene = true);
  ~Accel();
  Accel(const Accel&) = delete;
  Accel& operator=(const Accel&) = delete;

  // Moves the animated instances to `state` and commits. Static ones never change.
  void update(const SceneState& state);

  Hit intersect(const Ray& ray) const;
  bool occluded(const Ray& ray) const;
  // The closest hit among the emissive instances alone (a scene of their
  // own), as intersect() names it; none where the scene has no emitter. With
  // occluded() up to that hit, a ray that can only gather emission (a path's
  // last BSDF ray) finds what intersect() would, without a full traversal.
  Hit intersect_emitters(const Ray& ray) const;
  // Whether the accel was made with the emitters' scene (/lights/emitter_scene).
  bool emitter_scene() const { return emitter_scene_; }
  bool has_emitters() const { return emitters_handle_ != nullptr; }  // in that scene
  // Up to 16 rays as one Embree packet (rays[i] for i < count); for coherent
  // rays such as a record's hemisphere, which share their origin.
  void intersect16(const Ray* rays, int count, Hit* hits) const;

  // World-space vertices of an instance at the last update, and its normal matrix.
  const std::vector<V3f>& vertices(int instance) const { return geoms_[size_t(instance)].world; }
  // World-space unit vertex normals (empty when the mesh has none).
  const std::vector<V3f>& normals(int instance) const { return geoms_[size_t(instance)].normals; }
  // World-space normal-map tangents, per corner (empty when the mesh has none).
  const std::vector<V4f>& tangents(int instance) const { return geoms_[size_t(instance)].tangents; }
  // +1, or -1 where the instance's matrix mirrors: glTF then takes clockwise
  // winding as the front (a skinned mesh's own matrix is not applied: +1).
  float winding(int instance) const { return geoms_[size_t(instance)].winding; }
  const M44f& world_inverse(int instance) const { return geoms_[size_t(instance)].inverse; }
  const M44f& world(int instance) const { return geoms_[size_t(instance)].xform; }

  // When set, every traced ray is appended (from any thread) for benchmarks.
  void record_rays(std::vector<RecordedRay>* sink);
  // Traces a recorded ray again as it was traced; whether it hit.
  bool replay(const RecordedRay& r) const;

  double last_update_seconds() const { return update_seconds_; }
  // World-space bounds of all geometry at the last update (empty for no geometry).
  void bounds(V3f& lo, V3f& hi) const;

 private:
  struct Geom {
    unsigned id;
    Mask mask;
    std::vector<V3f> world;     // world-space vertices (padded for Embree's 16-byte reads)
    std::vector<V3f> normals;   // world-space vertex normals, transformed once per update
    std::vector<V4f> tangents;  // world-space per-corner tangents, likewise
    M44f xform, inverse;
    bool animated;
    float winding = 1;
    bool deform = false;  // skinned or morphed: vertices from deform_instance()
    int emitter_id = -1;  // its geometry in the emitters' scene, if its material emits
  };
  void record(const Ray& r, bool shadow, bool emitters = false) const;
  // Attaches instance i's Embree triangle geometry (its buffers shared, its
  // mask filter set) to `scene`; its id there.
  unsigned attach(void* scene, size_t instance);

  const Scene& scene_;
  void* device_;
  void* scene_handle_;
  bool emitter_scene_;
  void* emitters_handle_ = nullptr;    // the emissive instances' own scene (none: no emitter)
  std::vector<int> emitter_instance_;  // its geometry ids' instances
  std::vector<Geom> geoms_;
  std::vector<RecordedRay>* sink_ = nullptr;
  double update_seconds_ = 0;
};

}  // namespace trc
