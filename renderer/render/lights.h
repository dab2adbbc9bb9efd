// The lights of one frame in world space: punctual lights placed by their
// nodes, every emissive triangle with a power-proportional pick table, and
// the environment (static: shared by every frame).
#pragma once

#include <memory>
#include <vector>

#include "renderer/accel/accel.h"
#include "renderer/core/distribution.h"
#include "renderer/render/emitter_pairs.h"
#include "renderer/render/environment.h"
#include "renderer/render/light_bvh.h"
#include "renderer/scene/scene.h"

namespace trc {

struct WorldLight {
  LightType type;
  V3f position;   // point, spot
  V3f direction;  // spot, directional: where the light travels (node's -Z)
  Color intensity;
  float cos_inner, cos_outer;
};

struct Emitter {  // one emissive triangle
  V3f p0, e1, e2;
  V3f n;  // unit front normal
  float area;
  V3f centre;  // the vertices' mean
  // Direct light samples the triangle by solid angle only from points
  // closer to centre than this, squared: three reaches (the farthest
  // vertex's distance from centre), i.e. two beyond its bounding sphere.
  float solid_angle_gate2;
  Color
      radiance;  // its mean radiance (with an emissive texture: the factor times the texels' mean)
  bool two_sided;
  TextureRef texture;          // the emissive texture (none: radiance is uniform)
  Color factor{0};             // with a texture: radiance at a point = factor x texel
  V2f uv0{0}, uv1{0}, uv2{0};  // the triangle's texture coordinates (the texture's set)
  const Mesh* mask = nullptr;  // alphaMode MASK: its mesh (cut-outs emit nothing)
  uint32_t triangle = 0;
};

// How an emitter is picked for a shading point (/lights/pick): by power
// alone (the same pick at every point), by power with a one-sided
// emitter's back-facing picks given to its partner (emitter_pairs.h), or by
// a tree of light bounds (near and facing emitters first).
enum class LightPick { Power, Facing, Tree };
// The rule named by /lights/pick ("power", "facing" or "tree"; the settings check the name).
LightPick light_pick(const std::string& name);

// How direct light places its point on the picked emitter (/lights/sampling):
// uniformly in the solid angle the triangle subtends at the shading point
// (no 1/r^2 or emitter-cosine spikes near a big lamp; a small or far
// triangle falls back to its area, spherical_triangle.h), or uniformly over
// its area (for comparison).
enum class EmitterSampling { SolidAngle, Area };
// The rule named by /lights/sampling ("solid_angle" or "area").
EmitterSampling emitter_sampling(const std::string& name);

class FrameLights {
 public:
  FrameLights() = default;
  FrameLights(const Scene& scene, const SceneState& state, const Accel& accel,
              std::shared_ptr<const Environment> environment = nullptr,
              LightPick rule = LightPick::Facing, PairCache* pairs = nullptr,
              EmitterSampling sampling = EmitterSampling::SolidAngle);

  const std::vector<WorldLight>& punctual() const { return punctual_; }
  const std::vector<Emitter>& emitters() const { return emitters_; }
  // Picks an emitter for shading point p (geometric normal ng), by the
  // rule: -1 when none can light p. With `rescaled`, u's position within
  // the drawn slot, in [0, 1): a fresh uniform number that keeps u's
  // stratification (with `facing`, the slot drawn before any redirect: the
  // emitter returned is a function of it and p, so the number stays uniform
  // given the emitter).
  int pick(float u, const V3f& p, const V3f& ng, float& pmf, float* rescaled = nullptr) const;
  // The probability that pick() at (p, ng) returns `emitter` (the same float).
  float pmf(int emitter, const V3f& p, const V3f& ng) const;
  // Emitted radiance of emitter e at barycentrics (b1, b2).
  Color radiance(const Emitter& e, const V2f& b) const;
  EmitterSampling sampling() const { return sampling_; }
  const Environment* environment() const { return env_.get(); }
  // The share of direct_light()'s one light sample that goes to the
  // environment (the rest picks an emitter): 0 without one (or `with_env`
  // false), 1 without emitters, else half. Half, not by power: a sky's power
  // depends on how much of it the scene lets in, which is not known here.
  float environment_fraction(bool with_env = true) const {
    if (!env_ || !with_env) return 0.f;
    return emitters_.empty() ? 1.f : 0.5f;
  }
  // Emitter index of triangle `prim` of `instance`, or -1.
  int emitter_of(int instance, int prim) const {
    int f = first_[size_t(instance)];
    return f < 0 ? -1 : f + prim;
  }

 private:
  std::vector<WorldLight> punctual_;
  std::vector<Emitter> emitters_;
  LightPick rule_ = LightPick::Facing;
  EmitterSampling sampling_ = EmitterSampling::SolidAngle;
  LightBvh tree_;             // LightPick::Tree
  std::vector<float> cdf_;    // Power and Facing: normalized, cdf_.back() == 1
  std::vector<int> partner_;  // Facing: facing_partners(), per emitter (-1: none)
  CdfGuide guide_;            // pick()'s search over cdf_
  std::vector<int> first_;    // per instance
  std::shared_ptr<const Environment> env_;
  const Scene* scene_ = nullptr;  // it outlives its frames

  float slot(size_t i) const { return cdf_[i] - (i ? cdf_[i - 1] : 0.f); }
  // Facing: whether a draw of emitter i at p goes to its partner (p sees i's back).
  bool redirects(size_t i, const V3f& p) const {
    const Emitter& e = emitters_[i];
    return partner_[i] >= 0 && (p - e.p0).dot(e.n) <= 0.f;
  }
  // Facing: the probability of returning i at p: its own draws that stay,
  // and its partner's that come to it.
  float facing_pmf(size_t i, const V3f& p) const {
    int m = partner_[i];
    return (redirects(i, p) ? 0.f : slot(i)) +
           (m >= 0 && redirects(size_t(m), p) ? slot(size_t(m)) : 0.f);
  }
};

// Spot attenuation as glTF's KHR_lights_punctual recommends (smooth, squared).
inline float spot_falloff(float cos_angle, float cos_inner, float cos_outer) {
  float t = (cos_angle - cos_outer) / std::max(1e-4f, cos_inner - cos_outer);
  t = std::clamp(t, 0.f, 1.f);
  return t * t;
}

}  // namespace trc
