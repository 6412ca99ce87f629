// Validation, welding by grid hashing + union-find, and zero-area / duplicate classification.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <unordered_map>

#include "mesh/point_grid.h"
#include "mesh/prepare_internal.h"

namespace radatlas::mesh_detail {

namespace {

std::string describeObject(const Scene& scene, size_t o) {
  std::string s = (scene.source.empty() ? std::string("scene") : scene.source) + ": object " +
                  std::to_string(o);
  if (!scene.objects[o].name.empty()) s += " '" + scene.objects[o].name + "'";
  return s;
}

void validate(const Scene& scene, const PrepareOptions& options) {
  const std::string file = scene.source.empty() ? std::string("scene") : scene.source;
  if (!std::isfinite(options.weldTolerance) || options.weldTolerance < 0.0 ||
      options.weldTolerance > 0.1) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", options.weldTolerance);
    throw Error(file + ": PrepareOptions::weldTolerance " + buf + " is not in [0, 0.1]");
  }
  uint64_t vertices = 0, triangles = 0;
  const size_t materials = std::max<size_t>(1, scene.materials.size());
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const Object& ob = scene.objects[o];
    const size_t n = ob.triangles.size();
    vertices += ob.positions.size();
    triangles += n;
    if (!ob.triangleMaterial.empty() && ob.triangleMaterial.size() != n)
      throw Error(describeObject(scene, o) + ": " + std::to_string(ob.triangleMaterial.size()) +
                  " triangle materials for " + std::to_string(n) + " triangles");
    if (!ob.triangleFace.empty() && ob.triangleFace.size() != n)
      throw Error(describeObject(scene, o) + ": " + std::to_string(ob.triangleFace.size()) +
                  " triangle faces for " + std::to_string(n) + " triangles");
    if (!ob.cornerNormals.empty() && ob.cornerNormals.size() != 3 * n)
      throw Error(describeObject(scene, o) + ": " + std::to_string(ob.cornerNormals.size()) +
                  " corner normals for " + std::to_string(n) + " triangles");
    if (!ob.cornerUVs.empty() && ob.cornerUVs.size() != 3 * n)
      throw Error(describeObject(scene, o) + ": " + std::to_string(ob.cornerUVs.size()) +
                  " corner UVs for " + std::to_string(n) + " triangles");
    for (size_t v = 0; v < ob.positions.size(); ++v) {
      const glm::vec3& p = ob.positions[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw Error(describeObject(scene, o) + ": vertex " + std::to_string(v) +
                    " has a non-finite position");
    }
    for (size_t t = 0; t < n; ++t) {
      const glm::uvec3& tr = ob.triangles[t];
      for (int k = 0; k < 3; ++k)
        if (tr[k] >= ob.positions.size())
          throw Error(describeObject(scene, o) + ": triangle " + std::to_string(t) + " index " +
                      std::to_string(tr[k]) + " out of range (" +
                      std::to_string(ob.positions.size()) + " vertices)");
      if (!ob.triangleMaterial.empty() && ob.triangleMaterial[t] >= materials)
        throw Error(describeObject(scene, o) + ": triangle " + std::to_string(t) + " material " +
                    std::to_string(ob.triangleMaterial[t]) + " out of range (" +
                    std::to_string(scene.materials.size()) + " materials)");
    }
  }
  // Corner ids (3 per triangle) and vertex ids are 32-bit throughout the stage.
  if (vertices >= std::numeric_limits<uint32_t>::max() ||
      3 * triangles >= std::numeric_limits<uint32_t>::max())
    throw Error(file + ": too large (" + std::to_string(vertices) + " vertices, " +
                std::to_string(triangles) + " triangles; at most about 1.4 billion triangles)");
}

struct TriKey {
  uint32_t a, b, c, g;
  bool operator<(const TriKey& o) const {
    if (a != o.a) return a < o.a;
    if (b != o.b) return b < o.b;
    if (c != o.c) return c < o.c;
    return g < o.g;
  }
};

}  // namespace

