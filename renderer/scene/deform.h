// Where a deforming mesh's vertices are at one instant (pure math): morph
// targets (glTF: p = p0 + sum_k w_k dp_k), then linear blend skinning
// (p' = sum_j w_j p * IBM_j * W_j with Imath's row vectors: each joint's
// inverse bind matrix, then its world matrix; the skinned node's own matrix
// is not applied, as glTF specifies). Normals follow the same blend and are
// renormalized (exact for rigid joints; an approximation under non-uniform
// scale, as in real-time engines).
#pragma once

#include <vector>

#include "renderer/scene/scene.h"

namespace trc {

// Whether instance i's vertices need deform_instance() (skinned or morphed),
// rather than one matrix for the whole mesh.
bool needs_deform(const Scene& scene, size_t instance);

// World-space vertices (and normals, when the mesh has them) of instance i
// at state s; `world` gets one spare element (Embree reads 16 bytes at the last vertex).
void deform_instance(const Scene& scene, const SceneState& s, size_t instance,
                     std::vector<V3f>& world, std::vector<V3f>& normals);

}  // namespace trc
