#include "renderer/render/lights.h"

#include <algorithm>

namespace trc {

LightPick light_pick(const std::string& name) {
  if (name == "tree") return LightPick::Tree;
  return name == "facing" ? LightPick::Facing : LightPick::Power;
}

EmitterSampling emitter_sampling(const std::string& name) {
  return name == "area" ? EmitterSampling::Area : EmitterSampling::SolidAngle;
}

FrameLights::FrameLights(const Scene& scene, const SceneState& state, const Accel& accel,
                         std::shared_ptr<const Environment> environment, LightPick rule,
                         PairCache* pairs, EmitterSampling sampling)
    : rule_(rule), sampling_(sampling), env_(std::move(environment)), scene_(&scene) {
  for (const PunctualLight& l : scene.lights) {
    const M44f& m = state.world[size_t(l.node)];
    WorldLight w;
    w.type = l.type;
    w.position = m.translation();
    w.direction = normalize_or(transform_dir(m, V3f(0, 0, -1)), V3f(0, 0, -1));
    w.intensity = l.intensity;
    w.cos_inner = l.cos_inner;
    w.cos_outer = l.cos_outer;
    punctual_.push_back(w);
  }
  first_.assign(scene.instances.size(), -1);
  double total = 0;
  std::vector<double> power;
  std::vector<LightBounds> bounds;
  std::vector<PairCandidate> pairing;  // Facing
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const Mesh& mesh = scene.meshes[size_t(scene.instances[i].mesh)];
    const Material& mat = scene.materials[size_t(mesh.material)];
    if (!mat.is_emissive()) continue;
    first_[i] = int(emitters_.size());
    const std::vector<V3f>& v = accel.vertices(int(i));
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
      Emitter e;
      e.p0 = v[mesh.indices[3 * t]];
      e.e1 = v[mesh.indices[3 * t + 1]] - e.p0;
      e.e2 = v[mesh.indices[3 * t + 2]] - e.p0;
      V3f c = accel.winding(int(i)) * e.e1.cross(e.e2);
      e.area = 0.5f * c.length();
      e.n = normalize_or(c, V3f(0, 0, 1));
      e.centre = e.p0 + (e.e1 + e.e2) / 3.f;
      float reach2 = std::max({(e.p0 - e.centre).length2(), (e.p0 + e.e1 - e.centre).length2(),
                               (e.p0 + e.e2 - e.centre).length2()});
      e.solid_angle_gate2 = 9.f * reach2;
      e.radiance = mat.emission;
      e.two_sided = mat.double_sided;
      if (mat.mask) {
        e.mask = &mesh;
        e.triangle = uint32_t(t);
      }
      if (!mesh.emission_mean.empty()) {
        e.texture = mat.emissive;
        e.factor = mat.emission;
        e.radiance = mul(mat.emission, mesh.emission_mean[t]);
        const std::vector<V2f>& uv = mat.emissive.texcoord == 1 ? mesh.uvs1 : mesh.uvs;
        if (!uv.empty()) {
          e.uv0 = uv[mesh.indices[3 * t]];
          e.uv1 = uv[mesh.indices[3 * t + 1]];
          e.uv2 = uv[mesh.indices[3 * t + 2]];
        }
      }
      emitters_.push_back(e);
      double p = double(e.area) * luminance(e.radiance) * (e.two_sided ? 2 : 1);
      power.push_back(std::max(p, 0.0));
      total += power.back();
      if (rule_ == LightPick::Facing) {
        // The normal in the mesh's own space: the pairs stay as the mesh moves.
        const V3f& a = mesh.positions[mesh.indices[3 * t]];
        V3f on = (mesh.positions[mesh.indices[3 * t + 1]] - a)
                     .cross(mesh.positions[mesh.indices[3 * t + 2]] - a);
        pairing.push_back({normalize_or(on, V3f(0, 0, 1)), int(i), !e.two_sided && p > 0});
      }
      if (rule_ == LightPick::Tree) {
        LightBounds b;
        b.box.extendBy(e.p0);
        b.box.extendBy(e.p0 + e.e1);
        b.box.extendBy(e.p0 + e.e2);
        b.w = e.n;
        b.phi = float(power.back());
        b.cos_o = 1.f;  // one normal
        b.cos_e = 0.f;  // emits over the hemisphere about it
        b.two_sided = e.two_sided;
        bounds.push_back(b);
      }
    }
  }
  if (rule_ == LightPick::Tree) {
    tree_ = LightBvh(bounds);
    return;
  }
  cdf_.resize(power.size());
  double acc = 0;
  for (size_t i = 0; i < power.size(); ++i) {
    acc += total > 0 ? power[i] / total : 1.0 / double(power.size());
    cdf_[i] = float(acc);
  }
  if (!cdf_.empty()) cdf_.back() = 1.f;
  guide_ = CdfGuide(cdf_);
  if (rule_ == LightPick::Facing)
    partner_ = pairs ? pairs->partners(pairing) : facing_partners(pairing);
}

int FrameLights::pick(float u, const V3f& p, const V3f& ng, float& pmf_out, float* rescaled) const {
  if (rule_ == LightPick::Tree) return tree_.pick(u, p, ng, pmf_out, rescaled);
  if (cdf_.empty()) {
    pmf_out = 0;
    return -1;
  }
  size_t i = std::min(guide_.upper_bound(cdf_, u), cdf_.size() - 1);
  float drawn = slot(i);
  if (rescaled) {
    float lo = i ? cdf_[i - 1] : 0.f;
    *rescaled = drawn > 0.f ? std::clamp((u - lo) / drawn, 0.f, 0x1.fffffep-1f) : 0.f;
  }
  if (rule_ == LightPick::Facing) {
    size_t t = redirects(i, p) ? size_t(partner_[i]) : i;
    pmf_out = facing_pmf(t, p);
    return int(t);
  }
  pmf_out = drawn;
  return int(i);
}

float FrameLights::pmf(int e, const V3f& p, const V3f& ng) const {
  if (rule_ == LightPick::Tree) return tree_.pmf(e, p, ng);
  size_t i = size_t(e);
  if (i >= cdf_.size()) return 0.f;
  return rule_ == LightPick::Facing ? facing_pmf(i, p) : slot(i);
}

Color FrameLights::radiance(const Emitter& e, const V2f& b) const {
  // A light point in a cut-out: nothing there (BSDF rays pass through it too).
  if (e.mask && scene_->alpha(*e.mask, e.triangle, b.x, b.y) <
                    scene_->materials[size_t(e.mask->material)].alpha_cutoff)
    return Color(0);
  if (!e.texture.valid()) return e.radiance;
  V2f uv = e.texture.apply((1.f - b.x - b.y) * e.uv0 + b.x * e.uv1 + b.y * e.uv2);
  return mul(e.factor, scene_->textures.lookup(e.texture.id, uv.x, uv.y));
}

}  // namespace trc
