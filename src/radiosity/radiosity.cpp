// solveRadiosity: elements, shadow-border refinement, form-factor rows (GPU hemicubes or Embree),
// Jacobi gathering for every light group at once, radiosity-driven refinement, and the vertex
// averaging that gives the corner irradiance the lightmap stage splats.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <unordered_map>

#include "core/timer.h"
#include "radiosity/internal.h"
#include "radiosity/punctual.h"

namespace radatlas {

using namespace rad;

namespace {


float luminance(glm::vec3 c) { return (c.x + c.y + c.z) / 3.0f; }

void validate(const Scene& scene, const PreparedMesh& mesh, const RadiosityOptions& o) {
  const std::string where = "radiosity: ";
  auto bad = [&](const std::string& what) { throw Error(where + what); };
  if (!(o.maxElementSize >= 0) || !std::isfinite(o.maxElementSize)) bad("maxElementSize must be >= 0");
  if (!(o.texelSize >= 0) || !std::isfinite(o.texelSize)) bad("texelSize must be >= 0");
  if (!(o.elementTexels >= 0) || !std::isfinite(o.elementTexels)) bad("elementTexels must be >= 0");
  if (o.elementBudget == 0) bad("elementBudget must be > 0");
  if (!(o.uniformBudgetShare > 0 && o.uniformBudgetShare <= 1)) bad("uniformBudgetShare must be in (0, 1]");
  if (!(o.refineThreshold > 0)) bad("refineThreshold must be > 0");
  if (!(o.refineFraction >= 0 && o.refineFraction <= 1)) bad("refineFraction must be in [0, 1]");
  if (o.hemicubeResolution < 8 || o.hemicubeResolution > 4096 || o.hemicubeResolution % 2)
    bad("hemicubeResolution must be even, 8..4096 (got " + std::to_string(o.hemicubeResolution) + ")");
  if (o.refineHemicubeResolution != 0 &&
      (o.refineHemicubeResolution < 8 || o.refineHemicubeResolution > 4096 || o.refineHemicubeResolution % 2))
    bad("refineHemicubeResolution must be 0 or even, 8..4096 (got " + std::to_string(o.refineHemicubeResolution) + ")");
  if (!(o.tolerance > 0 && o.tolerance <= 1)) bad("tolerance must be in (0, 1]");
  if (o.maxIterations == 0) bad("maxIterations must be > 0");
  if (!(o.ambient >= 0 && o.ambient <= 1)) bad("ambient must be in [0, 1]");
  if (!(o.creaseAngleDegrees >= 0 && o.creaseAngleDegrees <= 180)) bad("creaseAngleDegrees must be in [0, 180]");
  const size_t nt = mesh.triangles.size();
  checkPreparedMesh(mesh, "radiosity", false);  // vertex indices, per-triangle array sizes
  if (mesh.triangleMaterial.size() != nt) bad("mesh has " + std::to_string(mesh.triangleMaterial.size()) +
                                              " triangle materials for " + std::to_string(nt) + " triangles");
  for (size_t t = 0; t < nt; ++t) {
    if (mesh.triangleMaterial[t] >= scene.materials.size())
      bad("triangle " + std::to_string(t) + " has material " + std::to_string(mesh.triangleMaterial[t]) + " of " +
          std::to_string(scene.materials.size()));
  }
  for (const glm::vec3& p : mesh.positions)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) bad("mesh has a non-finite position");
  // Values a scene built in code may hold that no importer lets through: a NaN emission read as
  // no emitter, a NaN light position as no light, both without a word.
  auto good = [](glm::vec3 v) { return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x <= 3.4e38f && v.y <= 3.4e38f && v.z <= 3.4e38f; };
  for (size_t m = 0; m < scene.materials.size(); ++m) {
    const Material& mat = scene.materials[m];
    const std::string name = "material " + std::to_string(m) + " ('" + mat.name + "')";
    if (!good(mat.albedo)) bad(name + " has a negative or non-finite albedo");
    if (!good(mat.emission)) bad(name + " has a negative or non-finite emission");
    if (!(mat.opacity >= 0 && mat.opacity <= 1)) bad(name + " has an opacity outside [0, 1]");
    for (const int tex : {mat.albedoTexture, mat.emissionTexture})
      if (tex >= 0 && size_t(tex) >= scene.textures.size())
        bad(name + " refers to texture " + std::to_string(tex) + " of " + std::to_string(scene.textures.size()));
  }
  if (!good(scene.sky)) bad("Scene::sky is negative or not finite");
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& l = scene.lights[i];
    const std::string name = "light " + std::to_string(i) + " ('" + l.name + "')";
    if (!std::isfinite(l.intensity) || l.intensity < 0) bad(name + " has a bad intensity");
    if (!good(l.color)) bad(name + " has a negative or non-finite color");
    if (l.type != Light::Type::Directional &&
        !(std::isfinite(l.position.x) && std::isfinite(l.position.y) && std::isfinite(l.position.z)))
      bad(name + " has a non-finite position");
    if (l.type != Light::Type::Point && !(glm::length(l.direction) > 0 && std::isfinite(glm::length(l.direction))))
      bad(name + " has no direction");
    if (l.type == Light::Type::Spot && !(l.innerConeAngle >= 0 && l.innerConeAngle <= l.outerConeAngle))
      bad(name + " has an inner cone wider than its outer cone");
  }
}

struct DirectLight {
  // [g][i] for elements, [g][3i+k] for corners.
  std::vector<std::vector<glm::vec3>> element, corner, centroid;
  /// Per element: some light is visible at one of its sample points and occluded at another
  /// (a shadow border crosses it).
  std::vector<uint8_t> shadowBorder;
};

