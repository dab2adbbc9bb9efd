#include "renderer/scene/tangents.h"

#include <cfloat>
#include <cstring>
#include <unordered_map>

namespace trc {
namespace {

bool not_zero(float x) {
  return std::abs(x) > FLT_MIN;
}
V3f normalize_safe(const V3f& v) {
  float l = v.length();
  return not_zero(l) ? v / l : v;
}
// v projected onto the plane of unit n, normalized.
V3f in_plane(const V3f& v, const V3f& n) {
  return normalize_safe(v - n * n.dot(v));
}

// A corner's position, normal and texture coordinate, bit for bit (+0 for -0,
// which compare equal).
struct Key {
  uint32_t bits[8];
  bool operator==(const Key& o) const { return std::memcmp(bits, o.bits, sizeof(bits)) == 0; }
};
struct KeyHash {
  size_t operator()(const Key& k) const {
    uint64_t h = 1469598103934665603ull;  // FNV-1a
    for (uint32_t b : k.bits) h = (h ^ b) * 1099511628211ull;
    return size_t(h);
  }
};
uint32_t bits(float f) {
  if (f == 0.f) f = 0.f;
  uint32_t b;
  std::memcpy(&b, &f, sizeof(b));
  return b;
}

struct Face {
  V3f os{0};                       // unit dp/du, zero where undefined
  bool orient;                     // texture orientation preserved
  bool any = true;                 // degenerate mapping: joins any group, contributes nothing
  bool broken;                     // two corners are the same vertex: no edges, no groups
  int neighbor[3] = {-1, -1, -1};  // across edge i (corner i to corner i + 1)
  int group[3] = {-1, -1, -1};     // the group of corner i
};

struct Edge {
  uint32_t lo, hi;  // its vertices, smaller first
  int face, edge;
};

}  // namespace

std::vector<V4f> mikktspace_tangents(const std::vector<V3f>& positions,
                                     const std::vector<V3f>& normals, const std::vector<V2f>& uvs,
                                     const std::vector<uint32_t>& indices) {
  const size_t nt = indices.size() / 3, nc = 3 * nt;
  auto pos = [&](size_t c) { return positions[indices[c]]; };
  auto uv = [&](size_t c) { return V2f(uvs[indices[c]].x, -uvs[indices[c]].y); };  // v up
  std::vector<V3f> flat;
  if (normals.empty())
    for (size_t f = 0; f < nt; ++f)
      flat.push_back(normalize_or((pos(3 * f + 1) - pos(3 * f)).cross(pos(3 * f + 2) - pos(3 * f)),
                                  V3f(0, 0, 1)));
  auto normal = [&](size_t c) { return normals.empty() ? flat[c / 3] : normals[indices[c]]; };

  // 1. Weld. With vertex normals a vertex's corners all share its key, so
  // the map holds vertices, not corners (a third or less of the memory).
  std::vector<uint32_t> vert(nc);
  size_t vertex_count;
  {
    std::unordered_map<Key, uint32_t, KeyHash> ids;
    auto id = [&](const V3f& p, const V3f& n, const V2f& t) {
      Key k{
          {bits(p.x), bits(p.y), bits(p.z), bits(n.x), bits(n.y), bits(n.z), bits(t.x), bits(t.y)}};
      return ids.emplace(k, uint32_t(ids.size())).first->second;
    };
    if (normals.empty()) {
      ids.reserve(nc);
      for (size_t c = 0; c < nc; ++c) vert[c] = id(pos(c), normal(c), uv(c));
    } else {
      const size_t nv = positions.size();
      ids.reserve(nv);
      std::vector<uint32_t> of(nv);
      for (size_t i = 0; i < nv; ++i)
        of[i] = id(positions[i], normals[i], V2f(uvs[i].x, -uvs[i].y));
      for (size_t c = 0; c < nc; ++c) vert[c] = of[indices[c]];
    }
    vertex_count = ids.size();
  }

  // 2. Each triangle's tangent and orientation.
  std::vector<Face> faces(nt);
  for (size_t f = 0; f < nt; ++f) {
    Face& face = faces[f];
    const size_t c = 3 * f;
    face.broken = vert[c] == vert[c + 1] || vert[c + 1] == vert[c + 2] || vert[c] == vert[c + 2];
    V2f t21 = uv(c + 1) - uv(c), t31 = uv(c + 2) - uv(c);
    V3f d1 = pos(c + 1) - pos(c), d2 = pos(c + 2) - pos(c);
    float area = t21.x * t31.y - t21.y * t31.x;
    V3f os = d1 * t31.y - d2 * t21.y, ot = d2 * t21.x - d1 * t31.x;
    face.orient = area > 0.f;
    if (not_zero(area)) {
      float ls = os.length(), lt = ot.length();
      if (not_zero(ls)) face.os = os * ((face.orient ? 1.f : -1.f) / ls);
      if (not_zero(ls / std::abs(area)) && not_zero(lt / std::abs(area))) face.any = false;
    }
  }

  // 3a. Neighbours: an edge pairs with the first later unpaired copy wound the
  // other way (edges sorted by vertices, then face). Per direction, a cursor
  // that only moves forward keeps this linear on non-manifold edges.
  {
    std::vector<Edge> edges;
    edges.reserve(nc);
    for (size_t f = 0; f < nt; ++f) {
      if (faces[f].broken) continue;
      for (int e = 0; e < 3; ++e) {
        uint32_t a = vert[3 * f + size_t(e)], b = vert[3 * f + size_t(e + 1) % 3];
        edges.push_back({std::min(a, b), std::max(a, b), int(f), e});
      }
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
      if (x.lo != y.lo) return x.lo < y.lo;
      if (x.hi != y.hi) return x.hi < y.hi;
      if (x.face != y.face) return x.face < y.face;
      return x.edge < y.edge;
    });
    auto forward = [&](const Edge& x) { return vert[3 * size_t(x.face) + size_t(x.edge)] == x.lo; };
    auto paired = [&](const Edge& x) { return faces[size_t(x.face)].neighbor[x.edge] >= 0; };
    for (size_t begin = 0; begin < edges.size();) {
      size_t end = begin;
      while (end < edges.size() && edges[end].lo == edges[begin].lo &&
             edges[end].hi == edges[begin].hi)
        ++end;
      size_t cursor[2] = {begin, begin};  // the next candidate wound backward, forward
      for (size_t i = begin; i < end; ++i) {
        const Edge& a = edges[i];
        if (paired(a)) continue;
        size_t& j = cursor[forward(a) ? 0 : 1];  // look for the other winding
        while (j < end && (j <= i || paired(edges[j]) || forward(edges[j]) == forward(a))) ++j;
        if (j == end) continue;
        faces[size_t(a.face)].neighbor[a.edge] = edges[j].face;
        faces[size_t(edges[j].face)].neighbor[edges[j].edge] = a.face;
      }
      begin = end;
    }
  }

