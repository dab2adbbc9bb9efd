// What a shading routine needs at a ray hit, in world space at the frame the
// accel was last updated to. Normals face the side the ray came from:
// reflection is two-sided; emission is one-sided unless the material says so.
#pragma once

#include "renderer/accel/accel.h"
#include "renderer/scene/bsdf.h"
#include "renderer/scene/scene.h"

namespace trc {

struct SurfacePoint {
  V3f p;
  V3f ng;                   // unit geometric normal, on the incoming ray's side
  V3f ns;                   // unit shading normal, same side as ng
  V2f uv{0, 0}, uv1{0, 0};  // TEXCOORD_0 and _1
  int instance = -1, prim = -1;
  bool front = true;  // the ray hit the side the winding calls front
  const Material* material = nullptr;
  Color kd, ks;
  float exponent = 0;
  Color emitted{0};  // the material's emission here (its emissive texture included)

  // Emitted radiance toward the ray's origin.
  Color emission() const {
    return material && (front || material->double_sided) ? emitted : Color(0);
  }
  Bsdf bsdf() const { return Bsdf(kd, ks, exponent, ns); }
  // A glossy lobe here (per hit: a metallic-roughness texture varies it).
  bool glossy() const { return !is_black(ks) && exponent >= 1.f; }
};

SurfacePoint make_surface(const Scene& scene, const Accel& accel, const Ray& ray, const Hit& hit);

// Whether make_surface's point could emit: false when the hit's material has
// no emission (its emissive texture only scales the factor), without reconstructing it.
inline bool may_emit(const Scene& scene, const Hit& hit) {
  const Instance& inst = scene.instances[size_t(hit.instance)];
  return scene.materials[size_t(scene.meshes[size_t(inst.mesh)].material)].is_emissive();
}

}  // namespace trc