DirectLight computeDirect(const ElementSet& set, const Punctual& P, unsigned threads) {
  const size_t n = set.size(), G = P.groups;
  DirectLight d;
  d.element.assign(G, std::vector<glm::vec3>(n, glm::vec3(0)));
  d.corner.assign(G, std::vector<glm::vec3>(3 * n, glm::vec3(0)));
  d.centroid.assign(G, std::vector<glm::vec3>(n, glm::vec3(0)));
  d.shadowBorder.assign(n, 0);
  if (P.scene.lights.empty()) return d;
  parallelFor(n, threads, [&](size_t i) {
    std::vector<glm::vec3> v(4 * G);
    uint64_t visible = 0, blocked = 0;
    // A corner on a border of its surface may lie in another surface's plane (the floor's corner
    // at a wall, the wall's top edge at the ceiling): a shadow ray from there, lifted along the
    // normal only, starts on that wall and leaves through it (a closed room was lit by the sun
    // outside, and its reflection spread the light over every wall). The corner is evaluated a
    // shadow offset inside its element instead.
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 c = set.corners[i][k], toCentre = set.centroid[i] - c;
      const float l = glm::length(toCentre);
      const glm::vec3 q = l > 2.0f * P.eps ? c + toCentre * (P.eps / l) : c;
      P.at(q, set.normal[i], &v[k * G], &visible, &blocked);
    }
    P.at(set.centroid[i], set.normal[i], &v[3 * G], &visible, &blocked);
    d.shadowBorder[i] = (visible & blocked) != 0;
    for (size_t g = 0; g < G; ++g) {
      for (int k = 0; k < 3; ++k) d.corner[g][3 * i + k] = v[k * G + g];
      d.centroid[g][i] = v[3 * G + g];
      // Quadrature over the element: corners and centroid (exact for linear variation).
      d.element[g][i] = (v[g] + v[G + g] + v[2 * G + g] + 3.0f * v[3 * G + g]) / 6.0f;
    }
  });
  return d;
}

// Per element: geometry cuts through it (a wall standing on or through a floor, a leg on it): a
// segment between two of its sample points (the corners a shadow offset inside the element, and
// the centroid, each lifted a shadow offset along the normal), both in the open, is blocked. One
// value per element, seen from its centroid, cannot stand for both sides of such a cut: a floor
// element under an outer wall carried the sky it sees outside into the room.
std::vector<uint8_t> occluderBorders(const ElementSet& set, const RayScene& rays, float eps, unsigned threads) {
  const size_t n = set.size();
  std::vector<uint8_t> out(n, 0);
  parallelFor(n, threads, [&](size_t i) {
    if (!(set.area[i] > 0)) return;
    glm::vec3 p[4];
    const glm::vec3 lift = eps * set.normal[i];
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 c = set.corners[i][k], toCentre = set.centroid[i] - c;
      const float l = glm::length(toCentre);
      p[k] = (l > 2.0f * eps ? c + toCentre * (eps / l) : c) + lift;
    }
    p[3] = set.centroid[i] + lift;
    static constexpr int kPairs[6][2] = {{3, 0}, {3, 1}, {3, 2}, {0, 1}, {1, 2}, {2, 0}};
    for (const auto& pr : kPairs) {
      const glm::vec3 d = p[pr[1]] - p[pr[0]];
      const float l = glm::length(d);
      if (!(l > 0)) continue;
      // Both ends must be in the open: a segment that first meets a back face starts inside a
      // solid (a wall's face below the floor, inside the slab), where no light is to carry.
      const RayScene::Hit a = rays.intersectHit(p[pr[0]], d / l, 0.0f, l);
      if (a.id == RayScene::kMiss || a.id == RayScene::kBack) continue;
      const RayScene::Hit b = rays.intersectHit(p[pr[1]], -d / l, 0.0f, l);
      if (b.id == RayScene::kMiss || b.id == RayScene::kBack) continue;
      out[i] = 1;
      return;
    }
  });
  return out;
}

// Corner clusters: element corners at the same 3D point (within tol), found by a grid hash.
// Returns per corner (3i+k) the sorted list index range into `members`.
struct CornerClusters {
  std::vector<uint32_t> members;          // corner ids grouped by cluster, ascending within
  std::vector<uint32_t> clusterStart{0};  // per cluster
  std::vector<uint32_t> clusterOf;        // per corner
  // Per cluster k, size s: s x s flags from pairOffset[k], row a (member a), column b: 1 when the
  // elements of members a and b lie on two sides of geometry (separatedCorners); empty: none.
  std::vector<uint8_t> apart;
  std::vector<size_t> pairOffset;
};

CornerClusters clusterCorners(const ElementSet& set, float tol, glm::vec3 bmin) {
  const size_t m = 3 * set.size();
  std::vector<uint32_t> parent(m);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  const float cell = 4 * tol;
  auto keyOf = [&](glm::ivec3 c) {
    return (uint64_t(uint32_t(c.x) & 0x1FFFFF) << 42) | (uint64_t(uint32_t(c.y) & 0x1FFFFF) << 21) |
           uint64_t(uint32_t(c.z) & 0x1FFFFF);
  };
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  grid.reserve(m);
  auto cellOf = [&](glm::vec3 p) { return glm::ivec3(glm::floor((p - bmin) / cell)); };
  auto posOf = [&](uint32_t c) { return set.corners[c / 3][c % 3]; };
  for (uint32_t c = 0; c < m; ++c) grid[keyOf(cellOf(posOf(c)))].push_back(c);
  for (uint32_t c = 0; c < m; ++c) {
    const glm::vec3 p = posOf(c);
    const glm::ivec3 cc = cellOf(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = grid.find(keyOf(cc + glm::ivec3(dx, dy, dz)));
          if (it == grid.end()) continue;
          for (uint32_t o : it->second) {
            if (o <= c) continue;
            if (glm::length(posOf(o) - p) <= tol) {
              uint32_t a = find(c), b = find(o);
              if (a != b) parent[std::max(a, b)] = std::min(a, b);
            }
          }
        }
  }
  CornerClusters out;
  out.clusterOf.resize(m);
  std::vector<uint32_t> rootIndex(m, ~0u), counts;
  for (uint32_t c = 0; c < m; ++c) {
    const uint32_t r = find(c);
    if (rootIndex[r] == ~0u) {
      rootIndex[r] = uint32_t(counts.size());
      counts.push_back(0);
    }
    out.clusterOf[c] = rootIndex[r];
    counts[rootIndex[r]]++;
  }
  out.clusterStart.resize(counts.size() + 1, 0);
  for (size_t k = 0; k < counts.size(); ++k) out.clusterStart[k + 1] = out.clusterStart[k] + counts[k];
  out.members.resize(m);
  std::vector<uint32_t> fill(out.clusterStart.begin(), out.clusterStart.end() - 1);
  for (uint32_t c = 0; c < m; ++c) out.members[fill[out.clusterOf[c]]++] = c;
  return out;
}

