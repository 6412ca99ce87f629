// Solve units: the elements the solver works on. An element of a triangle that needed no split
// (its longest edge is at most the element size L) is clustered with the other such elements of
// the same material, facing the same way (one of 54 normal cones), in the same cube of side L;
// every other element is a unit of its own. So a scene of a million triangles smaller than L has
// about (its area / L^2) units, not a million: one hemicube and one row per unit.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "radiosity/internal.h"

namespace radatlas::rad {

namespace {

// Normal cone: the dominant axis and sign (6 cube faces), then a 3 x 3 grid on that face.
uint32_t normalCone(glm::vec3 n) {
  const glm::vec3 a = glm::abs(n);
  int axis = a.x >= a.y && a.x >= a.z ? 0 : a.y >= a.z ? 1 : 2;
  const float m = std::max(a[axis], 1e-30f);
  const float u = n[(axis + 1) % 3] / m, v = n[(axis + 2) % 3] / m;   // in [-1, 1]
  const uint32_t iu = uint32_t(std::clamp(int((u + 1.0f) * 1.5f), 0, 2));
  const uint32_t iv = uint32_t(std::clamp(int((v + 1.0f) * 1.5f), 0, 2));
  const uint32_t face = uint32_t(2 * axis + (n[axis] < 0 ? 1 : 0));
  return face * 9 + iu * 3 + iv;
}

uint64_t unitKey(uint32_t material, glm::vec3 normal, glm::vec3 centroid, glm::vec3 bmin, float cell) {
  const glm::ivec3 c = glm::ivec3(glm::floor((centroid - bmin) / cell));
  uint64_t k = (uint64_t(uint32_t(c.x) & 0xFFFFF) << 44) | (uint64_t(uint32_t(c.y) & 0xFFFFF) << 24) |
               (uint64_t(uint32_t(c.z) & 0xFFFFF) << 4);
  // Material and cone mixed in; distinct keys that collide only merge two clusters' counts in
  // the estimate, never geometry (buildUnits compares the full tuple).
  return k ^ (uint64_t(material) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(normalCone(normal)) * 0xC2B2AE3D27D4EB4Full);
}

struct FullKey {
  uint32_t material, cone;
  glm::ivec3 cell;
  bool operator==(const FullKey& o) const { return material == o.material && cone == o.cone && cell == o.cell; }
};
struct FullKeyHash {
  size_t operator()(const FullKey& k) const {
    uint64_t h = uint64_t(k.material) * 0x9E3779B97F4A7C15ull ^ uint64_t(k.cone) * 0xC2B2AE3D27D4EB4Full;
    h ^= (uint64_t(uint32_t(k.cell.x)) << 42) ^ (uint64_t(uint32_t(k.cell.y)) << 21) ^ uint64_t(uint32_t(k.cell.z));
    h ^= h >> 29;
    return size_t(h * 0xBF58476D1CE4E5B9ull);
  }
};

}  // namespace

uint64_t countUnits(const PreparedMesh& mesh, float maxEdge, glm::vec3 bmin) {
  uint64_t n = 0;
  std::unordered_map<uint64_t, char> cells;
  cells.reserve(std::min<size_t>(mesh.triangles.size(), size_t(1) << 22));
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const glm::uvec3 tri = mesh.triangles[t];
    const glm::vec3 P0 = mesh.positions[tri.x], P1 = mesh.positions[tri.y], P2 = mesh.positions[tri.z];
    const float longest = std::max({glm::length(P1 - P0), glm::length(P2 - P1), glm::length(P0 - P2)});
    int depth = 0;
    while (depth < 12 && longest / float(1 << depth) > maxEdge * (1.0f + 1e-5f)) ++depth;
    if (depth > 0) {
      n += uint64_t(1) << (2 * depth);
      continue;
    }
    const glm::vec3 c = glm::cross(P1 - P0, P2 - P0);
    const float l = glm::length(c);
    const glm::vec3 normal = l > 0 ? c / l : glm::vec3(0, 0, 1);
    cells.emplace(unitKey(mesh.triangleMaterial[t], normal, (P0 + P1 + P2) / 3.0f, bmin, maxEdge), 0);
  }
  return n + cells.size();
}

Units buildUnits(const ElementSet& set, float maxEdge, glm::vec3 bmin) {
  Units u;
  const size_t n = set.size();
  u.of.resize(n);
  std::unordered_map<FullKey, uint32_t, FullKeyHash> index;
  for (size_t e = 0; e < n; ++e) {
    uint32_t id;
    if (set.level[e] == 0 && set.area[e] > 0) {
      const FullKey k{set.material[e], normalCone(set.normal[e]),
                      glm::ivec3(glm::floor((set.centroid[e] - bmin) / maxEdge))};
      auto [it, fresh] = index.emplace(k, uint32_t(u.area.size()));
      id = it->second;
      if (fresh) {
        u.area.push_back(0);
        u.material.push_back(set.material[e]);
      }
    } else {
      id = uint32_t(u.area.size());
      u.area.push_back(0);
      u.material.push_back(set.material[e]);
    }
    u.of[e] = id;
    u.area[id] += set.area[e];
  }
  const size_t m = u.area.size();
  u.trivial = m == n;
  // Representative: the member whose centroid is nearest the unit's area-weighted centroid
  // (lowest index on ties), so the hemicube sits on the surface, inside the cluster.
  std::vector<glm::dvec3> centre(m, glm::dvec3(0));
  for (size_t e = 0; e < n; ++e) centre[u.of[e]] += double(set.area[e]) * glm::dvec3(set.centroid[e]);
  for (size_t k = 0; k < m; ++k)
    if (u.area[k] > 0) centre[k] /= double(u.area[k]);
  u.rep.assign(m, ~0u);
  std::vector<double> best(m, 1e300);
  for (size_t e = 0; e < n; ++e) {
    const uint32_t k = u.of[e];
    const double d = glm::length(glm::dvec3(set.centroid[e]) - centre[k]);
    if (d < best[k]) {
      best[k] = d;
      u.rep[k] = uint32_t(e);
    }
  }
  return u;
}

FormFactorRows aggregateColumns(const FormFactorRows& rows, const Units& units) {
  if (units.trivial) return rows;
  FormFactorRows out;
  out.sky = rows.sky;
  out.rowStart.reserve(rows.rowStart.size());
  std::vector<std::pair<uint32_t, float>> entries;
  for (size_t r = 0; r < rows.rows(); ++r) {
    entries.clear();
    for (uint64_t k = rows.rowStart[r]; k < rows.rowStart[r + 1]; ++k)
      entries.emplace_back(units.of[rows.col[k]], rows.value[k]);
    // Sorted by unit, then by the element order the row had: sums in a fixed order.
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (size_t k = 0; k < entries.size();) {
      const uint32_t c = entries[k].first;
      float s = 0;
      for (; k < entries.size() && entries[k].first == c; ++k) s += entries[k].second;
      out.col.push_back(c);
      out.value.push_back(s);
    }
    out.rowStart.push_back(out.col.size());
  }
  return out;
}

}  // namespace radatlas::rad
