#include "renderer/accel/accel.h"

#include <embree3/rtcore.h>

#include <chrono>
#include <mutex>

#include "renderer/accel/ray_log.h"
#include "renderer/core/error.h"
#include "renderer/core/log.h"
#include "renderer/scene/deform.h"

namespace trc {
namespace {

RTCDevice dev(void* p) {
  return static_cast<RTCDevice>(p);
}
RTCScene scn(void* p) {
  return static_cast<RTCScene>(p);
}

void embree_error(void*, RTCError code, const char* str) {
  log::error(std::string("Embree error ") + std::to_string(int(code)) + ": " + (str ? str : ""));
}

std::mutex g_record_mutex;

RTCRay to_rtc(const Ray& r) {
  RTCRay x;
  x.org_x = r.o.x, x.org_y = r.o.y, x.org_z = r.o.z;
  x.dir_x = r.d.x, x.dir_y = r.d.y, x.dir_z = r.d.z;
  x.tnear = r.tnear;
  x.tfar = r.tfar;
  x.time = 0;
  x.mask = 0xffffffffu;
  x.id = 0;
  x.flags = 0;
  return x;
}

void transform_mesh(const Mesh& mesh, const M44f& m, const M44f& inverse, std::vector<V3f>& out,
                    std::vector<V3f>& normals, std::vector<V4f>& tangents) {
  out.resize(mesh.positions.size() + 1);  // one spare: Embree reads 16 bytes at the last vertex
  for (size_t i = 0; i < mesh.positions.size(); ++i) out[i] = transform_point(m, mesh.positions[i]);
  out.back() = V3f(0);
  normals.resize(mesh.normals.size());
  for (size_t i = 0; i < mesh.normals.size(); ++i)
    normals[i] = normalize_or(transform_normal(inverse, mesh.normals[i]), V3f(0, 0, 1));
  transform_tangents(mesh.tangents, m, tangents);
}

// The closest hit in scene s, its instance the Embree geometry id.
Hit closest_hit(RTCScene s, const Ray& ray) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray = to_rtc(ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(s, &ctx, &rh);
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.t = rh.ray.tfar;
  h.instance = int(rh.hit.geomID);
  h.prim = int(rh.hit.primID);
  h.u = rh.hit.u;
  h.v = rh.hit.v;  // Embree's Ng is left-handed; surfaces compute their own normal
  return h;
}

// alphaMode MASK: a hit where the material's alpha is below its cutoff is
// not a hit (for intersection and occlusion rays alike).
void mask_filter(const RTCFilterFunctionNArguments* args) {
  const auto* m = static_cast<const Accel::Mask*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    size_t prim = RTCHitN_primID(args->hit, args->N, i);
    float u = RTCHitN_u(args->hit, args->N, i), v = RTCHitN_v(args->hit, args->N, i);
    if (m->scene->alpha(*m->mesh, prim, u, v) < m->cutoff) args->valid[i] = 0;
  }
}

// glTF: a mirroring node matrix makes clockwise winding the front; a skinned
// mesh's own matrix is not applied, so it keeps +1.
float winding_of(const Instance& inst, const M44f& m) {
  return inst.skin >= 0 ? 1.f : handedness(m);
}

}  // namespace