// Marks the pairs of elements at one corner whose centroids, lifted a shadow offset along their
// normals, do not see each other: a wall standing through a floor slab has floor elements on both
// sides of it whose corners meet under the wall, and averaging them there carried the light of
// one side into the other (closed room under a sky: the floor inside at 0.17 x L_sky by the wall).
void separatedCorners(const ElementSet& set, CornerClusters& cl, const RayScene& rays, float eps, unsigned threads) {
  const size_t K = cl.clusterStart.size() - 1;
  cl.pairOffset.assign(K + 1, 0);
  for (size_t k = 0; k < K; ++k) {
    const size_t n = cl.clusterStart[k + 1] - cl.clusterStart[k];
    cl.pairOffset[k + 1] = cl.pairOffset[k] + n * n;
  }
  cl.apart.assign(cl.pairOffset[K], 0);
  parallelFor(K, threads, [&](size_t k) {
    const uint32_t s0 = cl.clusterStart[k], n = cl.clusterStart[k + 1] - s0;
    if (n < 2) return;
    for (uint32_t a = 0; a < n; ++a)
      for (uint32_t b = a + 1; b < n; ++b) {
        const uint32_t ea = cl.members[s0 + a] / 3, eb = cl.members[s0 + b] / 3;
        if (ea == eb) continue;
        const glm::vec3 pa = set.centroid[ea] + eps * set.normal[ea], pb = set.centroid[eb] + eps * set.normal[eb];
        const glm::vec3 d = pb - pa;
        const float l = glm::length(d);
        if (!(l > 0) || !rays.occluded(pa, d / l, 0.0f, l)) continue;
        cl.apart[cl.pairOffset[k] + size_t(a) * n + b] = cl.apart[cl.pairOffset[k] + size_t(b) * n + a] = 1;
      }
  });
}

// Per corner: the area-weighted average of `elementValue` over the elements at the same point
// with the same material and a normal within the crease angle, plus the corner's own `cornerExtra`.
std::vector<glm::vec3> averageCorners(const ElementSet& set, const CornerClusters& cl, float cosCrease,
                                      const std::vector<glm::vec3>& elementValue,
                                      const std::vector<glm::vec3>* cornerExtra) {
  const size_t m = 3 * set.size();
  std::vector<glm::vec3> out(m);
  for (size_t k = 0; k + 1 < cl.clusterStart.size(); ++k) {
    for (uint32_t a = cl.clusterStart[k]; a < cl.clusterStart[k + 1]; ++a) {
      const uint32_t c = cl.members[a], ec = c / 3;
      glm::dvec3 sum(0);
      double w = 0;
      const size_t n = cl.clusterStart[k + 1] - cl.clusterStart[k];
      for (uint32_t b = cl.clusterStart[k]; b < cl.clusterStart[k + 1]; ++b) {
        const uint32_t o = cl.members[b], eo = o / 3;
        if (set.material[eo] != set.material[ec] || glm::dot(set.normal[eo], set.normal[ec]) < cosCrease) continue;
        if (!cl.apart.empty() &&
            cl.apart[cl.pairOffset[k] + size_t(a - cl.clusterStart[k]) * n + (b - cl.clusterStart[k])])
          continue;
        const double wa = std::max(double(set.area[eo]), 1e-30);
        glm::vec3 v = elementValue[eo];
        if (cornerExtra) v += (*cornerExtra)[o];
        sum += wa * glm::dvec3(v);
        w += wa;
      }
      out[c] = glm::vec3(sum / w);
    }
  }
  return out;
}

