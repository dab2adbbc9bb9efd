// Where a deforming mesh's vertices are at one instant (pure math): morph
// targets (glTF: p = p0 + sum_k w_k dp_k), then linear blend skinning
// (p' = sum_j w_j p * IBM_j * W_j with Imath's row vectors: each joint's
// inverse bind matrix, then its world matrix; the skinned node's own matrix
// is not applied, as glTF specifies). Normals follow the same blend and are
// renormalized (exact for rigid joints; an approximation under non-uniform
// scale, as in real-time engines). Normal-map tangents (one per corner)
// follow the skinning or the node's matrix as directions; morph targets'
// TANGENT offsets are not read (the shading re-orthogonalizes the tangent
// against the morphed normal).
#pragma once

#include <vector>

#include "renderer/scene/scene.h"

namespace trc {

// Per-corner tangents (xyz, sign) under matrix m: directions, the sign
// turned for a mirroring m (whose normals keep facing out).
void transform_tangents(const std::vector<V4f>& tangents, const M44f& m, std::vector<V4f>& out);

// Whether instance i's vertices need deform_instance() (skinned or morphed),
// rather than one matrix for the whole mesh.
bool needs_deform(const Scene& scene, size_t instance);

// World-space vertices (and normals, when the mesh has them) of instance i
// at state s; `world` gets one spare element (Embree reads 16 bytes at the
// last vertex). With `tangents`, the mesh's per-corner tangents too.
void deform_instance(const Scene& scene, const SceneState& s, size_t instance,
                     std::vector<V3f>& world, std::vector<V3f>& normals,
                     std::vector<V4f>* tangents = nullptr);

}  // namespace trc
