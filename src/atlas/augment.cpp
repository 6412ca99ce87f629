// augment(): removed triangles that need texels of their own (duplicates, zero-area triangles that
// are not degenerate at the evaluator's scale) become extra triangles of an augmented mesh, so that
// segment() gives them charts like any other (docs/ATLAS.md, pipeline step 6).
#include <algorithm>
#include <cmath>
#include <limits>

#include "atlas/build.h"

namespace radatlas::atlas {

bool removedCorners(const Scene& scene, const RemovedTriangle& rt, glm::vec3 (&p)[3]) {
  if (rt.object >= scene.objects.size() || rt.triangle >= scene.objects[rt.object].triangles.size()) return false;
  const Object& obj = scene.objects[rt.object];
  const glm::uvec3 in = obj.triangles[rt.triangle];
  if (std::max({in.x, in.y, in.z}) >= obj.positions.size()) return false;
  p[0] = obj.positions[in.x], p[1] = obj.positions[in.y], p[2] = obj.positions[in.z];
  return true;
}

int preparedCorner(const PreparedMesh& pm, uint32_t t, int k) {
  const bool turned = t < pm.turnedOver.size() && pm.turnedOver[t];
  return turned ? (3 - k) % 3 : k;
}

bool duplicateCorners(const Scene& scene, const PreparedMesh& pm, const RemovedTriangle& rt, int (&corner)[3]) {
  if (rt.reason != RemovalReason::Duplicate || rt.twin >= pm.triangles.size()) return false;
  glm::vec3 p[3];
  if (!removedCorners(scene, rt, p)) return false;
  if (rt.twin >= pm.triangleObject.size() || rt.twin >= pm.triangleSource.size()) return false;
  const RemovedTriangle twinSource{pm.triangleObject[rt.twin], pm.triangleSource[rt.twin], RemovalReason::Duplicate};
  glm::vec3 q[3];
  if (!removedCorners(scene, twinSource, q)) return false;
  // The six permutations, identity first (ties keep the input order).
  static constexpr int kPerm[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
  int best = 0;
  double bestCost = std::numeric_limits<double>::infinity();
  for (int s = 0; s < 6; ++s) {
    double cost = 0;
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 d = glm::dvec3(p[k]) - glm::dvec3(q[kPerm[s][k]]);
      cost += glm::dot(d, d);
    }
    if (cost < bestCost) bestCost = cost, best = s;
  }
  for (int k = 0; k < 3; ++k) corner[k] = preparedCorner(pm, rt.twin, kPerm[best][k]);
  return true;
}

bool augment(const Scene& scene, const PreparedMesh& pm, const std::vector<uint8_t>& onEdge, bool footprints,
             Augmented& out) {
  const size_t nt = pm.triangles.size();
  double D = pm.boundsDiagonal;
  if (!(D > 0)) {
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const glm::vec3& p : pm.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
    D = pm.positions.empty() ? 0.0 : glm::length(hi - lo);
  }
  std::vector<glm::uvec3> extra;
  std::vector<uint32_t> extraMaterial;
  std::vector<glm::vec3> newPositions;
  const uint32_t firstNew = uint32_t(pm.positions.size());
  for (size_t r = 0; r < pm.removed.size(); ++r) {
    const RemovedTriangle& rt = pm.removed[r];
    glm::vec3 p[3];
    if (!removedCorners(scene, rt, p)) continue;
    const Object& obj = scene.objects[rt.object];
    if (rt.reason == RemovalReason::Duplicate && rt.twin < nt) {
      const glm::uvec3 tw = pm.triangles[rt.twin];
      int corner[3];
      if (!duplicateCorners(scene, pm, rt, corner)) continue;
      const glm::uvec3 d(tw[corner[0]], tw[corner[1]], tw[corner[2]]);
      if (d.x == d.y || d.y == d.z || d.x == d.z) continue;
      extra.push_back(d);
      extraMaterial.push_back(rt.twin < pm.triangleMaterial.size() ? pm.triangleMaterial[rt.twin] : 0);
      out.removedOf.push_back(uint32_t(r));
    } else if (rt.reason == RemovalReason::ZeroArea) {
      const double a = 0.5 * glm::length(glm::cross(glm::dvec3(p[1]) - glm::dvec3(p[0]), glm::dvec3(p[2]) - glm::dvec3(p[0])));
      // The evaluator's degenerate bound is 1e-12 D^2: keep a margin so that every triangle it
      // measures has texels (a point UV elsewhere would be "UV-degenerate" there).
      if (!(a >= 1e-13 * D * D) || !(a > 0)) {
        // Degenerate: on a kept edge attach.cpp puts it there; else a footprint of its own (a point
        // would be a chart without a texel centre to an evaluator).
        if (footprints && !(r < onEdge.size() && onEdge[r])) out.footprints.push_back(uint32_t(r));
        continue;
      }
      // Under 1e-12 D^2 the evaluator calls it degenerate (no texels expected) and, when it lies
      // along a chart edge, attach.cpp puts it on that edge: a chart of its own would be a sliver
      // that covers no centre (fordFocus: about 100 of them). The factor 2 is a margin for
      // rounding of the area (the evaluator computes it from the written positions).
      if (r < onEdge.size() && onEdge[r] && a < 0.5e-12 * D * D) continue;
      const uint32_t base = firstNew + uint32_t(newPositions.size());
      for (int k = 0; k < 3; ++k) newPositions.push_back(p[k]);
      extra.push_back(glm::uvec3(base, base + 1, base + 2));
      extraMaterial.push_back(rt.triangle < obj.triangleMaterial.size() ? obj.triangleMaterial[rt.triangle] : 0);
      out.removedOf.push_back(uint32_t(r));
    }
  }
  if (extra.empty()) return false;
  PreparedMesh& m = out.mesh;
  m.positions = pm.positions;
  m.positions.insert(m.positions.end(), newPositions.begin(), newPositions.end());
  m.triangles = pm.triangles;
  m.triangles.insert(m.triangles.end(), extra.begin(), extra.end());
  m.neighbours = pm.neighbours;
  m.neighbours.resize(nt, glm::ivec3(-1));
  m.neighbours.resize(m.triangles.size(), glm::ivec3(-1));
  m.triangleMaterial = pm.triangleMaterial;
  m.triangleMaterial.resize(nt, 0);
  m.triangleMaterial.insert(m.triangleMaterial.end(), extraMaterial.begin(), extraMaterial.end());
  // Extra triangles are neighbours of each other across an edge used exactly twice in
  // opposite directions (never of prepared triangles: they lie on top of those).
  struct HalfEdge { uint32_t lo, hi, tri; uint8_t k; bool forward; };
  std::vector<HalfEdge> he;
  for (size_t i = 0; i < extra.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = extra[i][k], b = extra[i][(k + 1) % 3];
      he.push_back({std::min(a, b), std::max(a, b), uint32_t(nt + i), uint8_t(k), a < b});
    }
  std::sort(he.begin(), he.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.tri != y.tri ? x.tri < y.tri : x.k < y.k;
  });
  for (size_t i = 0; i < he.size();) {
    size_t j = i + 1;
    while (j < he.size() && he[j].lo == he[i].lo && he[j].hi == he[i].hi) ++j;
    if (j - i == 2 && he[i].forward != he[i + 1].forward) {
      m.neighbours[he[i].tri][he[i].k] = int(he[i + 1].tri);
      m.neighbours[he[i + 1].tri][he[i + 1].k] = int(he[i].tri);
    }
    i = j;
  }
  return true;
}

Accepted footprintChart(uint32_t t, double density) {
  const double leg = 1.0 / (density > 0 && std::isfinite(density) ? density : 1.0);
  Accepted a;
  a.triangles = {t};
  a.tri = {glm::uvec3(0, 1, 2)};
  a.uv = {glm::dvec2(0.0), glm::dvec2(leg, 0.0), glm::dvec2(0.0, leg)};
  return a;
}

}  // namespace radatlas::atlas