// Hanging (T-) vertices: a corner of a finer element lying inside an edge of a coarser element of
// the same smooth region. The coarse element interpolates linearly along that edge, so unless the
// fine corners take exactly that interpolated value the lightmap's illumination triangles do not
// meet (saw-tooth seams along refinement borders). Anchoring sets every compatible corner at a
// hanging vertex to the coarse edge's linear interpolation. Edges are visited longest first, and
// each edge recursively through its dyadic midpoints, so chains of levels (a hanging vertex whose
// coarse edge ends at another hanging vertex) take values already anchored. Midpoint subdivision
// puts every finer vertex of a conforming neighbour on the dyadic points of the shared edge, and a
// finer partition of an edge always includes its midpoint: recursion stops at the first midpoint
// with no compatible corner. Returns the number of corners changed. Cost: O(3n log n + hits).
size_t anchorHangingVertices(const ElementSet& set, const CornerClusters& cl, float cosCrease, float tol,
                             glm::vec3 bmin, std::vector<glm::vec3>& value) {
  const size_t n = set.size();
  if (n == 0 || cl.clusterStart.size() < 2) return 0;
  const float cell = 4 * tol;
  auto keyOf = [&](glm::ivec3 c) {
    return (uint64_t(uint32_t(c.x) & 0x1FFFFF) << 42) | (uint64_t(uint32_t(c.y) & 0x1FFFFF) << 21) |
           uint64_t(uint32_t(c.z) & 0x1FFFFF);
  };
  auto cellOf = [&](glm::vec3 p) { return glm::ivec3(glm::floor((p - bmin) / cell)); };
  auto posOf = [&](uint32_t c) { return set.corners[c / 3][c % 3]; };
  const size_t clusters = cl.clusterStart.size() - 1;
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  grid.reserve(clusters);
  for (uint32_t k = 0; k < clusters; ++k) grid[keyOf(cellOf(posOf(cl.members[cl.clusterStart[k]])))].push_back(k);
  // Nearest cluster within tol of p (lowest index on ties, so the result is order-independent).
  auto clusterAt = [&](glm::vec3 p) -> uint32_t {
    const glm::ivec3 cc = cellOf(p);
    uint32_t best = ~0u;
    float bestD = tol;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = grid.find(keyOf(cc + glm::ivec3(dx, dy, dz)));
          if (it == grid.end()) continue;
          for (uint32_t k : it->second) {
            const float d = glm::length(posOf(cl.members[cl.clusterStart[k]]) - p);
            if (d < bestD || (d == bestD && k < best)) {
              bestD = d;
              best = k;
            }
          }
        }
    return best;
  };
  std::vector<std::pair<float, uint32_t>> edges;   // (-length^2, 3i+k): edge k from corner k to k+1
  edges.reserve(3 * n);
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t k = 0; k < 3; ++k) {
      const glm::vec3 d = set.corners[i][(k + 1) % 3] - set.corners[i][k];
      if (set.area[i] > 0) edges.push_back({-glm::dot(d, d), 3 * i + k});
    }
  std::sort(edges.begin(), edges.end());
  size_t changed = 0;
  struct Seg {
    glm::vec3 a, b, va, vb;
    int depth;
  };
  std::vector<Seg> stack;
  for (const auto& [negLen, id] : edges) {
    const uint32_t i = id / 3, k = id % 3, k1 = (k + 1) % 3;
    stack.clear();
    stack.push_back({set.corners[i][k], set.corners[i][k1], value[3 * i + k], value[3 * i + k1], 0});
    while (!stack.empty()) {
      const Seg s = stack.back();
      stack.pop_back();
      const glm::vec3 m = 0.5f * (s.a + s.b);
      if (glm::length(s.b - s.a) <= 4 * tol) continue;
      const uint32_t c = clusterAt(m);
      if (c == ~0u) continue;
      const glm::vec3 vm = 0.5f * (s.va + s.vb);
      bool any = false;
      for (uint32_t a = cl.clusterStart[c]; a < cl.clusterStart[c + 1]; ++a) {
        const uint32_t o = cl.members[a], eo = o / 3;
        if (eo == i || set.material[eo] != set.material[i] || glm::dot(set.normal[eo], set.normal[i]) < cosCrease)
          continue;
        any = true;
        if (value[o] != vm) ++changed;
        value[o] = vm;
      }
      if (!any || s.depth >= 48) continue;
      stack.push_back({m, s.b, vm, s.vb, s.depth + 1});
      stack.push_back({s.a, m, s.va, vm, s.depth + 1});
    }
  }
  return changed;
}

struct Solver {
  gpu::Context& gpu;
  const Scene& scene;
  const PreparedMesh& mesh;
  const RadiosityOptions& o;
  const Progress& progress;
  std::vector<std::string> groupNames;
  std::vector<int> lightGroup;
  int skyGroup = -1;
  bool gpuVisibility = true, gpuSolver = true;
  float diag = 1, eps = 1e-5f;
  glm::vec3 bmin{0};
  HemicubeParams hp, hpRefine;
  double hemicubePixels = 0;
  RadiosityReport rep;
  ElementSet set;
  Units units;                      // what the solve works on (units.cpp)
  float unitSize = 0;
  std::unique_ptr<RayScene> rays;
  std::vector<glm::vec3> rhoOfMaterial;   // albedo x texture mean (albedo.cpp)

  Solver(gpu::Context& g, const Scene& s, const PreparedMesh& m, const RadiosityOptions& opt, const Progress& p)
      : gpu(g), scene(s), mesh(m), o(opt), progress(p) {}

  size_t groups() const { return groupNames.size(); }

  Punctual punctual() const {
    return Punctual{scene, *rays, lightGroup, groups(), eps, o.exactLights, o.lightSamples};
  }

  // Rows of the units `which` (unit ids; the same as element ids when units are trivial): the
  // hemicube of each unit's representative element, columns summed per unit.
  FormFactorRows formFactors(const std::vector<uint32_t>& which, const HemicubeParams& p) {
    const auto t0 = Clock::now();
    std::vector<uint32_t> eyes(which.size());
    for (size_t k = 0; k < which.size(); ++k) eyes[k] = units.trivial ? which[k] : units.rep[which[k]];
    FormFactorRows r;
    if (gpuVisibility) {
      GpuHemicubes gh(gpu, set, p);
      r = gh.rows(eyes);
    } else {
      r = hemicubeRowsCpu(set, *rays, eyes, p);
    }
    r = aggregateColumns(r, units);
    rep.secondsFormFactors += since(t0);
    rep.hemicubes += which.size();
    hemicubePixels += double(which.size()) * 3.0 * p.resolution * p.resolution;
    return r;
  }