Welded weld(const Scene& scene, const PrepareOptions& options) {
  validate(scene, options);
  Welded w;
  const size_t objects = scene.objects.size();
  w.objectVertexOffset.resize(objects);
  w.objectTriangleOffset.resize(objects + 1);
  uint32_t nv = 0, nt = 0;
  for (size_t o = 0; o < objects; ++o) {
    w.objectVertexOffset[o] = nv;
    w.objectTriangleOffset[o] = nt;
    nv += uint32_t(scene.objects[o].positions.size());
    nt += uint32_t(scene.objects[o].triangles.size());
  }
  w.objectTriangleOffset[objects] = nt;

  std::vector<glm::vec3> points;
  points.reserve(nv);
  for (const Object& ob : scene.objects) points.insert(points.end(), ob.positions.begin(), ob.positions.end());
  if (!points.empty()) {
    w.boundsMin = w.boundsMax = points[0];
    for (const glm::vec3& p : points) {
      w.boundsMin = glm::min(w.boundsMin, p);
      w.boundsMax = glm::max(w.boundsMax, p);
    }
  }
  const glm::dvec3 extent = glm::dvec3(w.boundsMax) - glm::dvec3(w.boundsMin);
  w.diagonal = std::sqrt(glm::dot(extent, extent));
  w.weldDistance = options.weldTolerance * w.diagonal;

  // Weld: every pair at most weldDistance apart is united (then closed transitively).
  // Two regimes, chosen by density so that neither goes quadratic:
  //  - sparse (the usual case: a few points per cell of side 2 * weldDistance, at least
  //    diagonal / 2^20): points are compared one by one with those of the same and adjacent
  //    cells, after collapsing equal positions (unwelded soups repeat each vertex);
  //  - dense (a large tolerance): cells of side weldDistance / sqrt(3), so every cell is one
  //    cluster from the start; two cells need one close pair, and are skipped once joined.
  // Either way a neighbour cell is looked up only when the box around this cell's points comes
  // within weldDistance of it.
  UnionFind uf(nv);
  const double wd = w.weldDistance, wd2 = wd * wd;
  const double clusterCell = wd / std::sqrt(3.0) * (1.0 - 1e-9);
  auto sparseGrid = [&] { return PointGrid(points, w.boundsMin, w.diagonal, 2.0 * wd); };
  PointGrid grid = sparseGrid();
  bool cellIsCluster = false;
  if (wd > 0.0 && clusterCell >= std::ldexp(w.diagonal, -20)) {
    double work = 0.0;
    for (size_t c = 0; c < grid.cellCount(); ++c) work += double(grid.cellPoints(c).size()) * double(grid.cellPoints(c).size());
    if (work > 32.0 * double(nv) + 4096.0) {
      grid = PointGrid(points, w.boundsMin, w.diagonal, clusterCell);
      cellIsCluster = grid.cellSize() <= clusterCell;
    }
  }
  const double cell = grid.cellSize();
  auto close = [&](uint32_t i, uint32_t j) {
    const glm::dvec3 d = glm::dvec3(points[j]) - glm::dvec3(points[i]);
    return glm::dot(d, d) <= wd2;
  };
  const size_t cells = grid.cellCount();
  std::vector<uint32_t> repStart(cells + 1, 0), reps;  // per cell: distinct positions
  std::vector<glm::dvec3> boxLo(cells), boxHi(cells);  // per cell: box around its points
  for (size_t c = 0; c < cells; ++c) {
    const auto pts = grid.cellPoints(c);
    boxLo[c] = boxHi[c] = glm::dvec3(points[pts[0]]) - glm::dvec3(w.boundsMin);
    for (uint32_t j : pts) {
      boxLo[c] = glm::min(boxLo[c], glm::dvec3(points[j]) - glm::dvec3(w.boundsMin));
      boxHi[c] = glm::max(boxHi[c], glm::dvec3(points[j]) - glm::dvec3(w.boundsMin));
    }
    repStart[c] = uint32_t(reps.size());
    if (cellIsCluster) {
      for (uint32_t j : pts) uf.unite(pts[0], j);
      reps.push_back(pts[0]);
      continue;
    }
    if (pts.size() == 1) {
      reps.push_back(pts[0]);
      continue;
    }
    std::vector<uint32_t> byPos(pts.begin(), pts.end());
    std::sort(byPos.begin(), byPos.end(), [&](uint32_t a, uint32_t b) {
      const glm::vec3 &p = points[a], &q = points[b];
      if (p.x != q.x) return p.x < q.x;
      if (p.y != q.y) return p.y < q.y;
      if (p.z != q.z) return p.z < q.z;
      return a < b;
    });
    const size_t first = reps.size();
    for (size_t k = 0; k < byPos.size(); ++k) {
      if (k > 0 && points[byPos[k]] == points[byPos[k - 1]]) {
        uf.unite(byPos[k - 1], byPos[k]);
        continue;
      }
      reps.push_back(byPos[k]);
    }
    if (wd > 0.0)
      for (size_t a = first; a < reps.size(); ++a)
        for (size_t b = a + 1; b < reps.size(); ++b)
          if (uf.find(reps[a]) != uf.find(reps[b]) && close(reps[a], reps[b])) uf.unite(reps[a], reps[b]);
  }
  repStart[cells] = uint32_t(reps.size());
  // Equal positions always share a cell, so with wd == 0 there is nothing across cells.
  const int reach = wd > 0.0 ? int(std::min(2.0, std::ceil(wd / cell))) : 0;
  for (int ring = 1; ring <= reach; ++ring) {
    for (size_t c = 0; c < cells; ++c) {
      const glm::i64vec3 cc = grid.cellCoord(c);
      for (int dz = -ring; dz <= ring; ++dz)
        for (int dy = -ring; dy <= ring; ++dy)
          for (int dx = -ring; dx <= ring; ++dx) {
            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != ring) continue;
            // Each unordered pair of cells once: the offset must be lexicographically positive.
            if (dz < 0 || (dz == 0 && (dy < 0 || (dy == 0 && dx < 0)))) continue;
            const glm::i64vec3 nc = cc + glm::i64vec3(dx, dy, dz);
            double gap2 = 0.0;  // this cell's points' box to the neighbour cell's box
            for (int a = 0; a < 3; ++a) {
              const double lo = double(nc[a]) * cell, hi = lo + cell;
              const double g = std::max({0.0, lo - boxHi[c][a], boxLo[c][a] - hi});
              gap2 += g * g;
            }
            if (gap2 > wd2 * (1.0 + 1e-9) + 1e-300) continue;
            const int64_t n = grid.cellIndex(nc);
            if (n < 0) continue;
            const uint32_t* ra = reps.data() + repStart[c];
            const uint32_t* rb = reps.data() + repStart[n];
            const size_t na = repStart[c + 1] - repStart[c], nb = repStart[n + 1] - repStart[n];
            if (cellIsCluster) {
              if (uf.find(ra[0]) == uf.find(rb[0])) continue;
              const auto pa = grid.cellPoints(c), pb = grid.cellPoints(size_t(n));
              bool joined = false;
              for (size_t a = 0; a < pa.size() && !joined; ++a)
                for (size_t b = 0; b < pb.size(); ++b)
                  if (close(pa[a], pb[b])) {
                    uf.unite(pa[a], pb[b]);
                    joined = true;
                    break;
                  }
              continue;
            }
            for (size_t a = 0; a < na; ++a)
              for (size_t b = 0; b < nb; ++b)
                if (uf.find(ra[a]) != uf.find(rb[b]) && close(ra[a], rb[b])) uf.unite(ra[a], rb[b]);
          }
    }
  }
  // Ids in order of each cluster's smallest member, which is also its root.
  w.weldOf.assign(nv, ~0u);
  for (uint32_t i = 0; i < nv; ++i) {
    const uint32_t r = uf.find(i);
    if (w.weldOf[r] == ~0u) {
      w.weldOf[r] = uint32_t(w.weldPosition.size());
      w.weldPosition.push_back(points[r]);
    }
    w.weldOf[i] = w.weldOf[r];
  }

  // Zero area: repeated welded point, or smallest height <= weld distance (see PrepareOptions).
  w.tri.resize(nt);
  w.zeroArea.assign(nt, 0);
  w.duplicateOf.assign(nt, ~0u);
  std::vector<TriKey> sorted;
  sorted.reserve(nt);
  for (size_t o = 0; o < objects; ++o) {
    const Object& ob = scene.objects[o];
    const uint32_t vo = w.objectVertexOffset[o], to = w.objectTriangleOffset[o];
    for (size_t t = 0; t < ob.triangles.size(); ++t) {
      const uint32_t g = to + uint32_t(t);
      const glm::uvec3 wt(w.weldOf[vo + ob.triangles[t].x], w.weldOf[vo + ob.triangles[t].y],
                          w.weldOf[vo + ob.triangles[t].z]);
      w.tri[g] = wt;
      bool zero = wt.x == wt.y || wt.y == wt.z || wt.z == wt.x;
      if (!zero) {
        const glm::dvec3 a(w.weldPosition[wt.x]), b(w.weldPosition[wt.y]), c(w.weldPosition[wt.z]);
        const glm::dvec3 cr = glm::cross(b - a, c - a);
        const double cross2 = glm::dot(cr, cr);
        const double longest2 = std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b),
                                          glm::dot(a - c, a - c)});
        // height = |cross| / longest <= wd, squared to stay exact for wd == 0.
        zero = cross2 <= wd2 * longest2;
      }
      w.zeroArea[g] = zero ? 1 : 0;
      if (!zero) {
        uint32_t s[3] = {wt.x, wt.y, wt.z};
        std::sort(s, s + 3);
        sorted.push_back({s[0], s[1], s[2], g});
      }
    }
  }
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 1; i < sorted.size(); ++i) {
    const TriKey& p = sorted[i - 1];
    const TriKey& q = sorted[i];
    if (p.a == q.a && p.b == q.b && p.c == q.c)
      w.duplicateOf[q.g] = w.duplicateOf[p.g] != ~0u ? w.duplicateOf[p.g] : p.g;
  }
  return w;
}

}  // namespace radatlas::mesh_detail