Accel::Accel(const Scene& scene, bool emitter_scene)
    : scene_(scene), emitter_scene_(emitter_scene) {
  RTCDevice d = rtcNewDevice(nullptr);
  if (!d) throw RenderError("cannot create the Embree device");
  rtcSetDeviceErrorFunction(d, embree_error, nullptr);
  device_ = d;
  RTCScene s = rtcNewScene(d);
  bool any_animated = false;
  for (size_t i = 0; i < scene.instances.size(); ++i) any_animated |= scene.instance_animated(i);
  rtcSetSceneFlags(s, any_animated ? RTC_SCENE_FLAG_DYNAMIC : RTC_SCENE_FLAG_NONE);
  rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_MEDIUM);
  scene_handle_ = s;

  SceneState rest = scene.at(0.f);
  geoms_.resize(scene.instances.size());
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    const Mesh& mesh = scene.meshes[size_t(inst.mesh)];
    Geom& g = geoms_[i];
    g.animated = scene.instance_animated(i);
    g.xform = rest.world[size_t(inst.node)];
    g.inverse = g.xform.inverse();
    g.deform = needs_deform(scene, i);
    g.winding = winding_of(inst, g.xform);
    if (g.deform)
      deform_instance(scene, rest, i, g.world, g.normals, &g.tangents);
    else
      transform_mesh(mesh, g.xform, g.inverse, g.world, g.normals, g.tangents);
    const Material& mat = scene.materials[size_t(mesh.material)];
    if (mat.mask) g.mask = {&scene, &mesh, mat.alpha_cutoff};  // geoms_ is never resized again
    g.id = attach(s, i);
    TRC_CHECK(g.id == i, "Embree geometry ids must equal instance indices");
    if (emitter_scene && mat.is_emissive()) {
      // The same vertex and index buffers again, in the emitters' own scene.
      if (!emitters_handle_) {
        RTCScene e = rtcNewScene(d);
        rtcSetSceneFlags(e, any_animated ? RTC_SCENE_FLAG_DYNAMIC : RTC_SCENE_FLAG_NONE);
        rtcSetSceneBuildQuality(e, RTC_BUILD_QUALITY_MEDIUM);
        emitters_handle_ = e;
      }
      g.emitter_id = int(attach(emitters_handle_, i));
      TRC_CHECK(size_t(g.emitter_id) == emitter_instance_.size(),
                "Embree emitter ids run 0, 1, ...");
      emitter_instance_.push_back(int(i));
    }
  }
  rtcCommitScene(s);
  if (emitters_handle_) rtcCommitScene(scn(emitters_handle_));
}

unsigned Accel::attach(void* scene, size_t instance) {
  Geom& g = geoms_[instance];
  const Mesh& mesh = scene_.meshes[size_t(scene_.instances[instance].mesh)];
  RTCGeometry geom = rtcNewGeometry(dev(device_), RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, g.world.data(), 0,
                             sizeof(V3f), mesh.positions.size());
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.indices.data(),
                             0, 3 * sizeof(uint32_t), mesh.triangle_count());
  rtcSetGeometryBuildQuality(geom, g.animated ? RTC_BUILD_QUALITY_REFIT : RTC_BUILD_QUALITY_HIGH);
  if (g.mask.scene) {
    rtcSetGeometryUserData(geom, &g.mask);
    rtcSetGeometryIntersectFilterFunction(geom, mask_filter);
    rtcSetGeometryOccludedFilterFunction(geom, mask_filter);
  }
  rtcCommitGeometry(geom);
  unsigned id = rtcAttachGeometry(scn(scene), geom);
  rtcReleaseGeometry(geom);  // the scene holds it
  return id;
}

Accel::~Accel() {
  if (emitters_handle_) rtcReleaseScene(scn(emitters_handle_));
  rtcReleaseScene(scn(scene_handle_));
  rtcReleaseDevice(dev(device_));
}

