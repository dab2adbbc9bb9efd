// The scene as loaded: node hierarchy, meshes in object space, materials,
// cameras, punctual lights and animation tracks. Immutable after loading;
// time enters only through at(time), which returns the state of one instant.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "renderer/core/math.h"
#include "renderer/film/texture.h"
#include "renderer/scene/animation.h"
#include "renderer/scene/material.h"
#include "renderer/scene/transform.h"

namespace trc {

// The largest world coordinate trc traces (10 million km): far below Embree's
// limit (1.8e19), and squared areas times emission stay finite in float.
constexpr float kMaxCoordinate = 1e10f;

struct Mesh {  // one glTF primitive, triangles only
  std::string name;
  std::vector<V3f> positions;
  std::vector<V3f> normals;       // empty, or one per position
  std::vector<V2f> uvs;           // empty, or one per position
  std::vector<V2f> uvs1;          // TEXCOORD_1: empty, or one per position
  std::vector<Color> colors;      // COLOR_0 (linear RGB): empty, or one per position
  std::vector<float> alphas;      // COLOR_0's alpha where it has one: empty, or one per position
  std::vector<uint32_t> indices;  // three per triangle, degenerate ones removed
  // A normal map's tangent frame per corner (three per triangle, object
  // space): xyz the tangent, w the bitangent sign (glTF: b = w n x t). The
  // file's TANGENT, else MikkTSpace's; empty without a normal map.
  std::vector<V4f> tangents;
  // Per triangle, the mean of its material's emissive texture over it (empty
  // without one): what light sampling picks emitters by.
  std::vector<Color> emission_mean;
  int material = 0;
  V3f lo{0}, hi{0};  // object-space bounds of its positions (set by bound())
  // Skinning (JOINTS_0, WEIGHTS_0): four joints (indices into the skin's
  // joint list) and weights per vertex; empty when not skinned.
  std::vector<uint16_t> joints;
  std::vector<float> joint_weights;
  // Morph targets: `targets` sets of per-vertex position (and normal) offsets,
  // target-major; the mesh's default weights.
  int targets = 0;
  std::vector<V3f> target_positions, target_normals;
  std::vector<float> default_weights;
  size_t triangle_count() const { return indices.size() / 3; }
  void bound();
  // TEXCOORD_`set` at barycentrics (b1, b2) of triangle t ((0, 0) without that set).
  V2f uv(int set, size_t t, float b1, float b2) const {
    const std::vector<V2f>& s = set == 1 ? uvs1 : uvs;
    if (s.empty()) return V2f(0);
    return (1.f - b1 - b2) * s[indices[3 * t]] + b1 * s[indices[3 * t + 1]] +
           b2 * s[indices[3 * t + 2]];
  }
};

// The texture coordinates a material's texture reads at barycentrics (b1, b2)
// of triangle t (its set, transformed).
inline V2f texture_uv(const Mesh& mesh, size_t t, float b1, float b2, const TextureRef& ref) {
  return ref.apply(mesh.uv(ref.texcoord, t, b1, b2));
}

struct Node {
  std::string name;
  int parent = -1;
  std::vector<int> children;
  bool has_matrix = false;
  M44f matrix;  // used when has_matrix (never animated, per glTF)
  Trs rest;     // TRS when no matrix; animated channels replace components
  int camera = -1;
  int light = -1;
  bool animated = false;       // this node or an ancestor has an animation channel
  std::vector<float> weights;  // the node's morph weights (glTF node.weights), or empty
};

struct Skin {
  std::string name;
  std::vector<int> joints;         // nodes
  std::vector<M44f> inverse_bind;  // per joint
};

struct Instance {  // a mesh placed in the world by a node
  int node;
  int mesh;
  int skin = -1;          // the node's skin: vertices placed by its joints, not by the node
  bool deformed = false;  // its vertices move within it (animated joints or morph weights)
};

struct CameraDesc {
  std::string name;  // the glTF camera's name, or the node's when unnamed
  int node = -1;
  float yfov = 0.8f;  // radians
  float znear = 0.01f;
  // The default camera of a file without one: yfov spans the image's shorter
  // side (the horizontal one in a portrait image), so its framing holds at any aspect.
  bool fov_on_shorter_side = false;
  float aspect_ratio = 0;  // the file's width / height (0: none); the image's is used
};

enum class LightType { Point, Spot, Directional };

struct PunctualLight {
  std::string name;
  LightType type = LightType::Point;
  int node = -1;
  // Radiometric: W/sr for point and spot, W/m^2 for directional (glTF's candela or lux / 683).
  Color intensity{1, 1, 1};
  float cos_inner = 1.f, cos_outer = 0.7071f;  // spot cone
};

// Everything that depends on time: each node's world matrix.
struct SceneState {
  float time = 0;
  std::vector<M44f> world;  // per node
  // Per node, animated morph weights at this time (empty: the node's or mesh's own).
  std::vector<std::vector<float>> weights;
};

class Scene {
 public:
  std::string file;             // the glTF file, for messages
  std::vector<Node> nodes;      // glTF node indices are kept
  std::vector<int> node_order;  // nodes of the rendered glTF scene, parents first
  std::vector<Mesh> meshes;
  std::vector<Instance> instances;
  std::vector<Material> materials;
  std::vector<CameraDesc> cameras;
  int orthographic_cameras = 0;  // camera definitions the loader skipped (not rendered)
  std::vector<PunctualLight> lights;
  std::vector<Track> tracks;
  std::vector<Skin> skins;
  std::vector<std::string> clips;  // per glTF animation: its name, or "animation<i>"
  TextureSet textures;
  float anim_start = 0, anim_end = 0;  // seconds covered by animation keys

  SceneState at(float time) const;
  // Keeps only the tracks of one clip: `which` is an index, a name, or ""
  // (every clip, with a warning naming a node that several clips drive: the
  // last one wins). InputError naming `settings_file`'s /animation otherwise.
  void select_clip(const nlohmann::json& which, const std::string& settings_file);
  // Each node's `animated` flag and the animation's time range, from the tracks.
  void mark_animated();
  // Throws InputError naming the node when a mesh, camera or light of `s` is
  // not finite or lies beyond kMaxCoordinate (Embree refuses such rays, and
  // products of such numbers overflow); `when` names the frame.
  void check_bounds(const SceneState& s, const std::string& when) const;
  bool instance_animated(size_t i) const {
    return nodes[size_t(instances[i].node)].animated || instances[i].deformed;
  }
  // Moves as a whole with its node's matrix (a record can ride on it).
  bool instance_rigid(size_t i) const { return !instances[i].deformed && instances[i].skin < 0; }
  size_t triangle_count() const;
  size_t emissive_triangle_count() const;
  bool has_light() const { return !lights.empty() || emissive_triangle_count() > 0; }
  // alphaMode MASK: the base alpha (factor x texture x COLOR_0) of triangle t
  // of mesh `m` at barycentrics (b1, b2).
  float alpha(const Mesh& m, size_t t, float b1, float b2) const;
};

}  // namespace trc
