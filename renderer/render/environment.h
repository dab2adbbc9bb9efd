// Light from infinitely far away: a uniform sky, or an equirectangular HDR
// map (EXR or HDR through OIIO), for rays that leave the scene.
//
// Directions are world directions (glTF: +Y up). A map is latitude-longitude:
// row 0 is straight up (+Y), the bottom row straight down; the image's
// horizontal centre looks along -Z and its right quarter along +X
//   u = 1/2 + atan2(x, -z) / (2 pi),  v = acos(y) / pi
// after turning the direction by -rotation about +Y (so /environment/rotation
// turns the sky by that many degrees, counter-clockwise seen from above).
// Texels are looked up nearest (the sampling density is then proportional to
// the radiance within each texel: no mismatch between the two).
//
// Sampling (for direct light with MIS): a map by its texels' mean radiance
// times sin(theta) (pbrt's Distribution2D); the uniform sky by the cosine
// around the surface's normal (half the sphere is below every surface).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/core/distribution.h"
#include "renderer/core/math.h"
#include "renderer/render/settings.h"

namespace trc {

class Scene;

// Declares /environment/* (documented there).
void add_environment_settings(SettingsRegistry& reg);

struct EnvironmentParams {
  std::string kind = "auto";  // auto, none, uniform, map
  std::string file;           // resolved against the settings file's folder
  float intensity = 1;
  float rotation_deg = 0;
  bool visible = true;
  std::string settings_file;  // for messages
};
EnvironmentParams environment_params(const Settings& s);

struct EnvironmentSample {
  V3f wi;
  Color L{0};
  float pdf = 0;  // solid angle
};

class Environment {
 public:
  // A uniform sky of radiance `L`.
  static std::shared_ptr<const Environment> uniform(float L, bool visible);
  // An equirectangular map of w x h linear RGB texels (row-major, top row
  // first) times `intensity`; InputError naming `origin` on a non-finite or
  // negative texel.
  static std::shared_ptr<const Environment> map(std::vector<Color> texels, int w, int h,
                                                float intensity, float rotation_deg, bool visible,
                                                const std::string& origin);
  // What the settings ask for with this scene (nullptr: no environment);
  // `auto` gives the uniform sky to a scene with no light of its own.
  static std::shared_ptr<const Environment> make(const EnvironmentParams& p, const Scene& scene);

  Color radiance(const V3f& wi) const;
  // A direction toward the sky from a surface with unit normal n.
  EnvironmentSample sample(const V3f& n, float u1, float u2) const;
  float pdf(const V3f& n, const V3f& wi) const;
  bool visible() const { return visible_; }  // camera rays that escape see it
  bool is_uniform() const { return texels_.empty(); }
  // Mean radiance over the sphere (luminance), for choosing between it and the emitters.
  float mean_luminance() const { return mean_; }
  size_t bytes() const { return texels_.size() * (sizeof(Color) + 2 * sizeof(float)); }

  // The map's (u, v) of a world direction, and back (exposed for tests).
  V2f to_uv(const V3f& wi) const;
  V3f from_uv(float u, float v) const;

 private:
  Color uniform_{0};
  std::vector<Color> texels_;
  int w_ = 0, h_ = 0;
  float cos_r_ = 1, sin_r_ = 0;  // the rotation about +Y
  Distribution2D dist_;
  float mean_ = 0;
  bool visible_ = true;
};

}  // namespace trc
