#include "renderer/scene/scene.h"

namespace trc {

SceneState Scene::at(float time) const {
  SceneState s;
  s.time = time;
  std::vector<Trs> trs(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) trs[i] = nodes[i].rest;
  for (const Track& t : tracks) {
    Trs& x = trs[size_t(t.node)];
    switch (t.path) {
      case TrsPath::Translation: x.translation = sample_vec3(t, time); break;
      case TrsPath::Rotation: x.rotation = sample_quat(t, time); break;
      case TrsPath::Scale: x.scale = sample_vec3(t, time); break;
    }
  }
  s.world.assign(nodes.size(), M44f());
  for (int idx : node_order) {
    size_t i = size_t(idx);
    const Node& n = nodes[i];
    M44f local = n.has_matrix ? n.matrix : trs_matrix(trs[i]);
    s.world[i] = n.parent >= 0 ? local * s.world[size_t(n.parent)] : local;
  }
  return s;
}

size_t Scene::triangle_count() const {
  size_t n = 0;
  for (const Instance& i : instances) n += meshes[size_t(i.mesh)].triangle_count();
  return n;
}

size_t Scene::emissive_triangle_count() const {
  size_t n = 0;
  for (const Instance& i : instances) {
    const Mesh& m = meshes[size_t(i.mesh)];
    if (materials[size_t(m.material)].is_emissive()) n += m.triangle_count();
  }
  return n;
}

}  // namespace trc