  // Which materials let light through and on how many triangles: a model whose exporter wrote
  // "d 0" for opaque (or an alpha it did not mean) would otherwise leak light without a word.
  std::string seeThroughWarning() const {
    std::vector<size_t> tris(scene.materials.size(), 0);
    for (uint32_t m : mesh.triangleMaterial)
      if (m < tris.size()) ++tris[m];
    std::string names;
    size_t count = 0, listed = 0, total = 0;
    for (size_t m = 0; m < tris.size(); ++m) {
      if (!set.seeThroughMaterial[m] || tris[m] == 0) continue;
      ++count;
      total += tris[m];
      if (listed < 5) names += (listed++ ? ", '" : "'") + scene.materials[m].name + "'";
    }
    if (total == 0) return "";
    if (count > listed) names += " and " + std::to_string(count - listed) + " more";
    return "radiosity: " + std::to_string(total) + " triangles of " + std::to_string(count) + " material" +
           (count == 1 ? " " : "s ") + names + " let light through (opacity under " +
           std::to_string(kSeeThroughOpacity).substr(0, 3) +
           ": MTL d, glTF alpha under alphaMode BLEND or transmission); set their opacity to 1 where they are not glass";
  }

  void rebuildRays() {
    const auto t0 = Clock::now();
    rays = std::make_unique<RayScene>(set);
    rep.secondsElements += since(t0);
  }

  // Splits the marked elements; returns the per-old-element first new index.
  std::vector<uint32_t> split(const std::vector<uint8_t>& mark) {
    const auto t0 = Clock::now();
    const size_t before = set.size();
    auto first = splitElements(mesh, set, mark);
    rep.refinedElements += (set.size() - before) / 3;
    rep.secondsElements += since(t0);
    rebuildRays();
    return first;
  }

  // total: the units now (splitting an element adds 3 units, 4 when it leaves a cluster).
  std::vector<uint8_t> budgetMarks(const std::vector<float>& contrast, float threshold, float fraction = 1.0f,
                                   size_t total = ~size_t(0)) {
    std::vector<uint32_t> cand;
    for (uint32_t i = 0; i < contrast.size(); ++i)
      if (contrast[i] > threshold && set.area[i] > 0) cand.push_back(i);
    std::stable_sort(cand.begin(), cand.end(), [&](uint32_t a, uint32_t b) { return contrast[a] > contrast[b]; });
    std::vector<uint8_t> mark(set.size(), 0);
    if (total == ~size_t(0)) total = set.size();
    const size_t cap = size_t(std::ceil(double(fraction) * double(set.size())));
    if (cand.size() > cap) cand.resize(cap);
    for (uint32_t i : cand) {
      if (total + 3 > o.elementBudget) break;
      mark[i] = 1;
      total += 3;
    }
    return mark;
  }

  RadiosityResult run() {
    const auto tStart = Clock::now();
    validate(scene, mesh, o);
    groupNames = lightGroups(scene);
    const bool dark = groupNames.empty();
    if (dark) groupNames = {"default"};
    auto groupIndex = [&](const std::string& name) {
      return int(std::lower_bound(groupNames.begin(), groupNames.end(), name) - groupNames.begin());
    };
    lightGroup.assign(scene.lights.size(), -1);
    for (size_t l = 0; l < scene.lights.size(); ++l) {
      const Light& L = scene.lights[l];
      if (!dark && L.intensity > 0 && (L.color.x > 0 || L.color.y > 0 || L.color.z > 0))
        lightGroup[l] = groupIndex(L.group);
    }
    const bool hasSky = scene.sky.x > 0 || scene.sky.y > 0 || scene.sky.z > 0;
    if (hasSky && !dark) skyGroup = groupIndex("sky");

    // Scale: the bounding box of the mesh.
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const glm::uvec3& t : mesh.triangles)
      for (int k = 0; k < 3; ++k) {
        lo = glm::min(lo, mesh.positions[t[k]]);
        hi = glm::max(hi, mesh.positions[t[k]]);
      }
    if (mesh.triangles.empty()) lo = hi = glm::vec3(0);
    bmin = lo;
    diag = std::max(glm::length(hi - lo), 1e-12f);
    eps = 1e-5f * diag;
    hp.resolution = o.hemicubeResolution;
    hp.eyeOffset = 1e-5f * diag;
    hp.nearPlane = 2e-5f * diag;
    hp.farPlane = 4.0f * diag;
    hp.threads = o.threads;
    hpRefine = hp;
    hpRefine.resolution = o.refineHemicubeResolution ? o.refineHemicubeResolution
                                                     : std::max(8u, o.hemicubeResolution / 4 * 2);
    gpuVisibility = o.useGpuVisibility && !(o.pickVisibilityByDevice && gpu.info().type == "cpu");
    rep.visibility = gpuVisibility ? "gpu raster" : "embree rays";
    gpuSolver = o.useGpuSolver && !(o.pickSolverByDevice && gpu.info().type == "cpu");
    rep.solver = gpuSolver ? "gpu jacobi" : "cpu jacobi";

    float maxEdge = o.maxElementSize;
    if (maxEdge <= 0) {
      // Asked (elementTexels) or, by default, the finest size the budget affords: from diag / 64
      // up. A lightmap texel is far finer than a hemicube per element can afford, so the uniform
      // level is kept within uniformBudgetShare of the budget (the rest is for refinement where it
      // matters; with the final gather, which needs no refinement, most of it). Units, not
      // triangles, are counted: triangles smaller than the element size are clustered.
      const bool asked = o.texelSize > 0 && o.elementTexels > 0;
      maxEdge = asked ? o.texelSize * o.elementTexels : diag / 64.0f;
      const float start = asked ? maxEdge : diag / 8.0f;   // coarser than this is reported
      const uint64_t cap = std::max<uint64_t>(1, uint64_t(double(o.elementBudget) * o.uniformBudgetShare));
      for (int guard = 0; guard < 64; ++guard) {
        const uint64_t count = countUnits(mesh, maxEdge, bmin);
        if (count <= cap) break;
        maxEdge *= 2;
      }
      rep.elementSizeCoarsened = maxEdge > start * (1.0f + 1e-6f);
      if (rep.elementSizeCoarsened && asked)
        rep.warnings.push_back("radiosity: element size " + std::to_string(maxEdge) + " instead of " +
                               std::to_string(start) + " asked by RadiosityOptions::elementTexels, to keep the uniform level within "
                               "RadiosityOptions::elementBudget * uniformBudgetShare = " +
                               std::to_string(cap) + " units (raise RadiosityOptions::elementBudget)");
    }
    rep.elementSize = maxEdge;
    unitSize = maxEdge;
    // An explicit size over the budget is refused from the count (one pass over the triangles),
    // before the elements are built: 1e-4 in a 1 m room took 7.8 GB before the check below ran.
    if (o.maxElementSize > 0) {
      const uint64_t count = countUnits(mesh, maxEdge, bmin);
      if (count > o.elementBudget)
        throw Error("radiosity: about " + std::to_string(count) + " elements at RadiosityOptions::maxElementSize " +
                    std::to_string(maxEdge) + " exceed RadiosityOptions::elementBudget " + std::to_string(o.elementBudget) +
                    " (raise RadiosityOptions::maxElementSize or RadiosityOptions::elementBudget)");
    }

