#include "renderer/render/surface.h"

namespace trc {

namespace {

// A normal map's shading normal: the texel (in [0, 1], x and y scaled by
// `scale`) in the frame of the tangent t, the bitangent sign * n x t and the
// normal n. As MikkTSpace's pixel convention asks, the frame is rebuilt at
// each hit from the interpolated normal and tangent, and only the result is
// normalized.
V3f mapped_normal(const V3f& n, const V3f& t, float sign, const Color& texel, float scale) {
  float x = (2.f * texel.x - 1.f) * scale, y = (2.f * texel.y - 1.f) * scale,
        z = 2.f * texel.z - 1.f;
  return normalize_or(t * x + sign * n.cross(t) * y + n * z, n);
}

// Where a corner's tangent is unusable (a file's zero TANGENT, or one along
// the normal): the triangle's own dp/du in n's plane, and the sign that
// puts the bitangent toward decreasing v (glTF's v runs down the image, so
// the map's green "up" is -dp/dv). False when the mapping is degenerate.
bool triangle_tangent(const V3f& n, const V3f* p, const V2f* t, V3f& tangent, float& sign) {
  V3f dp1 = p[1] - p[0], dp2 = p[2] - p[0];
  V2f d1 = t[1] - t[0], d2 = t[2] - t[0];
  float det = d1.x * d2.y - d1.y * d2.x;
  if (!(std::abs(det) > 1e-20f)) return false;
  V3f dpdu = (dp1 * d2.y - dp2 * d1.y) / det, dpdv = (dp2 * d1.x - dp1 * d2.x) / det;
  tangent = dpdu - n * n.dot(dpdu);
  float len = tangent.length();
  if (!(len > 0.f)) return false;
  tangent /= len;
  sign = n.cross(tangent).dot(dpdv) > 0.f ? -1.f : 1.f;
  return true;
}

}  // namespace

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
  V3f n = accel.winding(hit.instance) * (wv[i1] - wv[i0]).cross(wv[i2] - wv[i0]);
  s.ng = normalize_or(n, V3f(0, 0, 1));
  s.front = s.ng.dot(ray.d) < 0.f;
  if (!s.front) s.ng = -s.ng;
  const std::vector<V3f>& wn = accel.normals(hit.instance);
  V3f ns_front = s.front ? s.ng : -s.ng;  // the interpolated normal, on the winding's front
  if (!wn.empty()) ns_front = normalize_or(b0 * wn[i0] + hit.u * wn[i1] + hit.v * wn[i2], ns_front);
  s.uv = mesh.uv(0, size_t(hit.prim), hit.u, hit.v);
  s.uv1 = mesh.uv(1, size_t(hit.prim), hit.u, hit.v);
  const Material& m = scene.materials[size_t(mesh.material)];
  auto at = [&](const TextureRef& r) { return r.apply(r.texcoord == 1 ? s.uv1 : s.uv); };
  const std::vector<V4f>& wt = accel.tangents(hit.instance);
  if (m.normal.valid() && !wt.empty()) {
    // The corners' tangents interpolated, then made orthogonal to the normal.
    const size_t c = 3 * size_t(hit.prim);
    V4f ti = b0 * wt[c] + hit.u * wt[c + 1] + hit.v * wt[c + 2];
    V3f tangent = V3f(ti.x, ti.y, ti.z) - ns_front * ns_front.dot(V3f(ti.x, ti.y, ti.z));
    float sign = ti.w < 0.f ? -1.f : 1.f;
    bool usable = tangent.length2() > 1e-12f;
    const std::vector<V2f>& uv = m.normal.texcoord == 1 ? mesh.uvs1 : mesh.uvs;
    if (!usable && !uv.empty()) {
      V3f p[3] = {wv[i0], wv[i1], wv[i2]};
      V2f t[3] = {m.normal.apply(uv[i0]), m.normal.apply(uv[i1]), m.normal.apply(uv[i2])};
      usable = triangle_tangent(ns_front, p, t, tangent, sign);
    }
    if (usable) {
      V2f q = at(m.normal);
      ns_front = mapped_normal(ns_front, tangent, sign,
                               scene.textures.lookup(m.normal.id, q.x, q.y), m.normal_scale);
    }
  }
  s.ns = s.front ? ns_front : -ns_front;
  if (s.ns.dot(s.ng) <= 0.f) s.ns = s.ng;  // interpolated normal on the far side: use the true one
  s.material = &m;
  s.kd = m.kd;
  s.ks = m.ks;
  s.exponent = m.exponent;
  Color tint(1);  // base color texture and vertex color
  if (m.kd_from_base_color) {
    if (m.base_color.valid()) {
      V2f q = at(m.base_color);
      tint = scene.textures.lookup(m.base_color.id, q.x, q.y);
    }
    if (!mesh.colors.empty())
      tint = mul(tint, b0 * mesh.colors[i0] + hit.u * mesh.colors[i1] + hit.v * mesh.colors[i2]);
  }
  if (lobes_per_hit(m)) {
    // Roughness, metallic or the dielectric F0 vary over the surface: the lobes at this hit.
    float metallic = m.metallic, roughness = m.roughness;
    if (m.metallic_roughness.valid()) {
      V2f q = at(m.metallic_roughness);
      Color mr = scene.textures.lookup(m.metallic_roughness.id, q.x, q.y);
      metallic *= mr.z;
      roughness *= mr.y;
    }
    Color dielectric = m.dielectric_f0;
    if (m.specular.valid() || m.specular_color.valid()) {
      Color color = m.specular_color_factor;
      float factor = m.specular_factor;
      if (m.specular_color.valid()) {
        V2f q = at(m.specular_color);
        color = mul(color, scene.textures.lookup(m.specular_color.id, q.x, q.y));
      }
      if (m.specular.valid()) {
        V2f q = at(m.specular);
        factor *= scene.textures.alpha(m.specular.id, q.x, q.y);
      }
      dielectric = specular_f0(m.ior_f0, color, factor);
    }
    Lobes l = pbr_lobes(mul(m.base_factor, tint), std::clamp(metallic, 0.f, 1.f),
                        std::clamp(roughness, 0.f, 1.f), dielectric);
    s.kd = l.kd;
    s.ks = l.ks;
    s.exponent = l.exponent;
  } else {
    s.kd = mul(s.kd, tint);
  }
  s.emitted = m.emission;
  if (m.emissive.valid() && m.is_emissive()) {
    V2f q = at(m.emissive);
    s.emitted = mul(s.emitted, scene.textures.lookup(m.emissive.id, q.x, q.y));
  }
  return s;
}

}  // namespace trc
