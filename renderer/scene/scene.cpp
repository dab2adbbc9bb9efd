#include "renderer/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "renderer/core/error.h"
#include "renderer/core/log.h"

namespace trc {

SceneState Scene::at(float time) const {
  SceneState s;
  s.time = time;
  std::vector<Trs> trs(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) trs[i] = nodes[i].rest;
  for (const Track& t : tracks) {
    Trs& x = trs[size_t(t.node)];
    switch (t.path) {
      case TrsPath::Translation:
        x.translation = sample_vec3(t, time);
        break;
      case TrsPath::Rotation:
        x.rotation = sample_quat(t, time);
        break;
      case TrsPath::Scale:
        x.scale = sample_vec3(t, time);
        break;
      case TrsPath::Weights:
        if (s.weights.empty()) s.weights.resize(nodes.size());
        s.weights[size_t(t.node)] = sample_weights(t, time);
        break;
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

void Mesh::bound() {
  lo = hi = positions.empty() ? V3f(0) : positions[0];
  for (const V3f& p : positions) {
    lo = V3f(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
    hi = V3f(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
  }
}

namespace {

bool in_bounds(const V3f& p) {
  return std::abs(p.x) <= kMaxCoordinate && std::abs(p.y) <= kMaxCoordinate &&
         std::abs(p.z) <= kMaxCoordinate;
}

}  // namespace

void Scene::check_bounds(const SceneState& s, const std::string& when) const {
  auto fail = [&](int node, const std::string& what) {
    throw InputError(
        file, "/nodes/" + std::to_string(node),
        what + " " + when + " is not finite or beyond +-1e10 (translation or scale too large)");
  };
  for (const Instance& in : instances) {
    const Mesh& m = meshes[size_t(in.mesh)];
    const M44f& w = s.world[size_t(in.node)];
    for (int c = 0; c < 8; ++c) {  // the corners of its object-space box bound it in the world
      V3f p((c & 1) ? m.hi.x : m.lo.x, (c & 2) ? m.hi.y : m.lo.y, (c & 4) ? m.hi.z : m.lo.z);
      if (!in_bounds(transform_point(w, p))) fail(in.node, "mesh '" + m.name + "'");
    }
  }
  for (const CameraDesc& c : cameras)
    if (!in_bounds(transform_point(s.world[size_t(c.node)], V3f(0))) ||
        !in_bounds(transform_dir(s.world[size_t(c.node)], V3f(0, 0, 1))))
      fail(c.node, "camera '" + c.name + "'");
  for (const PunctualLight& l : lights)
    if (!in_bounds(transform_point(s.world[size_t(l.node)], V3f(0))) ||
        !in_bounds(transform_dir(s.world[size_t(l.node)], V3f(0, 0, 1))))
      fail(l.node, "light '" + l.name + "'");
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

void Scene::mark_animated() {
  for (Node& n : nodes) n.animated = false;
  anim_start = anim_end = 0;
  bool any = false;
  for (const Track& t : tracks) {
    if (t.path != TrsPath::Weights) nodes[size_t(t.node)].animated = true;
    anim_start = any ? std::min(anim_start, t.times.front()) : t.times.front();
    anim_end = any ? std::max(anim_end, t.times.back()) : t.times.back();
    any = true;
  }
  // A node is animated when it or an ancestor has a track (node_order has parents first).
  std::vector<char> weights_animated(nodes.size(), 0);
  for (const Track& t : tracks)
    if (t.path == TrsPath::Weights) weights_animated[size_t(t.node)] = 1;
  for (int i : node_order) {
    Node& nd = nodes[size_t(i)];
    if (nd.parent >= 0 && nodes[size_t(nd.parent)].animated) nd.animated = true;
  }
  // An instance deforms when its morph weights or its skin's joints move.
  for (Instance& inst : instances) {
    inst.deformed = weights_animated[size_t(inst.node)] != 0;
    if (inst.skin >= 0)
      for (int j : skins[size_t(inst.skin)].joints) inst.deformed |= nodes[size_t(j)].animated;
  }
}

void Scene::select_clip(const nlohmann::json& which, const std::string& settings_file) {
  if (which.is_string() && which.get<std::string>().empty()) {
    std::map<int, int> driver;  // node -> the first clip driving it
    for (const Track& t : tracks) {
      auto [it, fresh] = driver.emplace(t.node, t.clip);
      if (!fresh && it->second != t.clip)
        log::warn_once("clips:" + file, file + ": clips '" + clips[size_t(it->second)] + "' and '" +
                                            clips[size_t(t.clip)] + "' both drive node '" +
                                            nodes[size_t(t.node)].name +
                                            "': all clips play, the last one winning; choose "
                                            "one with /animation");
    }
    return;
  }
  int clip = -1;
  if (which.is_number_integer()) {
    clip = which.get<int>();
    if (clip < 0 || size_t(clip) >= clips.size())
      throw InputError(settings_file, "/animation",
                       "clip " + std::to_string(clip) + " out of range (" + file + " has " +
                           std::to_string(clips.size()) + " animations)");
  } else {
    std::string name = which.get<std::string>(), all;
    for (size_t i = 0; i < clips.size(); ++i) {
      if (clips[i] == name) clip = int(i);
      all += (all.empty() ? "" : ", ") + clips[i];
    }
    if (clip < 0)
      throw InputError(settings_file, "/animation",
                       "no animation named '" + name + "' in " + file +
                           (all.empty() ? " (it has none)" : " (it has: " + all + ")"));
  }
  std::vector<Track> kept;
  for (Track& t : tracks)
    if (t.clip == clip) kept.push_back(std::move(t));
  tracks = std::move(kept);
  mark_animated();
}

float Scene::alpha(const Mesh& m, size_t t, float b1, float b2) const {
  const Material& mat = materials[size_t(m.material)];
  float a = mat.alpha;
  if (mat.base_color.valid()) {
    V2f uv = texture_uv(m, t, b1, b2, mat.base_color);
    a *= textures.alpha(mat.base_color.id, uv.x, uv.y);
  }
  if (!m.alphas.empty())
    a *= (1.f - b1 - b2) * m.alphas[m.indices[3 * t]] + b1 * m.alphas[m.indices[3 * t + 1]] +
         b2 * m.alphas[m.indices[3 * t + 2]];
  return a;
}

}  // namespace trc