    // The reflectance light bounces with: each material's colour times its texture's mean.
    {
      const std::vector<glm::vec3> means = textureMeans(scene);
      rhoOfMaterial = reflectance(scene, means);
      for (const Material& m : scene.materials)
        if (m.albedoTexture >= 0 && size_t(m.albedoTexture) < means.size() && means[size_t(m.albedoTexture)].x < 0)
          rep.warnings.push_back("radiosity: material '" + m.name + "': its base-colour texture cannot be read or "
                                 "decoded; light bounces off it with the material's colour alone");
    }

    // ---- elements, then hard-shadow refinement (punctual lights only: they are known exactly).
    auto t0 = Clock::now();
    set = buildElements(mesh, maxEdge);
    set.seeThroughMaterial = seeThroughMaterials(scene);
    if (!set.seeThroughMaterial.empty())
      if (std::string w = seeThroughWarning(); !w.empty()) rep.warnings.push_back(w);
    units = buildUnits(set, maxEdge, bmin);
    if (units.size() > o.elementBudget)
      throw Error("radiosity: " + std::to_string(units.size()) + " elements before refinement exceed RadiosityOptions::elementBudget " +
                  std::to_string(o.elementBudget) +
                  " (raise RadiosityOptions::elementTexels / maxElementSize, or RadiosityOptions::elementBudget)");
    rep.secondsElements += since(t0);
    rebuildRays();
    report(progress, "radiosity: elements", 0.05);
    // ---- elements cut by geometry (walls through slabs, legs on floors): split first, so that
    // neither side's light is carried to the other by one element (occluderRefineLevels).
    if (!dark) {
      const size_t budget = std::min<size_t>(o.elementBudget, units.size() + size_t(double(o.elementBudget) * o.uniformBudgetShare));
      for (uint32_t level = 0; level < o.occluderRefineLevels; ++level) {
        t0 = Clock::now();
        const std::vector<uint8_t> cut = occluderBorders(set, *rays, eps, o.threads);
        rep.secondsElements += since(t0);
        // A level is split whole or not at all: a part of it, in triangle order, refined the
        // first objects of the file and left the others as they were.
        const size_t count = size_t(std::count(cut.begin(), cut.end(), 1));
        if (count == 0 || units.size() + 4 * count > budget) break;
        split(cut);
        units = buildUnits(set, maxEdge, bmin);
      }
    }
    DirectLight direct;
    for (uint32_t level = 0;; ++level) {
      t0 = Clock::now();
      direct = computeDirect(set, punctual(), o.threads);
      rep.secondsDirect += since(t0);
      if (level >= o.shadowRefineLevels || scene.lights.empty()) break;
      // Only shadow borders: smooth falloff (1/d^2, cosine, cones) is carried by the exact
      // corner values and linear interpolation; a visibility change inside an element is not.
      std::vector<float> contrast(set.size(), 0);
      for (size_t i = 0; i < set.size(); ++i) contrast[i] = direct.shadowBorder[i] ? 1.0f : 0.0f;
      auto mark = budgetMarks(contrast, 0.5f, 1.0f, units.size());
      if (std::find(mark.begin(), mark.end(), 1) == mark.end()) break;
      split(mark);
      units = buildUnits(set, maxEdge, bmin);
    }
    report(progress, "radiosity: direct light", 0.15);

