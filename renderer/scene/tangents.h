// Tangent frames for normal maps where a glTF file gives no TANGENT: the
// default MikkTSpace algorithm (Mikkelsen 2008, the tangent space glTF names
// and Blender bakes in), restated from its description (pure math):
//  1. corners with bit-equal position, normal and texture coordinate are one
//     vertex (so an unindexed mesh shares tangents like an indexed one);
//  2. each triangle's tangent is its dp/du; its orientation is the sign of
//     its area in texture space; a triangle of zero texture area (or zero
//     dp/du or dp/dv) is "degenerate" and contributes nothing;
//  3. around each vertex, triangles that share an edge (wound oppositely)
//     and have the same orientation form a group; a degenerate triangle
//     joins the first group that reaches it and takes its orientation;
//  4. a group's tangent is the sum of its triangles' tangents, each projected
//     onto the vertex normal's plane, normalized, and weighted by the
//     triangle's angle at the vertex (in that plane), then normalized;
//  5. the bitangent sign is +1 for a group whose texture orientation is
//     preserved, -1 for a mirrored one.
// Deviations from the reference code, none of which matters for triangles:
// no quads (glTF has none), MikkTSpace's optional angular threshold is its
// default (180 degrees, every face in a group merges), and a degenerate
// triangle's corner that no group reached gets (1, 0, 0) with sign +1, as
// the reference's default.
// Texture coordinates are glTF's (v runs down the image); the algorithm sees
// them with v negated, as Blender does, so the sign matches glTF's
// bitangent = sign * cross(normal, tangent) with bitangent toward -dp/dv.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/core/math.h"

namespace trc {

// Three per triangle (corner order): xyz the unit tangent, w the bitangent
// sign (+1 or -1). `normals` may be empty (flat shading: each triangle's own
// normal is used); otherwise one unit normal per position, as are `uvs`.
std::vector<V4f> mikktspace_tangents(const std::vector<V3f>& positions,
                                     const std::vector<V3f>& normals, const std::vector<V2f>& uvs,
                                     const std::vector<uint32_t>& indices);

}  // namespace trc
