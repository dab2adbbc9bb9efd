#include "renderer/render/environment.h"

#include <filesystem>
#include <sstream>

#include "renderer/core/error.h"
#include "renderer/core/log.h"
#include "renderer/core/warp.h"
#include "renderer/film/image_io.h"
#include "renderer/scene/scene.h"

namespace trc {

namespace {
std::string short_number(float v) {
  std::ostringstream o;
  o << v;
  return o.str();
}
}  // namespace

void add_environment_settings(SettingsRegistry& reg) {
  using T = SettingType;
  reg.add({"/environment/kind",
           T::String,
           "auto",
           "light from rays that leave the scene: 'auto' (the map when /environment/file is set, "
           "else a uniform sky when the scene has no light of its own, else none), 'none', "
           "'uniform' (a sky of radiance /environment/intensity), 'map' (/environment/file)",
           -INFINITY,
           INFINITY,
           {"auto", "none", "uniform", "map"}});
  reg.add({"/environment/file", T::String, "",
           "equirectangular (latitude-longitude) linear RGB map, EXR or HDR, relative to the "
           "settings file's folder: top row straight up (+Y), the image's centre toward -Z"});
  reg.add({"/environment/intensity", T::Number, 1,
           "the uniform sky's radiance (W/(m^2 sr)), or the map's multiplier", 0, 1e6});
  reg.add({"/environment/rotation", T::Number, 0,
           "turns the map about +Y by this many degrees (counter-clockwise seen from above)", -360,
           360});
  reg.add({"/environment/visible", T::Bool, true,
           "camera rays that leave the scene show the environment (false: black background; the "
           "light it casts is unchanged)"});
}

EnvironmentParams environment_params(const Settings& s) {
  EnvironmentParams p;
  p.kind = s.get_string("/environment/kind");
  std::string f = s.get_string("/environment/file");
  if (!f.empty()) {
    std::filesystem::path fp(f);
    p.file = fp.is_absolute() ? f : (std::filesystem::path(s.directory()) / fp).string();
  }
  p.intensity = float(s.get_number("/environment/intensity"));
  p.rotation_deg = float(s.get_number("/environment/rotation"));
  p.visible = s.get_bool("/environment/visible");
  p.settings_file = s.file();
  if (p.kind == "map" && p.file.empty())
    throw InputError(s.file(), "/environment/file", "kind 'map' needs a file");
  if (p.kind != "auto" && p.kind != "map" && !p.file.empty())
    throw InputError(s.file(), "/environment/file",
                     "set, but /environment/kind is '" + p.kind + "' (use 'map' or 'auto')");
  return p;
}

std::shared_ptr<const Environment> Environment::uniform(float L, bool visible) {
  auto e = std::make_shared<Environment>();
  e->uniform_ = Color(L);
  e->mean_ = L;
  e->visible_ = visible;
  return e;
}

std::shared_ptr<const Environment> Environment::map(std::vector<Color> texels, int w, int h,
                                                    float intensity, float rotation_deg,
                                                    bool visible, const std::string& origin) {
  auto e = std::make_shared<Environment>();
  if (w < 1 || h < 1 || texels.size() != size_t(w) * size_t(h))
    throw InputError(origin, "", "environment map has no texels");
  std::vector<float> f(texels.size());
  double sum = 0, weight = 0;
  for (int y = 0; y < h; ++y) {
    float sin_t = std::sin(kPi * (float(y) + 0.5f) / float(h));
    for (int x = 0; x < w; ++x) {
      size_t i = size_t(y) * size_t(w) + size_t(x);
      Color& c = texels[i];
      if (!std::isfinite(c.x + c.y + c.z) || c.x < 0 || c.y < 0 || c.z < 0)
        throw InputError(origin, "",
                         "texel (" + std::to_string(x) + ", " + std::to_string(y) +
                             ") is negative or not finite");
      c *= intensity;
      // The channels' mean, not luminance: a texel that emits in any channel is sampled.
      f[i] = (c.x + c.y + c.z) / 3.f * sin_t;
      sum += double(luminance(c)) * sin_t;
      weight += sin_t;
    }
  }
  if (!(sum < 1e30)) throw InputError(origin, "", "environment map too bright (sums overflow)");
  e->texels_ = std::move(texels);
  e->w_ = w;
  e->h_ = h;
  float r = rotation_deg * kPi / 180.f;
  e->cos_r_ = std::cos(r);
  e->sin_r_ = std::sin(r);
  e->dist_ = Distribution2D(f, w, h);
  e->mean_ = float(sum / weight);
  e->visible_ = visible;
  return e;
}

std::shared_ptr<const Environment> Environment::make(const EnvironmentParams& p,
                                                     const Scene& scene) {
  std::string kind = p.kind;
  if (kind == "auto") kind = !p.file.empty() ? "map" : scene.has_light() ? "none" : "uniform";
  if (kind == "none") {
    if (!scene.has_light())
      log::warn_once("environment:dark", scene.file +
                                             ": the scene has no light and /environment/kind is "
                                             "'none': every frame is black");
    return nullptr;
  }
  if (kind == "uniform") {
    if (p.kind == "auto")
      log::warn_once("environment:default",
                     scene.file +
                         ": no light in the scene (no KHR_lights_punctual light, no "
                         "emissive material): lit by a uniform sky of radiance " +
                         short_number(p.intensity) + " (/environment)");
    return uniform(p.intensity, p.visible);
  }
  ImageData img = read_image(p.file);
  // Sizes this renderer affords: 2^27 texels (about 2.7 GB with the sampling tables).
  if (uint64_t(img.width) * uint64_t(img.height) > (uint64_t(1) << 27))
    throw InputError(p.file, "",
                     "environment map of " + std::to_string(img.width) + "x" +
                         std::to_string(img.height) + " texels is larger than trc uses (2^27)");
  int r = img.channel("R"), g = img.channel("G"), b = img.channel("B");
  if (r < 0 || g < 0 || b < 0) {
    if (img.channels.size() == 1 || img.channels.size() == 3 || img.channels.size() == 4) {
      r = 0;
      g = img.channels.size() == 1 ? 0 : 1;
      b = img.channels.size() == 1 ? 0 : 2;
    } else {
      throw InputError(p.file, "", "environment map needs R, G and B channels (or one channel)");
    }
  }
  std::vector<Color> texels(size_t(img.width) * size_t(img.height));
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      texels[size_t(y) * size_t(img.width) + size_t(x)] =
          Color(img.at(x, y, r), img.at(x, y, g), img.at(x, y, b));
  return map(std::move(texels), img.width, img.height, p.intensity, p.rotation_deg, p.visible,
             p.file);
}

V2f Environment::to_uv(const V3f& wi) const {
  // Turned by -rotation about +Y.
  V3f d(cos_r_ * wi.x - sin_r_ * wi.z, wi.y, sin_r_ * wi.x + cos_r_ * wi.z);
  float phi = std::atan2(d.x, -d.z);
  float theta = std::acos(std::clamp(d.y, -1.f, 1.f));
  return V2f(0.5f + phi * (0.5f * kInvPi), theta * kInvPi);
}

V3f Environment::from_uv(float u, float v) const {
  float phi = 2.f * kPi * (u - 0.5f), theta = kPi * v;
  float st = std::sin(theta);
  V3f d(st * std::sin(phi), std::cos(theta), -st * std::cos(phi));
  // Turned back by +rotation.
  return V3f(cos_r_ * d.x + sin_r_ * d.z, d.y, -sin_r_ * d.x + cos_r_ * d.z);
}

Color Environment::radiance(const V3f& wi) const {
  if (texels_.empty()) return uniform_;
  V2f uv = to_uv(wi);
  int x = std::clamp(int(uv.x * float(w_)), 0, w_ - 1);
  int y = std::clamp(int(uv.y * float(h_)), 0, h_ - 1);
  return texels_[size_t(y) * size_t(w_) + size_t(x)];
}

EnvironmentSample Environment::sample(const V3f& n, float u1, float u2) const {
  EnvironmentSample s;
  if (texels_.empty()) {
    V3f local = warp::cosine_hemisphere(u1, u2);
    s.wi = Frame(n).to_world(local);
    s.pdf = warp::cosine_hemisphere_pdf(local.z);
    s.L = uniform_;
    return s;
  }
  float u, v, pdf_uv;
  dist_.sample(u1, u2, u, v, pdf_uv);
  float sin_t = std::sin(kPi * v);
  if (!(sin_t > 0.f) || !(pdf_uv > 0.f)) return s;
  s.wi = from_uv(u, v);
  s.pdf = pdf_uv / (2.f * kPi * kPi * sin_t);
  s.L = radiance(s.wi);
  return s;
}

float Environment::pdf(const V3f& n, const V3f& wi) const {
  if (texels_.empty()) return warp::cosine_hemisphere_pdf(wi.dot(n));
  V2f uv = to_uv(wi);
  float sin_t = std::sin(kPi * uv.y);
  if (!(sin_t > 0.f)) return 0.f;
  return dist_.pdf(uv.x, uv.y) / (2.f * kPi * kPi * sin_t);
}

}  // namespace trc
