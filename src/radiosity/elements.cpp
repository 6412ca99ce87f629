// Radiosity elements: every prepared triangle is the root of a triangle quadtree (children by
// edge midpoints in its barycentric domain); the leaves are the elements.
#include <algorithm>
#include <cmath>

#include "radiosity/internal.h"

namespace radatlas::rad {

namespace {
constexpr int kMaxDepth = 12;

void pushElement(const PreparedMesh& mesh, ElementSet& s, uint32_t t, const std::array<glm::vec2, 3>& b,
                 uint8_t level) {
  Element e;
  e.triangle = t;
  e.bary = b;
  std::array<glm::vec3, 3> c;
  for (int k = 0; k < 3; ++k) c[k] = baryToWorld(mesh, t, b[k]);
  const glm::vec3 P0 = mesh.positions[mesh.triangles[t].x], P1 = mesh.positions[mesh.triangles[t].y],
                  P2 = mesh.positions[mesh.triangles[t].z];
  glm::vec3 nn = glm::cross(P1 - P0, P2 - P0);
  const float len = glm::length(nn);
  // The normal comes from the whole triangle, so all its elements agree exactly.
  glm::vec3 n = len > 0 ? nn / len : glm::vec3(0, 0, 1);
  s.elements.push_back(e);
  s.corners.push_back(c);
  s.normal.push_back(n);
  s.centroid.push_back((c[0] + c[1] + c[2]) / 3.0f);
  s.area.push_back(0.5f * glm::length(glm::cross(c[1] - c[0], c[2] - c[0])));
  s.material.push_back(mesh.triangleMaterial[t]);
  s.level.push_back(level);
}

void emitUniform(const PreparedMesh& mesh, ElementSet& s, uint32_t t, const std::array<glm::vec2, 3>& b, int depth,
                 uint8_t level) {
  if (depth == 0) {
    pushElement(mesh, s, t, b, level);
    return;
  }
  for (int k = 0; k < 4; ++k) emitUniform(mesh, s, t, childBary(b, k), depth - 1, uint8_t(level + 1));
}
}  // namespace

glm::vec3 baryToWorld(const PreparedMesh& mesh, uint32_t t, glm::vec2 b) {
  const glm::uvec3 tri = mesh.triangles[t];
  const glm::vec3 P0 = mesh.positions[tri.x], P1 = mesh.positions[tri.y], P2 = mesh.positions[tri.z];
  // Written as P0 + b1 (P1-P0) + b2 (P2-P0) so that corners exactly at the triangle's vertices
  // (b = 0 or 1) come out bit-exact.
  if (b.x == 0 && b.y == 0) return P0;
  if (b.x == 1 && b.y == 0) return P1;
  if (b.x == 0 && b.y == 1) return P2;
  return P0 + b.x * (P1 - P0) + b.y * (P2 - P0);
}

std::array<glm::vec2, 3> childBary(const std::array<glm::vec2, 3>& b, int k) {
  const glm::vec2 m01 = 0.5f * (b[0] + b[1]), m12 = 0.5f * (b[1] + b[2]), m20 = 0.5f * (b[2] + b[0]);
  switch (k) {
    case 0: return {b[0], m01, m20};
    case 1: return {m01, b[1], m12};
    case 2: return {m20, m12, b[2]};
    default: return {m01, m12, m20};   // same orientation as the parent
  }
}

ElementSet buildElements(const PreparedMesh& mesh, float maxEdge) {
  ElementSet s;
  const std::array<glm::vec2, 3> root = {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0, 1)};
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const glm::uvec3 tri = mesh.triangles[t];
    const glm::vec3 P0 = mesh.positions[tri.x], P1 = mesh.positions[tri.y], P2 = mesh.positions[tri.z];
    const float longest = std::max({glm::length(P1 - P0), glm::length(P2 - P1), glm::length(P0 - P2)});
    int depth = 0;
    // Midpoint subdivision halves every edge per level.
    while (depth < kMaxDepth && longest / float(1 << depth) > maxEdge * (1.0f + 1e-5f)) ++depth;
    emitUniform(mesh, s, t, root, depth, 0);
  }
  return s;
}

std::vector<uint8_t> seeThroughMaterials(const Scene& scene) {
  std::vector<uint8_t> m(scene.materials.size(), 0);
  bool any = false;
  for (size_t i = 0; i < m.size(); ++i) any |= (m[i] = letsLightThrough(scene.materials[i]) ? 1 : 0) != 0;
  if (!any) m.clear();
  return m;
}

std::vector<uint32_t> splitElements(const PreparedMesh& mesh, ElementSet& set, const std::vector<uint8_t>& split) {
  ElementSet out;
  out.seeThroughMaterial = set.seeThroughMaterial;
  std::vector<uint32_t> first(set.size());
  for (size_t i = 0; i < set.size(); ++i) {
    first[i] = uint32_t(out.size());
    const Element& e = set.elements[i];
    if (split[i] && set.level[i] < 2 * kMaxDepth) {
      for (int k = 0; k < 4; ++k) pushElement(mesh, out, e.triangle, childBary(e.bary, k), uint8_t(set.level[i] + 1));
    } else {
      out.elements.push_back(e);
      out.corners.push_back(set.corners[i]);
      out.normal.push_back(set.normal[i]);
      out.centroid.push_back(set.centroid[i]);
      out.area.push_back(set.area[i]);
      out.material.push_back(set.material[i]);
      out.level.push_back(set.level[i]);
    }
  }
  set = std::move(out);
  return first;
}

}  // namespace radatlas::rad
