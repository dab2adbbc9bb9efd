#include "renderer/render/frame_change.h"

#include <Imath/ImathBox.h>

namespace trc {
namespace {
BoundingSphere sphere_of(const Imath::Box3f& b) {
  if (b.isEmpty()) return {V3f(0), 0.f};
  return {(b.min + b.max) * 0.5f, 0.5f * (b.max - b.min).length()};
}
float segment_distance2(const V3f& q, const V3f& a, const V3f& b) {
  V3f ab = b - a, aq = q - a;
  float len2 = ab.dot(ab);
  float s = len2 > 0.f ? std::clamp(aq.dot(ab) / len2, 0.f, 1.f) : 0.f;
  V3f e = aq - ab * s;
  return e.dot(e);
}
// Lowest clearance between the sphere (q, r) and the cone of segments from x
// to the ball (c, rl): min over s in [0, 1] of |q - (x + s (c - x))| - s rl - r.
// Convex in s, so its minimum on the line, clamped to [0, 1], is the minimum.
float cone_clearance(const V3f& q, float r, const V3f& x, const V3f& c, float rl) {
  V3f d = c - x;
  float L = d.length();
  if (!(L > 0.f)) return (q - x).length() - rl - r;
  V3f u = d / L;
  float along = (q - x).dot(u);              // q's projection, as a distance from x
  float a = ((q - x) - u * along).length();  // and its distance from the axis
  float s0 = along / L;
  float s = rl < L ? s0 + a * rl / (L * std::sqrt(L * L - rl * rl)) : 1.f;
  s = std::clamp(s, 0.f, 1.f);
  return (q - (x + d * s)).length() - s * rl - r;
}
}  // namespace

FrameSnapshot snapshot(const FrameContext& ctx) {
  FrameSnapshot s;
  s.frame = ctx.frame;
  s.state = ctx.state;
  s.lights = ctx.lights;
  const Scene& scene = *ctx.scene;
  s.animated.assign(scene.instances.size(), BoundingSphere{V3f(0), -1.f});
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    if (!scene.instance_animated(i)) continue;
    Imath::Box3f b;
    const Mesh& mesh = scene.meshes[size_t(scene.instances[i].mesh)];
    const std::vector<V3f>& v = ctx.accel->vertices(int(i));
    for (uint32_t k : mesh.indices) b.extendBy(v[k]);
    // Centred on the box, but as wide as the farthest vertex (tighter than the
    // box's half diagonal for anything turned).
    BoundingSphere bs{b.isEmpty() ? V3f(0) : (b.min + b.max) * 0.5f, 0.f};
    for (uint32_t k : mesh.indices) bs.r = std::max(bs.r, (v[k] - bs.c).length());
    s.animated[i] = bs;
  }
  return s;
}

bool same_lights(const FrameLights& a, const FrameLights& b) {
  if (a.punctual().size() != b.punctual().size() || a.emitters().size() != b.emitters().size())
    return false;
  for (size_t i = 0; i < a.punctual().size(); ++i) {
    const WorldLight &x = a.punctual()[i], &y = b.punctual()[i];
    if (x.type != y.type || x.position != y.position || x.direction != y.direction ||
        x.intensity != y.intensity || x.cos_inner != y.cos_inner || x.cos_outer != y.cos_outer)
      return false;
  }
  if (a.environment() != b.environment()) return false;
  for (size_t i = 0; i < a.emitters().size(); ++i) {
    const Emitter &x = a.emitters()[i], &y = b.emitters()[i];
    if (x.p0 != y.p0 || x.e1 != y.e1 || x.e2 != y.e2 || x.radiance != y.radiance ||
        x.two_sided != y.two_sided)
      return false;
  }
  return true;
}

FrameChange frame_change(const FrameSnapshot& before, const FrameSnapshot& after,
                         const Scene& scene, bool any_frames) {
  FrameChange c;
  // (A default snapshot, frame -1, is no frame: its instances are not there.)
  bool frames_ok = any_frames ? before.frame >= 0 && after.frame > before.frame
                              : before.frame + 1 == after.frame;
  std::vector<BoundingSphere> movers;
  std::vector<char> moved;
  if (!frames_ok || !movers_between(before, after, scene, movers, &moved)) return c;
  // The sky's shadow rays have no end point either: any mover may cross them.
  if (after.lights.environment()) return c;
  Imath::Box3f lb;
  for (const WorldLight& l : after.lights.punctual()) {
    if (l.type == LightType::Directional) return c;  // its shadow rays have no end point
    lb.extendBy(l.position);
    c.punctual.push_back(l.position);
  }
  for (const Emitter& e : after.lights.emitters()) {
    lb.extendBy(e.p0);
    lb.extendBy(e.p0 + e.e1);
    lb.extendBy(e.p0 + e.e2);
  }
  c.lights = sphere_of(lb);
  c.moved = std::move(moved);
  c.set_movers(std::move(movers));
  c.usable = true;
  return c;
}

