#include "cache/path_reuse.h"

#include <algorithm>

namespace trc {

namespace {
// Whether q is within sqrt(r2) of the segment from a along ab (len2 = |ab|^2).
// From the closest point itself, not |aq|^2 less its projection's square:
// that difference loses a thin ray's distance to a small mover far along it.
inline bool within(const V3f& q, const V3f& a, const V3f& ab, float len2, float r2) {
  V3f aq = q - a;
  float s = len2 > 0.f ? std::clamp(aq.dot(ab) / len2, 0.f, 1.f) : 0.f;
  V3f e = aq - ab * s;
  return e.dot(e) <= r2;
}
}  // namespace

bool mover_poses(const FrameSnapshot& before, const FrameSnapshot& after, const Scene& scene,
                 std::vector<MoverPose>& out) {
  out.clear();
  std::vector<BoundingSphere> spheres;
  std::vector<char> moved;
  if (!movers_between(before, after, scene, spheres, &moved)) return false;
  for (size_t i = 0; i < moved.size(); ++i) {
    if (!moved[i]) continue;
    for (const FrameSnapshot* s : {&before, &after}) {
      MoverPose m;
      m.sphere = s->animated[i];
      const Mesh& mesh = scene.meshes[size_t(scene.instances[i].mesh)];
      const M44f& world = s->state.world[size_t(scene.instances[i].node)];
      // A morph mesh is deformed even with its weights at rest (its box is
      // the base positions'), and a flattened transform has no inverse.
      const float det = world.determinant();
      if (scene.instance_rigid(i) && mesh.targets == 0 && !mesh.positions.empty() &&
          std::isfinite(det) && std::abs(det) > 1e-12f) {
        m.boxed = true;
        m.to_object = world.inverse();
        m.box = Imath::Box3f(mesh.lo, mesh.hi);
        // A world distance d is at most d |inverse|_F in object space.
        float f = 0;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) f += m.to_object[r][c] * m.to_object[r][c];
        m.margin = (1e-4f + 1e-3f * m.sphere.r + 1e-5f * (max_abs(m.sphere.c) + m.sphere.r)) *
                   std::sqrt(f);
        if (!std::isfinite(m.margin)) m.boxed = false;
      }
      out.push_back(m);
    }
  }
  return true;
}

MoverReach::MoverReach(std::vector<MoverPose> movers) : movers_(std::move(movers)) {
  if (movers_.empty()) return;
  Imath::Box3f b;
  float rmax = 0;
  std::vector<BoundingSphere> spheres;
  for (const MoverPose& m : movers_) {
    b.extendBy(m.sphere.c - V3f(m.sphere.r));
    b.extendBy(m.sphere.c + V3f(m.sphere.r));
    rmax = std::max(rmax, m.sphere.r);
    spheres.push_back(m.sphere);
  }
  all_.c = (b.min + b.max) * 0.5f;
  all_.r = 0.5f * (b.max - b.min).length();
  // At least the exact test's absolute margin below; only where near() uses it.
  if (movers_.size() > kLoopPoses) tree_ = SphereBvh(spheres, 1e-3f * rmax + 2e-4f);
}

bool MoverReach::near_pose(const MoverPose& m, const V3f& a, const V3f& b, float scale) const {
  float reach = m.sphere.r * 1.001f + 1e-4f + 1e-5f * scale;  // ray offsets and rounding
  const V3f ab = b - a;
  if (!within(m.sphere.c, a, ab, ab.dot(ab), reach * reach)) return false;
  if (!m.boxed) return true;
  V3f oa = transform_point(m.to_object, a), ob = transform_point(m.to_object, b);
  float g = m.margin + 1e-5f * std::max(max_abs(oa), max_abs(ob));  // the transform's rounding
  return segment_meets_box(oa, ob, Imath::Box3f(m.box.min - V3f(g), m.box.max + V3f(g)));
}

bool MoverReach::near(const RaySegment& s) const {
  if (movers_.empty()) return false;
  V3f a = s.o, b;
  if (std::isfinite(s.t)) {
    b = s.o + s.d * s.t;
  } else {
    float len = s.d.length();
    if (!(len > 0.f)) return true;  // no direction: take it as changed
    b = s.o + s.d * (((s.o - all_.c).length() + all_.r) * 1.01f / len);
  }
  if (!std::isfinite(b.x + b.y + b.z)) return true;
  const float scale = std::max(max_abs(a), max_abs(b));
  if (movers_.size() <= kLoopPoses) {
    for (const MoverPose& m : movers_)
      if (near_pose(m, a, b, scale)) return true;
    return false;
  }
  const V3f grow(1e-5f * scale);
  auto meets = [&](const Imath::Box3f& node) {
    return segment_meets_box(a, b, Imath::Box3f(node.min - grow, node.max + grow));
  };
  return tree_.any(meets, [&](uint32_t i) { return near_pose(movers_[i], a, b, scale); });
}

std::vector<uint8_t> unchanged_cells(const HemisphereSamples& g, const MoverReach& reach) {
  const size_t cells = g.L.size();
  std::vector<uint8_t> same(cells, 0);
  if (g.path_begin.size() != cells + 1) return same;
  for (size_t c = 0; c < cells; ++c) {
    bool near = false;
    for (uint32_t k = g.path_begin[c]; k < g.path_begin[c + 1] && !near; ++k)
      near = reach.near(g.path[k]);
    same[c] = !near;
  }
  return same;
}

}  // namespace trc
