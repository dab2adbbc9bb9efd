// Materials as the renderer models them: Lambert diffuse plus energy-
// normalized Phong glossy, and emission (radiance, W/(m^2 sr)).
//
// Mapping from glTF's metallic-roughness (documented in README, "Materials"):
//   exponent e = min(2 / r^4 - 2, 1e5)  (r = roughnessFactor; Beckmann-Phong with alpha = r^2)
//   F0 = lerp(f0, baseColor, metallic);  ks = F0;  kd = (1 - F0) * baseColor * (1 - metallic)
//   f0 = min(((ior - 1) / (ior + 1))^2 specularColorFactor, 1) specularFactor: 0.04 by default
//   (KHR_materials_ior, KHR_materials_specular; specular 0: no glossy lobe, kd = baseColor)
//   e < 1 (r > ~0.84): the lobe is too wide to be glossy; it is folded into kd (kd += ks, ks = 0).
// extras.trc.{kd, ks, exponent} on a glTF material override each value.
#pragma once

#include <string>

#include "renderer/core/math.h"

namespace trc {

// A material's use of a texture: which image, which TEXCOORD set, and
// KHR_texture_transform's affine map (offset, rotation, scale):
//   u' = a u + b v + ox,  v' = c u + d v + oy
struct TextureRef {
  int id = -1;       // index into the TextureSet, -1 for none
  int texcoord = 0;  // TEXCOORD_0 or TEXCOORD_1
  float a = 1, b = 0, c = 0, d = 1, ox = 0, oy = 0;
  bool valid() const { return id >= 0; }
  V2f apply(const V2f& uv) const { return V2f(a * uv.x + b * uv.y + ox, c * uv.x + d * uv.y + oy); }
};

struct Material {
  std::string name;
  Color kd{0.8f, 0.8f, 0.8f};     // diffuse albedo; multiplied by the base color texture
  Color ks{0, 0, 0};              // glossy albedo
  float exponent = 0;             // Phong exponent of the glossy lobe
  Color emission{0, 0, 0};        // emitted radiance
  bool double_sided = false;      // emission from both sides (reflection is always two-sided)
  TextureRef base_color;          // sRGB
  TextureRef emissive;            // multiplies emission (an emitter's power: its texels' mean)
  TextureRef metallic_roughness;  // linear: G scales roughness, B metallic (per hit)
  TextureRef normal;              // linear, tangent space
  float normal_scale = 1;
  bool kd_from_base_color = true;  // texture modulates kd (false when extras override kd)
  // The metallic-roughness inputs, for lobes evaluated per hit (a
  // metallicRoughnessTexture); `pbr` false when extras set kd, ks or the exponent.
  bool pbr = true;
  Color base_factor{1, 1, 1};
  float metallic = 1, roughness = 1;
  Color dielectric_f0{0.04f, 0.04f, 0.04f};
  // Its parts (KHR_materials_ior and _specular), for an F0 per hit where the
  // specular textures vary it: ((ior - 1) / (ior + 1))^2, the color and the factor.
  float ior_f0 = 0.04f;
  Color specular_color_factor{1, 1, 1};
  float specular_factor = 1;
  TextureRef specular;        // linear: A scales specular_factor
  TextureRef specular_color;  // sRGB: RGB scales specular_color_factor
  // alphaMode MASK: a cut-out where base alpha (factor x texture x COLOR_0) < cutoff.
  bool mask = false;
  float alpha = 1, alpha_cutoff = 0.5f;

  bool is_emissive() const { return !is_black(emission); }
  bool is_glossy() const { return !is_black(ks) && exponent >= 1.f; }
};

// Roughness 0 (a mirror) would be e = inf; 1e5 is a lobe about 0.2 degrees
// wide, a mirror to the eye, whose cos^e still has float resolution (at 2e12
// every sample off the exact mirror direction was 0 / 0, and dropped).
constexpr float kMaxPhongExponent = 1e5f;

inline float phong_exponent_from_roughness(float roughness) {
  float r = std::max(roughness, 1e-3f);
  return std::min(2.f / (r * r * r * r) - 2.f, kMaxPhongExponent);
}

// The lobes of glTF's metallic-roughness (the mapping above), at the loader
// and per hit where a texture varies them.
struct Lobes {
  Color kd, ks;
  float exponent;
};
// The dielectric F0 (KHR_materials_specular): min(ior_f0 x color, 1) x factor.
inline Color specular_f0(float ior_f0, const Color& color, float factor) {
  Color c = color * ior_f0;
  return Color(std::min(c.x, 1.f), std::min(c.y, 1.f), std::min(c.z, 1.f)) * factor;
}

// Whether the lobes vary over the surface (evaluated per hit).
inline bool lobes_per_hit(const Material& m) {
  return m.pbr && (m.metallic_roughness.valid() || m.specular.valid() || m.specular_color.valid());
}

inline Lobes pbr_lobes(const Color& base, float metallic, float roughness,
                       const Color& dielectric) {
  Color f0 = dielectric * (1 - metallic) + base * metallic;
  Lobes l{mul(Color(1) - f0, base) * (1 - metallic), f0, phong_exponent_from_roughness(roughness)};
  if (l.exponent < 1.f) {
    l.kd += l.ks;
    l.ks = Color(0);
    l.exponent = 0;
  }
  return l;
}

}  // namespace trc