bool movers_between(const FrameSnapshot& before, const FrameSnapshot& after, const Scene& scene,
                    std::vector<BoundingSphere>& movers, std::vector<char>* moved) {
  movers.clear();
  if (before.animated.size() != scene.instances.size() ||
      after.animated.size() != scene.instances.size() || !same_lights(before.lights, after.lights))
    return false;
  if (moved) moved->assign(scene.instances.size(), 0);
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    if (before.animated[i].r < 0.f) continue;
    size_t node = size_t(scene.instances[i].node);
    if (before.state.world[node] == after.state.world[node] && !scene.instances[i].deformed)
      continue;
    if (moved) (*moved)[i] = 1;
    // One sphere around both (they nearly coincide for a frame's motion).
    const BoundingSphere &a = before.animated[i], &b = after.animated[i];
    float d = (b.c - a.c).length();
    if (d + b.r <= a.r)
      movers.push_back(a);
    else if (d + a.r <= b.r)
      movers.push_back(b);
    else {
      float r = 0.5f * (d + a.r + b.r);
      movers.push_back({a.c + (b.c - a.c) * ((r - a.r) / d), r});
    }
  }
  return true;
}

void FrameChange::set_movers(std::vector<BoundingSphere> m) {
  movers = std::move(m);
  // At least the margins of the exact tests below.
  float r = 0;
  for (const BoundingSphere& s : movers) r = std::max(r, s.r);
  mover_tree = SphereBvh(movers, 1e-3f * (r + lights.r) + 2e-4f);
}

bool mover_near_cone(const BoundingSphere& m, const V3f& x, const BoundingSphere& lights) {
  float margin = 1e-3f * (m.r + lights.r) + 1e-4f;  // for ray offsets and rounding in the bounds
  return cone_clearance(m.c, m.r, x, lights.c, lights.r) <= margin;
}

bool mover_near_segments(const BoundingSphere& m, const V3f& x, const V3f& emitter_point,
                         const std::vector<V3f>& punctual) {
  bool has_emitter = std::isfinite(emitter_point.x + emitter_point.y + emitter_point.z);
  float reach = m.r * 1.001f + 1e-4f;  // a margin for ray offsets and rounding
  if (has_emitter && segment_distance2(m.c, x, emitter_point) <= reach * reach) return true;
  for (const V3f& l : punctual)
    if (segment_distance2(m.c, x, l) <= reach * reach) return true;
  return false;
}

// The query's boxes are grown by a relative 1e-5 of its own coordinates: the
// exact tests round at the scale of the largest coordinate they take (a
// point 10 km away), which the movers' own padding does not know.
bool FrameChange::direct_unchanged(int instance, const V3f& x) const {
  if (!usable || moved[size_t(instance)]) return false;
  float grow = 1e-5f * std::max(max_abs(x), max_abs(lights.c) + lights.r);
  Imath::Box3f cone(x - V3f(grow), x + V3f(grow));  // the cone's box: x and the lights' ball
  cone.extendBy(lights.c - V3f(lights.r + grow));
  cone.extendBy(lights.c + V3f(lights.r + grow));
  return !mover_tree.any([&](const Imath::Box3f& b) { return b.intersects(cone); },
                         [&](uint32_t i) { return mover_near_cone(movers[i], x, lights); });
}

bool FrameChange::direct_unchanged(int instance, const V3f& x, const V3f& emitter_point) const {
  if (!usable || moved[size_t(instance)]) return false;
  bool has_emitter = std::isfinite(emitter_point.x + emitter_point.y + emitter_point.z);
  float scale = max_abs(x);
  if (has_emitter) scale = std::max(scale, max_abs(emitter_point));
  for (const V3f& l : punctual) scale = std::max(scale, max_abs(l));
  const V3f grow(1e-5f * scale);
  auto meets = [&](const Imath::Box3f& node) {
    Imath::Box3f b(node.min - grow, node.max + grow);
    if (has_emitter && segment_meets_box(x, emitter_point, b)) return true;
    for (const V3f& l : punctual)
      if (segment_meets_box(x, l, b)) return true;
    return false;
  };
  return !mover_tree.any(meets, [&](uint32_t i) {
    return mover_near_segments(movers[i], x, emitter_point, punctual);
  });
}

}  // namespace trc
