// Lambert + normalized Phong at one shading point, in world space.
//   f(wo, wi) = kd / pi + ks (e + 2) / (2 pi) max(0, cos alpha)^e,   alpha = angle(wi, mirror(wo))
// Sampling picks a lobe by albedo luminance; pdf is the mixture's.
#pragma once

#include <cmath>

#include "renderer/core/math.h"
#include "renderer/core/warp.h"

namespace trc {

struct BsdfSample {
  V3f wi;
  Color f{0, 0, 0};
  float pdf = 0;
};

class Bsdf {
 public:
  Bsdf(const Color& kd, const Color& ks, float exponent, const V3f& shading_normal)
      : kd_(kd), ks_(ks), e_(exponent), frame_(shading_normal) {
    float ld = luminance(kd), ls = trc::is_black(ks) ? 0.f : luminance(ks);
    p_glossy_ = ld + ls > 0.f ? ls / (ld + ls) : 0.f;
  }

  const V3f& normal() const { return frame_.n; }
  const Color& kd() const { return kd_; }
  const Color& ks() const { return ks_; }
  float exponent() const { return e_; }
  bool is_black() const { return trc::is_black(kd_) && trc::is_black(ks_); }

  Color eval(const V3f& wo, const V3f& wi) const {
    float ci = wi.dot(frame_.n), co = wo.dot(frame_.n);
    if (ci <= 0.f || co <= 0.f) return Color(0, 0, 0);
    Color f = kd_ * kInvPi;
    if (p_glossy_ > 0.f) {
      float ca = wi.dot(reflect(wo, frame_.n));
      if (ca > 0.f) f += ks_ * ((e_ + 2.f) * 0.5f * kInvPi * std::pow(ca, e_));
    }
    return f;
  }

  float pdf(const V3f& wo, const V3f& wi) const {
    float ci = wi.dot(frame_.n), co = wo.dot(frame_.n);
    if (ci <= 0.f || co <= 0.f) return 0.f;
    float p = (1.f - p_glossy_) * warp::cosine_hemisphere_pdf(ci);
    if (p_glossy_ > 0.f) p += p_glossy_ * warp::phong_lobe_pdf(e_, wi.dot(reflect(wo, frame_.n)));
    return p;
  }

  // u0 picks the lobe, (u1, u2) the direction. pdf = 0 means no valid sample.
  BsdfSample sample(const V3f& wo, float u0, float u1, float u2) const {
    BsdfSample s;
    if (wo.dot(frame_.n) <= 0.f || is_black()) return s;
    if (u0 < p_glossy_) {
      Frame lobe(reflect(wo, frame_.n));
      s.wi = lobe.to_world(warp::phong_lobe(e_, u1, u2));
    } else {
      s.wi = frame_.to_world(warp::cosine_hemisphere(u1, u2));
    }
    s.pdf = pdf(wo, s.wi);
    if (s.pdf > 0.f) s.f = eval(wo, s.wi);
    return s;
  }

 private:
  Color kd_, ks_;
  float e_;
  Frame frame_;
  float p_glossy_;
};

}  // namespace trc