    // ---- form factors and the solve, then radiosity-driven refinement passes.
    std::vector<uint32_t> all(units.size());
    std::iota(all.begin(), all.end(), 0u);
    FormFactorRows F;
    JacobiResult J;
    if (dark) {
      // Nothing emits: every value is 0, no form factor can change that.
      rep.warnings.push_back("radiosity: the scene has no emitting material, light or sky; the lightmaps are black "
                             "(form factors skipped)");
      F.rowStart.assign(units.size() + 1, 0);
      F.sky.assign(units.size(), 0.0f);
      J.B.assign(groups(), std::vector<glm::vec3>(units.size(), glm::vec3(0)));
      J.H = J.B;
      J.groupResiduals.assign(groups(), {});
    } else {
      F = formFactors(all, hp);
      report(progress, "radiosity: form factors", 0.6);
      J = solve(F, direct);
    }
    // Refinement splits elements and remaps rows element by element: it runs where every unit is
    // one element. Clusters of small triangles are already finer than the solution needs.
    const uint32_t passes = units.trivial && !dark ? o.refinePasses : 0;
    if (!units.trivial && !dark && o.refinePasses > 0)
      rep.warnings.push_back("radiosity: " + std::to_string(set.size()) + " elements clustered into " +
                             std::to_string(units.size()) + " units (triangles smaller than the element size); "
                             "RadiosityOptions::refinePasses skipped, the lightmap's final gather resolves detail at texel size");
    for (uint32_t pass = 0; pass < passes; ++pass) {
      t0 = Clock::now();
      const CornerClusters cl = clusterCorners(set, 1e-6f * diag, bmin);
      const float cosCrease = std::cos(o.creaseAngleDegrees * float(M_PI) / 180.0f);
      // Indirect + sky irradiance (the parts that are piecewise constant per element).
      std::vector<glm::vec3> ind(set.size(), glm::vec3(0));
      for (size_t g = 0; g < groups(); ++g)
        for (size_t i = 0; i < set.size(); ++i) ind[i] += J.H[g][i] - punctualElement(direct, g, i);
      const std::vector<glm::vec3> corner = averageCorners(set, cl, cosCrease, ind, nullptr);
      double meanNum = 0, meanDen = 0;
      for (size_t i = 0; i < set.size(); ++i) {
        meanNum += double(set.area[i]) * luminance(ind[i]);
        meanDen += set.area[i];
      }
      const float mean = meanDen > 0 ? float(meanNum / meanDen) : 0.0f;
      std::vector<float> contrast(set.size(), 0);
      for (size_t i = 0; i < set.size(); ++i) {
        const float v = luminance(ind[i]);
        float dmax = 0, cmax = v;
        for (int k = 0; k < 3; ++k) {
          const float c = luminance(corner[3 * i + k]);
          dmax = std::max(dmax, std::abs(c - v));
          cmax = std::max(cmax, c);
        }
        // Relative to the local level where it is bright, to the scene's mean where it is dark:
        // dim corners are not refined for changes nobody sees.
        contrast[i] = dmax / std::max({cmax, mean, 1e-30f});
      }
      auto mark = budgetMarks(contrast, o.refineThreshold, o.refineFraction);
      rep.secondsElements += since(t0);
      if (std::find(mark.begin(), mark.end(), 1) == mark.end()) break;
      const size_t oldN = set.size();
      const std::vector<uint32_t> first = split(mark);
      units = buildUnits(set, unitSize, bmin);
      t0 = Clock::now();
      direct = computeDirect(set, punctual(), o.threads);
      rep.secondsDirect += since(t0);
      // New rows for the children; the rows of unsplit elements keep their form factors, a
      // split column shared equally by its 4 children (midpoint children have equal areas).
      std::vector<uint32_t> fresh;
      for (size_t i = 0; i < oldN; ++i)
        if (mark[i])
          for (uint32_t c = 0; c < 4; ++c) fresh.push_back(first[i] + c);
      FormFactorRows Fn = formFactors(fresh, hpRefine);
      t0 = Clock::now();
      FormFactorRows R = F.afterSplit(mark, first, Fn);
      F = std::move(R);
      rep.secondsElements += since(t0);
      J = solve(F, direct);
      report(progress, "radiosity: refinement", 0.6 + 0.3 * (pass + 1) / std::max(1u, o.refinePasses));
    }

