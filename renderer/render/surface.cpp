#include "renderer/render/surface.h"

namespace trc {

SurfacePoint make_surface(const Scene& scene, const Accel& accel, const Ray& ray, const Hit& hit) {
  SurfacePoint s;
  s.instance = hit.instance;
  s.prim = hit.prim;
  const Instance& inst = scene.instances[size_t(hit.instance)];
  const Mesh& mesh = scene.meshes[size_t(inst.mesh)];
  const std::vector<V3f>& wv = accel.vertices(hit.instance);
  uint32_t i0 = mesh.indices[3 * size_t(hit.prim)], i1 = mesh.indices[3 * size_t(hit.prim) + 1],
           i2 = mesh.indices[3 * size_t(hit.prim) + 2];
  float b0 = 1.f - hit.u - hit.v;
  // Barycentric interpolation is more accurate than o + t d far from the origin.
  s.p = b0 * wv[i0] + hit.u * wv[i1] + hit.v * wv[i2];
  V3f n = (wv[i1] - wv[i0]).cross(wv[i2] - wv[i0]);
  s.ng = normalize_or(n, V3f(0, 0, 1));
  s.front = s.ng.dot(ray.d) < 0.f;
  if (!s.front) s.ng = -s.ng;
  const std::vector<V3f>& wn = accel.normals(hit.instance);
  if (!wn.empty()) {
    s.ns = normalize_or(b0 * wn[i0] + hit.u * wn[i1] + hit.v * wn[i2], s.ng);
    if (!s.front) s.ns = -s.ns;
    if (s.ns.dot(s.ng) <= 0.f)
      s.ns = s.ng;  // interpolated normal on the far side: use the true one
  } else {
    s.ns = s.ng;
  }
  if (!mesh.uvs.empty()) s.uv = b0 * mesh.uvs[i0] + hit.u * mesh.uvs[i1] + hit.v * mesh.uvs[i2];
  const Material& m = scene.materials[size_t(mesh.material)];
  s.material = &m;
  s.kd = m.kd;
  s.ks = m.ks;
  s.exponent = m.exponent;
  if (m.base_color_texture >= 0 && m.kd_from_base_color)
    s.kd = mul(s.kd, scene.textures.lookup(m.base_color_texture, s.uv.x, s.uv.y));
  s.emitted = m.emission;
  if (m.emissive_texture >= 0 && m.is_emissive())
    s.emitted = mul(s.emitted, scene.textures.lookup(m.emissive_texture, s.uv.x, s.uv.y));
  return s;
}

}  // namespace trc