void Accel::update(const SceneState& state) {
  auto start = std::chrono::steady_clock::now();
  bool changed = false, emitters_changed = false;
  for (size_t i = 0; i < geoms_.size(); ++i) {
    Geom& g = geoms_[i];
    const M44f& m = state.world[size_t(scene_.instances[i].node)];
    if (!g.animated) continue;
    if (g.deform) {
      // Skinned or morphed: the vertices move within the mesh (same count:
      // the shared buffer stays valid; assign() keeps the capacity).
      g.xform = m;
      g.inverse = m.inverse();
      g.winding = winding_of(scene_.instances[i], m);
      deform_instance(scene_, state, i, g.world, g.normals, &g.tangents);
    } else {
      if (m == g.xform) continue;
      g.xform = m;
      g.inverse = m.inverse();
      g.winding = winding_of(scene_.instances[i], m);
      const Mesh& mesh = scene_.meshes[size_t(scene_.instances[i].mesh)];
      transform_mesh(mesh, m, g.inverse, g.world, g.normals,
                     g.tangents);  // same size: the buffer stays valid
    }
    RTCGeometry geom = rtcGetGeometry(scn(scene_handle_), g.id);
    rtcUpdateGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(geom);
    changed = true;
    if (g.emitter_id >= 0) {
      RTCGeometry e = rtcGetGeometry(scn(emitters_handle_), unsigned(g.emitter_id));
      rtcUpdateGeometryBuffer(e, RTC_BUFFER_TYPE_VERTEX, 0);
      rtcCommitGeometry(e);
      emitters_changed = true;
    }
  }
  if (changed) rtcCommitScene(scn(scene_handle_));
  if (emitters_changed) rtcCommitScene(scn(emitters_handle_));
  update_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void Accel::bounds(V3f& lo, V3f& hi) const {
  RTCBounds b;
  rtcGetSceneBounds(scn(scene_handle_), &b);
  lo = V3f(b.lower_x, b.lower_y, b.lower_z);
  hi = V3f(b.upper_x, b.upper_y, b.upper_z);
}

void Accel::record_rays(std::vector<RecordedRay>* sink) {
  sink_ = sink;
}

void Accel::record(const Ray& r, bool shadow, bool emitters) const {
  std::lock_guard<std::mutex> lock(g_record_mutex);
  sink_->push_back({r, shadow, emitters});
}

bool Accel::replay(const RecordedRay& r) const {
  if (r.shadow) return occluded(r.ray);
  return (r.emitters ? intersect_emitters(r.ray) : intersect(r.ray)).valid();
}

Hit Accel::intersect(const Ray& ray) const {
  if (sink_) record(ray, false);
  Hit h = closest_hit(scn(scene_handle_), ray);
  RayLog::add(ray, h.valid() ? h.t : ray.tfar);
  return h;
}

void Accel::intersect16(const Ray* rays, int count, Hit* hits) const {
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (int i = 0; i < 16; ++i) {
    valid[i] = i < count ? -1 : 0;
    const Ray& r = rays[i < count ? i : 0];
    if (sink_ && i < count) record(r, false);
    rh.ray.org_x[i] = r.o.x;
    rh.ray.org_y[i] = r.o.y;
    rh.ray.org_z[i] = r.o.z;
    rh.ray.dir_x[i] = r.d.x;
    rh.ray.dir_y[i] = r.d.y;
    rh.ray.dir_z[i] = r.d.z;
    rh.ray.tnear[i] = r.tnear;
    rh.ray.tfar[i] = r.tfar;
    rh.ray.time[i] = 0;
    rh.ray.mask[i] = 0xffffffffu;
    rh.ray.id[i] = unsigned(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(valid, scn(scene_handle_), &ctx, &rh);
  for (int i = 0; i < count; ++i) {
    Hit& h = hits[i];
    h = Hit();
    if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
    h.t = rh.ray.tfar[i];
    h.instance = int(rh.hit.geomID[i]);
    h.prim = int(rh.hit.primID[i]);
    h.u = rh.hit.u[i];
    h.v = rh.hit.v[i];
  }
  if (RayLog::open())
    for (int i = 0; i < count; ++i)
      RayLog::add(rays[i], hits[i].valid() ? hits[i].t : rays[i].tfar);
}

Hit Accel::intersect_emitters(const Ray& ray) const {
  if (!emitters_handle_) return Hit();
  if (sink_) record(ray, false, true);
  Hit h = closest_hit(scn(emitters_handle_), ray);
  RayLog::add(ray, h.valid() ? h.t : ray.tfar);
  if (h.valid()) h.instance = emitter_instance_[size_t(h.instance)];
  return h;
}

bool Accel::occluded(const Ray& ray) const {
  if (sink_) record(ray, true);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r = to_rtc(ray);
  rtcOccluded1(scn(scene_handle_), &ctx, &r);
  RayLog::add(ray, ray.tfar);  // a mover anywhere along it could block it
  return r.tfar < 0.f;         // Embree sets tfar to -inf on a hit
}

}  // namespace trc