    // ---- results
    t0 = Clock::now();
    RadiosityResult res;
    res.elements = set.elements;
    CornerClusters cl = clusterCorners(set, 1e-6f * diag, bmin);
    separatedCorners(set, cl, *rays, eps, o.threads);
    const float cosCrease = std::cos(o.creaseAngleDegrees * float(M_PI) / 180.0f);
    const std::vector<std::vector<glm::vec3>> unitPunct = unitDirect(direct);
    for (size_t g = 0; g < groups(); ++g) {
      LightGroupResult gr;
      gr.name = groupNames[g];
      std::vector<glm::vec3> smooth(set.size());
      for (size_t i = 0; i < set.size(); ++i) smooth[i] = J.H[g][units.of[i]] - unitPunct[g][units.of[i]];
      gr.cornerIrradiance = averageCorners(set, cl, cosCrease, smooth, &direct.corner[g]);
      anchorHangingVertices(set, cl, cosCrease, 1e-6f * diag, bmin, gr.cornerIrradiance);
      // Indirect: minus the first gather from emitters (F pi Le), which the final gather
      // samples per texel, as it evaluates punctual lights per texel.
      std::vector<glm::vec3> firstGather(units.size(), glm::vec3(0));
      for (size_t u = 0; u < units.size(); ++u)
        for (uint64_t k = F.rowStart[u]; k < F.rowStart[u + 1]; ++k) firstGather[u] += F.value[k] * exitanceOf(g, F.col[k]);
      std::vector<glm::vec3> indirect(set.size());
      for (size_t i = 0; i < set.size(); ++i) indirect[i] = glm::max(smooth[i] - firstGather[units.of[i]], glm::vec3(0));
      gr.cornerIndirect = averageCorners(set, cl, cosCrease, indirect, nullptr);
      anchorHangingVertices(set, cl, cosCrease, 1e-6f * diag, bmin, gr.cornerIndirect);
      gr.elementRadiosity.resize(set.size());
      for (size_t i = 0; i < set.size(); ++i) gr.elementRadiosity[i] = J.B[g][units.of[i]];
      double power = 0;
      for (size_t u = 0; u < units.size(); ++u)
        power += double(units.area[u]) * luminance(exitanceOf(g, u) + directOf(unitPunct, F, g, u));
      gr.emittedPower = power;
      gr.residuals = J.groupResiduals[g];
      res.groups.push_back(std::move(gr));
    }
    rep.elements = set.size();
    rep.units = units.size();
    rep.iterations = J.iterations;
    rep.residuals = J.residuals;
    // Stopped by maxIterations short of the tolerance: the light still bouncing is missing from
    // every lightmap. A closed room whose albedo is 1 (or near it) never converges: 10,000
    // iterations of a white box ended at a residual of 0.043 without a word.
    if (o.bounces == 0 && !J.residuals.empty() && !(J.residuals.back() < o.tolerance)) {
      char b[400];
      std::snprintf(b, sizeof b,
                    "radiosity: not converged after %zu iterations (residual %.3g, tolerance %.3g): the light "
                    "still bouncing is missing from the lightmaps; reflectance near 1 in a closed space "
                    "converges slowly or never (lower the albedo, or set --bounces)",
                    size_t(J.iterations), J.residuals.back(), double(o.tolerance));
      rep.warnings.push_back(b);
    }
    rep.formFactorEntries = F.col.size();
    rep.peakMemoryBytes = std::max(rep.peakMemoryBytes, double(F.col.size()) * 8.0 + double(set.size()) * 200.0);
    rep.secondsElements += since(t0);
    rep.secondsTotal = since(tStart);
    rep.hemicubePixelsPerSecond = rep.secondsFormFactors > 0 ? hemicubePixels / rep.secondsFormFactors : 0;
    res.report = rep;
    report(progress, "radiosity: done", 1.0);
    return res;
  }

  glm::vec3 punctualElement(const DirectLight& d, size_t g, size_t i) const { return d.element[g][i]; }

  // Punctual irradiance per group and unit: the element's own when units are trivial, else the
  // area-weighted mean over the unit's elements.
  std::vector<std::vector<glm::vec3>> unitDirect(const DirectLight& d) const {
    if (units.trivial) return d.element;
    std::vector<std::vector<glm::vec3>> out(groups(), std::vector<glm::vec3>(units.size(), glm::vec3(0)));
    for (size_t g = 0; g < groups(); ++g) {
      std::vector<glm::dvec3> s(units.size(), glm::dvec3(0));
      for (size_t i = 0; i < set.size(); ++i) s[units.of[i]] += double(set.area[i]) * glm::dvec3(d.element[g][i]);
      for (size_t u = 0; u < units.size(); ++u)
        out[g][u] = units.area[u] > 0 ? glm::vec3(s[u] / double(units.area[u])) : glm::vec3(0);
    }
    return out;
  }

  // pi Le of unit u for group g.
  glm::vec3 exitanceOf(size_t g, size_t u) const {
    const Material& m = scene.materials[units.material[u]];
    if (groupNames[g] != m.lightGroup) return glm::vec3(0);
    return float(M_PI) * m.emission;
  }

  // Irradiance that enters the solve directly (punctual lights + sky) for group g, unit u.
  glm::vec3 directOf(const std::vector<std::vector<glm::vec3>>& punct, const FormFactorRows& F, size_t g,
                     size_t u) const {
    glm::vec3 h = punct[g][u];
    if (int(g) == skyGroup) h += float(M_PI) * scene.sky * F.sky[u];
    return h;
  }

  JacobiResult solve(const FormFactorRows& F, const DirectLight& d) {
    const auto t0 = Clock::now();
    const size_t n = units.size();
    const std::vector<std::vector<glm::vec3>> punct = unitDirect(d);
    std::vector<GroupInput> in(groups());
    for (size_t g = 0; g < groups(); ++g) {
      in[g].exitance.resize(n);
      in[g].direct.resize(n);
      for (size_t i = 0; i < n; ++i) {
        in[g].exitance[i] = exitanceOf(g, i);
        in[g].direct[i] = directOf(punct, F, g, i);
      }
    }
    std::vector<glm::vec3> rho(n);
    for (size_t i = 0; i < n; ++i) rho[i] = rhoOfMaterial[units.material[i]];
    JacobiResult J = solveJacobi(gpuSolver ? &gpu : nullptr, F, rho, units.area, in, o.tolerance, o.bounces,
                                 o.maxIterations, o.threads);
    if (o.ambient > 0) addAmbient(J, in, rho, F);
    rep.secondsSolve += since(t0);
    rep.peakMemoryBytes = std::max(rep.peakMemoryBytes, double(F.col.size()) * 8.0 + double(n) * 200.0);
    return J;
  }

  // Cohen et al.'s ambient term: the light the stopped iteration has not yet propagated, spread
  // uniformly as irradiance and multiplied by the interreflection factor R = 1/(1 - mean rho),
  // scaled by `ambient`. The increment is the last one the elements received, F (B_n - B_n-1)
  // = F B_n - (H - Hd) (H was gathered from B_n-1), so that in a closed uniform box after n
  // bounces H gains E rho^n / (1 - rho) and B reaches E / (1 - rho) exactly.
  void addAmbient(JacobiResult& J, const std::vector<GroupInput>& in, const std::vector<glm::vec3>& rho,
                  const FormFactorRows& F) {
    const size_t n = units.size();
    double area = 0;
    glm::dvec3 rhoMean(0);
    for (size_t i = 0; i < n; ++i) {
      area += units.area[i];
      rhoMean += double(units.area[i]) * glm::dvec3(rho[i]);
    }
    if (area <= 0) return;
    rhoMean /= area;
    for (size_t g = 0; g < groups(); ++g) {
      glm::dvec3 unshot(0);
      for (size_t i = 0; i < n; ++i) {
        glm::vec3 s(0);
        for (uint64_t k = F.rowStart[i]; k < F.rowStart[i + 1]; ++k) s += F.value[k] * J.B[g][F.col[k]];
        const glm::vec3 increment = s - (J.H[g][i] - in[g].direct[i]);
        unshot += double(units.area[i]) * glm::dvec3(glm::max(increment, glm::vec3(0)));
      }
      const glm::dvec3 amb = unshot / area / (glm::dvec3(1.0) - glm::min(rhoMean, glm::dvec3(0.999))) * double(o.ambient);
      for (size_t i = 0; i < n; ++i) {
        J.H[g][i] += glm::vec3(amb);
        J.B[g][i] += rho[i] * glm::vec3(amb);
      }
    }
  }
};

}  // namespace

RadiosityResult solveRadiosity(gpu::Context& gpu, const Scene& scene, const PreparedMesh& mesh,
                               const RadiosityOptions& options, const Progress& progress) {
  Solver s(gpu, scene, mesh, options, progress);
  return s.run();
}

}  // namespace radatlas
