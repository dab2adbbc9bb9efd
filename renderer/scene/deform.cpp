#include "renderer/scene/deform.h"

namespace trc {

bool needs_deform(const Scene& scene, size_t instance) {
  const Instance& inst = scene.instances[instance];
  return inst.skin >= 0 || scene.meshes[size_t(inst.mesh)].targets > 0;
}

void deform_instance(const Scene& scene, const SceneState& s, size_t instance,
                     std::vector<V3f>& world, std::vector<V3f>& normals,
                     std::vector<V4f>* tangents) {
  const Instance& inst = scene.instances[instance];
  const Mesh& mesh = scene.meshes[size_t(inst.mesh)];
  const size_t nv = mesh.positions.size();
  world.assign(mesh.positions.begin(), mesh.positions.end());
  world.push_back(V3f(0));
  normals.assign(mesh.normals.begin(), mesh.normals.end());
  // Morph targets: the animated weights, else the node's, else the mesh's.
  if (mesh.targets > 0) {
    const std::vector<float>* w = &mesh.default_weights;
    const Node& node = scene.nodes[size_t(inst.node)];
    if (!node.weights.empty()) w = &node.weights;
    if (!s.weights.empty() && !s.weights[size_t(inst.node)].empty())
      w = &s.weights[size_t(inst.node)];
    for (size_t t = 0; t < size_t(mesh.targets) && t < w->size(); ++t) {
      float wt = (*w)[t];
      if (wt == 0.f) continue;
      for (size_t i = 0; i < nv; ++i) world[i] += wt * mesh.target_positions[t * nv + i];
      if (!mesh.target_normals.empty())
        for (size_t i = 0; i < normals.size(); ++i)
          normals[i] += wt * mesh.target_normals[t * nv + i];
    }
  }
  if (inst.skin < 0) {
    const M44f& m = s.world[size_t(inst.node)];
    M44f inverse = m.inverse();
    for (size_t i = 0; i < nv; ++i) world[i] = transform_point(m, world[i]);
    for (V3f& n : normals) n = normalize_or(transform_normal(inverse, n), V3f(0, 0, 1));
    if (tangents) transform_tangents(mesh.tangents, m, *tangents);
    return;
  }
  const Skin& skin = scene.skins[size_t(inst.skin)];
  std::vector<M44f> joint(skin.joints.size());
  for (size_t j = 0; j < joint.size(); ++j)
    joint[j] = skin.inverse_bind[j] * s.world[size_t(skin.joints[j])];
  for (size_t i = 0; i < nv; ++i) {
    V3f p(0), n(0);
    for (size_t k = 0; k < 4; ++k) {
      float w = mesh.joint_weights[4 * i + k];
      if (w == 0.f) continue;
      const M44f& m = joint[mesh.joints[4 * i + k]];
      p += w * transform_point(m, world[i]);
      if (!normals.empty()) n += w * transform_dir(m, normals[i]);
    }
    world[i] = p;
    if (!normals.empty()) normals[i] = normalize_or(n, V3f(0, 0, 1));
  }
  if (!tangents) return;
  // Each corner's tangent by its vertex's blend (the sign kept: joints are
  // taken not to mirror).
  tangents->resize(mesh.tangents.size());
  for (size_t c = 0; c < mesh.tangents.size(); ++c) {
    const V4f& t = mesh.tangents[c];
    const size_t i = mesh.indices[c];
    V3f d(0);
    for (size_t k = 0; k < 4; ++k) {
      float w = mesh.joint_weights[4 * i + k];
      if (w != 0.f) d += w * transform_dir(joint[mesh.joints[4 * i + k]], V3f(t.x, t.y, t.z));
    }
    d = normalize_or(d, V3f(0));
    (*tangents)[c] = V4f(d.x, d.y, d.z, t.w);
  }
}

void transform_tangents(const std::vector<V4f>& tangents, const M44f& m, std::vector<V4f>& out) {
  out.resize(tangents.size());
  const float mirror = handedness(m);
  for (size_t c = 0; c < tangents.size(); ++c) {
    const V4f& t = tangents[c];
    V3f d = normalize_or(transform_dir(m, V3f(t.x, t.y, t.z)), V3f(0));
    out[c] = V4f(d.x, d.y, d.z, t.w * mirror);
  }
}

}  // namespace trc