  // 3b, 4. Groups around each vertex, each evaluated as soon as it is built.
  std::vector<V4f> group_tangent;
  std::vector<int> members, stack;
  auto corner_of = [&](size_t f, uint32_t v) {
    for (int k = 0; k < 3; ++k)
      if (vert[3 * f + size_t(k)] == v) return k;
    return -1;
  };
  for (size_t f0 = 0; f0 < nt; ++f0) {
    for (int i0 = 0; i0 < 3; ++i0) {
      if (faces[f0].any || faces[f0].broken || faces[f0].group[i0] >= 0) continue;
      const int g = int(group_tangent.size());
      const uint32_t v = vert[3 * f0 + size_t(i0)];
      const bool orient = faces[f0].orient;
      members.clear();
      stack.assign(1, int(f0));
      while (!stack.empty()) {
        size_t f = size_t(stack.back());
        stack.pop_back();
        Face& face = faces[f];
        int k = corner_of(f, v);
        if (k < 0 || face.group[k] >= 0) continue;
        if (face.any && face.group[0] < 0 && face.group[1] < 0 && face.group[2] < 0)
          face.orient = orient;  // the first group to reach it decides
        if (face.orient != orient) continue;
        face.group[k] = g;
        members.push_back(int(f));
        // The two edges at the vertex; the one leaving it is walked first.
        for (int e : {(k + 2) % 3, k})
          if (face.neighbor[e] >= 0) stack.push_back(face.neighbor[e]);
      }
      V3f sum(0);
      for (int m : members) {
        const Face& face = faces[size_t(m)];
        if (face.any) continue;
        const size_t c = 3 * size_t(m);
        const int k = corner_of(size_t(m), v);
        const V3f n = normal(c + size_t(k));
        const V3f p1 = pos(c + size_t(k)), p0 = pos(c + size_t(k + 2) % 3),
                  p2 = pos(c + size_t(k + 1) % 3);
        float cosine = std::clamp(in_plane(p0 - p1, n).dot(in_plane(p2 - p1, n)), -1.f, 1.f);
        sum += in_plane(face.os, n) * std::acos(cosine);
      }
      V3f t = normalize_safe(sum);
      group_tangent.emplace_back(t.x, t.y, t.z, orient ? 1.f : -1.f);
    }
  }

  // 5. Per corner; a broken triangle's corner copies the first good corner of its vertex.
  std::vector<V4f> out(nc, V4f(1, 0, 0, 1));
  std::vector<int> first(vertex_count, -1);  // by vertex id
  for (size_t c = 0; c < nc; ++c) {
    int g = faces[c / 3].group[c % 3];
    if (g < 0) continue;
    out[c] = group_tangent[size_t(g)];
    if (first[vert[c]] < 0) first[vert[c]] = int(c);
  }
  for (size_t c = 0; c < nc; ++c)
    if (faces[c / 3].broken && first[vert[c]] >= 0) out[c] = out[size_t(first[vert[c]])];
  return out;
}

}  // namespace trc
