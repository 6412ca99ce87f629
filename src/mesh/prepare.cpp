// prepareMesh: removal, edge pairing and fan splitting in plain arrays, then the half-edge
// structure in OpenMesh, whose neighbour relation is what PreparedMesh reports.
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <utility>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "mesh/point_grid.h"
#include "mesh/prepare_internal.h"

namespace radatlas {

size_t PreparedMesh::zeroAreaRemoved() const {
  return size_t(std::count_if(removed.begin(), removed.end(), [](const RemovedTriangle& r) {
    return r.reason == RemovalReason::ZeroArea;
  }));
}

size_t PreparedMesh::duplicatesRemoved() const {
  return size_t(std::count_if(removed.begin(), removed.end(), [](const RemovedTriangle& r) {
    return r.reason == RemovalReason::Duplicate;
  }));
}

namespace mesh_detail {

namespace {

using OMesh = OpenMesh::TriMesh_ArrayKernelT<>;

// OpenMesh reports refused faces on omerr(); refusals are handled here, so silence it for the
// duration and restore what the caller had.
class QuietOmerr {
 public:
  QuietOmerr() : was_(omerr().is_enabled()) { omerr().disable(); }
  ~QuietOmerr() {
    if (was_) omerr().enable();
  }

 private:
  bool was_;
};

// Counts welded points of kept triangles on the interior of border edges (see MeshInfo).
size_t countTJunctions(const Welded& w, const std::vector<std::pair<uint32_t, uint32_t>>& borders,
                       const std::vector<uint8_t>& usedPoint, double tolerance) {
  if (borders.empty()) return 0;
  std::vector<glm::vec3> pts;
  std::vector<uint32_t> weldId;
  for (uint32_t p = 0; p < usedPoint.size(); ++p)
    if (usedPoint[p]) {
      pts.push_back(w.weldPosition[p]);
      weldId.push_back(p);
    }
  // About one point per cell for a surface spanning the box; never thinner than 2 * tolerance
  // so that sampling each edge every half cell and looking one cell around finds every point
  // within tolerance (distance to a sample <= cell/4 + cell/2 < one cell).
  const double surfaceCell = 2.0 * w.diagonal / std::sqrt(double(std::max<size_t>(1, pts.size())));
  PointGrid grid(pts, w.boundsMin, w.diagonal, std::max(2.0 * tolerance, surfaceCell));
  const double h = grid.cellSize(), tol2 = tolerance * tolerance;
  std::vector<uint8_t> onEdge(pts.size(), 0);
  std::vector<uint64_t> cells;
  for (const auto& [ea, eb] : borders) {
    const glm::dvec3 a(w.weldPosition[ea]), b(w.weldPosition[eb]);
    const glm::dvec3 ab = b - a;
    const double len2 = glm::dot(ab, ab);
    if (!(len2 > 0.0)) continue;
    const double len = std::sqrt(len2);
    const int64_t steps = std::max<int64_t>(1, int64_t(std::ceil(len / (0.5 * h))));
    cells.clear();
    for (int64_t s = 0; s <= steps; ++s) {
      const glm::dvec3 q = a + ab * (double(s) / double(steps));
      const glm::i64vec3 c = grid.cellOf(glm::vec3(q));
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const glm::i64vec3 n = c + glm::i64vec3(dx, dy, dz);
            if (n.x < 0 || n.y < 0 || n.z < 0) continue;
            cells.push_back(PointGrid::key(n));
          }
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    for (uint64_t k : cells) {
      for (uint32_t j : grid.cell(PointGrid::coordOf(k))) {
        if (onEdge[j] || weldId[j] == ea || weldId[j] == eb) continue;
        const glm::dvec3 q(pts[j]);
        const glm::dvec3 aq = q - a, bq = q - b;
        if (glm::dot(aq, aq) <= tol2 || glm::dot(bq, bq) <= tol2) continue;
        const double t = glm::dot(aq, ab) / len2;
        if (t <= 0.0 || t >= 1.0) continue;
        const glm::dvec3 d = aq - ab * t;
        if (glm::dot(d, d) <= tol2) onEdge[j] = 1;
      }
    }
  }
  return size_t(std::count(onEdge.begin(), onEdge.end(), uint8_t(1)));
}

glm::vec3 faceNormal(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
  const glm::dvec3 n = glm::cross(glm::dvec3(b) - glm::dvec3(a), glm::dvec3(c) - glm::dvec3(a));
  const double l = std::sqrt(glm::dot(n, n));
  if (!(l > 0.0) || !std::isfinite(l)) return glm::vec3(0.0f, 0.0f, 1.0f);
  return glm::vec3(n / l);
}

}  // namespace

PreparedMesh prepare(const Scene& scene, const PrepareOptions& options, Welded* weldedOut,
                     KeptStats* stats) {
  Welded w = weld(scene, options);
  PreparedMesh pm;
  const size_t objects = scene.objects.size();
  const uint32_t nt = w.objectTriangleOffset[objects];
  pm.inputTriangles = nt;
  pm.boundsDiagonal = w.diagonal;

  // ---- removal, in input order
  std::vector<uint32_t> keptGlobal;
  keptGlobal.reserve(nt);
  std::vector<int32_t> preparedOf(nt, 0);
  pm.sourceToPrepared.resize(objects);
  for (size_t o = 0; o < objects; ++o) {
    const uint32_t n = uint32_t(scene.objects[o].triangles.size());
    pm.sourceToPrepared[o].resize(n);
    for (uint32_t t = 0; t < n; ++t) {
      const uint32_t g = w.objectTriangleOffset[o] + t;
      int32_t code;
      if (options.removeDegenerate && w.zeroArea[g]) {
        code = -1 - int32_t(pm.removed.size());
        pm.removed.push_back({uint32_t(o), t, RemovalReason::ZeroArea, ~0u});
      } else if (options.removeDuplicates && w.duplicateOf[g] != ~0u) {
        // The first of a duplicate set has area and is first, so it is always kept.
        code = -1 - int32_t(pm.removed.size());
        pm.removed.push_back(
            {uint32_t(o), t, RemovalReason::Duplicate, uint32_t(preparedOf[w.duplicateOf[g]])});
      } else {
        code = int32_t(keptGlobal.size());
        keptGlobal.push_back(g);
      }
      preparedOf[g] = code;
      pm.sourceToPrepared[o][t] = code;
    }
  }
  const uint32_t nk = uint32_t(keptGlobal.size());
  std::vector<glm::uvec3> W(nk);
  std::vector<uint8_t> special(nk, 0);  // a repeated welded point: kept only if !removeDegenerate
  for (uint32_t i = 0; i < nk; ++i) {
    W[i] = w.tri[keptGlobal[i]];
    special[i] = (W[i].x == W[i].y || W[i].y == W[i].z || W[i].z == W[i].x) ? 1 : 0;
  }

  // ---- edge pairing on welded edges. Half-edge 3i+k runs from corner k to corner k+1 of i.
  // pairEdges fills mate, reversed, the counts and the stats below, and returns the inconsistent
  // edges; it runs again when closed parts are turned over to undo reversed faces.
  std::vector<uint32_t> mate;
  std::vector<uint32_t> reversed;  // half-edge pairs of inconsistently oriented edges
  std::vector<std::pair<uint32_t, uint32_t>> borderEdges;
  UnionFind anyFan(0);  // corners joined through any shared welded edge (stats only)
  auto fromPoint = [&](uint32_t he) { return W[he / 3][he % 3]; };
  auto toPoint = [&](uint32_t he) { return W[he / 3][(he % 3 + 1) % 3]; };
  // Corner of half-edge he's triangle at welded point p (p is one of its two ends).
  auto cornerAt = [&](uint32_t he, uint32_t p) {
    return fromPoint(he) == p ? he : 3 * (he / 3) + (he % 3 + 1) % 3;
  };
  auto pairEdges = [&]() {
    std::vector<std::pair<uint64_t, uint32_t>> edges;
    edges.reserve(size_t(3) * nk);
    for (uint32_t i = 0; i < nk; ++i) {
      if (special[i]) continue;
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t u = W[i][k], v = W[i][(k + 1) % 3];
        edges.emplace_back((uint64_t(std::min(u, v)) << 32) | std::max(u, v), 3 * i + k);
      }
    }
    std::sort(edges.begin(), edges.end());
    mate.assign(size_t(3) * nk, ~0u);
    reversed.clear();
    borderEdges.clear();
    anyFan = UnionFind(stats ? size_t(3) * nk : 0);
    pm.nonManifoldEdges = 0;
    size_t inconsistent = 0;
    for (size_t b = 0; b < edges.size();) {
      size_t e = b;
      while (e < edges.size() && edges[e].first == edges[b].first) ++e;
      const size_t n = e - b;
      const uint32_t lo = uint32_t(edges[b].first >> 32), hi = uint32_t(edges[b].first);
      if (n == 1) {
        if (stats) borderEdges.emplace_back(lo, hi);
      } else if (n == 2) {
        const uint32_t h0 = edges[b].second, h1 = edges[b + 1].second;
        if (fromPoint(h0) != fromPoint(h1)) {
          mate[h0] = h1;
          mate[h1] = h0;
        } else {
          ++inconsistent;
          reversed.push_back(h0);
          reversed.push_back(h1);
        }
      } else {
        ++pm.nonManifoldEdges;
        for (size_t x = b; x < e; ++x) {
          const uint32_t hx = edges[x].second;
          if (mate[hx] != ~0u) continue;
          for (size_t y = x + 1; y < e; ++y) {
            const uint32_t hy = edges[y].second;
            if (mate[hy] == ~0u && fromPoint(hy) != fromPoint(hx)) {
              mate[hx] = hy;
              mate[hy] = hx;
              break;
            }
          }
        }
      }
      if (stats)
        for (size_t x = b + 1; x < e; ++x) {
          anyFan.unite(cornerAt(edges[b].second, lo), cornerAt(edges[x].second, lo));
          anyFan.unite(cornerAt(edges[b].second, hi), cornerAt(edges[x].second, hi));
        }
      b = e;
    }
    return inconsistent;
  };
  pm.inconsistentEdges = pairEdges();
  // Reversed faces of closed parts (and inside-out parts whose normals face outwards): turn them
  // over and pair again, so that their edges join like any other (charts span them, the bake
  // lights the outside). Inside-out parts are judged by their normals, so the facing is needed
  // wherever the input has normals.
  const bool anyNormals = std::any_of(scene.objects.begin(), scene.objects.end(),
                                      [](const Object& o) { return !o.cornerNormals.empty(); });
  const std::vector<float> facing = reversed.empty() && !anyNormals ? std::vector<float>{} : inputFacing(scene, w, W, keptGlobal);
  const PartTurns parts = reversedFaceTurns(W, w.weldPosition, mate, reversed, facing);
  const std::vector<uint8_t>& turned = parts.turn;
  pm.insideOutTurned = parts.insideOutTurned;
  pm.insideOutTurnedParts = parts.insideOutTurnedParts;
  pm.insideOutParts = parts.insideOutParts;
  pm.backwardSheetsTurned = parts.backwardSheetsTurned;
  pm.backwardSheetsTurnedParts = parts.backwardSheetsTurnedParts;
  if (!turned.empty()) {
    for (uint32_t i = 0; i < nk; ++i)
      if (turned[i]) std::swap(W[i].y, W[i].z), ++pm.reorientedTriangles;
    pm.turnedOver = turned;
    pm.inconsistentBorders = pairEdges();
  } else {
    pm.inconsistentBorders = pm.inconsistentEdges;
  }

  // ---- fans: corners linked through paired edges share a vertex.
  UnionFind fan(size_t(3) * nk);
  for (uint32_t he = 0; he < 3 * nk; ++he) {
    const uint32_t m = mate[he];
    if (m == ~0u || m < he) continue;
    fan.unite(cornerAt(he, fromPoint(he)), cornerAt(m, fromPoint(he)));
    fan.unite(cornerAt(he, toPoint(he)), cornerAt(m, toPoint(he)));
  }
  mate = {};
  pm.triangles.resize(nk);
  {
    std::vector<uint32_t> vertexOfRoot(size_t(3) * nk, ~0u);
    for (uint32_t c = 0; c < 3 * nk; ++c) {
      const uint32_t r = fan.find(c);
      if (vertexOfRoot[r] == ~0u) {
        vertexOfRoot[r] = uint32_t(pm.positions.size());
        const uint32_t p = W[c / 3][c % 3];
        pm.positions.push_back(w.weldPosition[p]);
        pm.vertexWeld.push_back(p);
      }
      pm.triangles[c / 3][c % 3] = vertexOfRoot[r];
    }
  }

  // ---- half-edge structure in OpenMesh, faces in input order.
  auto newVertex = [&](uint32_t from) {
    pm.positions.push_back(pm.positions[from]);
    pm.vertexWeld.push_back(pm.vertexWeld[from]);
    return uint32_t(pm.positions.size() - 1);
  };
  pm.neighbours.assign(nk, glm::ivec3(-1));
  {
    QuietOmerr quiet;
    OMesh om;
    om.reserve(pm.positions.size(), size_t(3) * nk / 2 + 1, nk);
    for (const glm::vec3& p : pm.positions) om.add_vertex(OMesh::Point(p.x, p.y, p.z));
    auto omVertex = [&](uint32_t v) {
      while (size_t(om.n_vertices()) <= v) {
        const glm::vec3& p = pm.positions[om.n_vertices()];
        om.add_vertex(OMesh::Point(p.x, p.y, p.z));
      }
      return OMesh::VertexHandle(int(v));
    };
    for (uint32_t i = 0; i < nk; ++i) {
      glm::uvec3& t = pm.triangles[i];
      OMesh::FaceHandle f = om.add_face(omVertex(t.x), omVertex(t.y), omVertex(t.z));
      if (!f.is_valid()) {
        ++pm.openMeshRefusals;
        // First try: new vertices where OpenMesh objects (a vertex with a closed fan, an edge
        // already used in this direction); then all three, which cannot be refused.
        bool off[3] = {false, false, false};
        for (int k = 0; k < 3; ++k) {
          if (!om.is_boundary(OMesh::VertexHandle(int(t[k])))) off[k] = true;
          OMesh::HalfedgeHandle h = om.find_halfedge(OMesh::VertexHandle(int(t[k])),
                                                     OMesh::VertexHandle(int(t[(k + 1) % 3])));
          if (h.is_valid() && !om.is_boundary(h)) off[k] = off[(k + 1) % 3] = true;
        }
        if (!off[0] && !off[1] && !off[2]) off[0] = off[1] = off[2] = true;
        for (int k = 0; k < 3; ++k)
          if (off[k]) t[k] = newVertex(t[k]);
        f = om.add_face(omVertex(t.x), omVertex(t.y), omVertex(t.z));
        if (!f.is_valid()) {
          for (int k = 0; k < 3; ++k)
            if (!off[k]) t[k] = newVertex(t[k]);
          f = om.add_face(omVertex(t.x), omVertex(t.y), omVertex(t.z));
        }
        if (!f.is_valid() || f.idx() != int(i))
          throw Error("prepareMesh: OpenMesh refused an isolated triangle", Error::System);
      }
    }
    for (uint32_t i = 0; i < nk; ++i) {
      const glm::uvec3& t = pm.triangles[i];
      for (OMesh::HalfedgeHandle h : om.fh_range(OMesh::FaceHandle(int(i)))) {
        const uint32_t from = uint32_t(om.from_vertex_handle(h).idx());
        const int k = from == t.x ? 0 : from == t.y ? 1 : 2;
        const OMesh::HalfedgeHandle o = om.opposite_halfedge_handle(h);
        if (!om.is_boundary(o)) pm.neighbours[i][k] = om.face_handle(o).idx();
      }
    }
  }

  // ---- a refused face re-added on new vertices can leave an old vertex with two fans: split
  // every vertex into one vertex per fan of the final neighbour relation.
  if (pm.openMeshRefusals > 0) {
    UnionFind corners(size_t(3) * nk);
    for (uint32_t i = 0; i < nk; ++i)
      for (int k = 0; k < 3; ++k) {
        const int n = pm.neighbours[i][k];
        if (n < 0) continue;
        const glm::uvec3& t = pm.triangles[i];
        const glm::uvec3& s = pm.triangles[n];
        const uint32_t a = t[k], b = t[(k + 1) % 3];
        for (int j = 0; j < 3; ++j)
          if (s[j] == b && s[(j + 1) % 3] == a) {
            corners.unite(3 * i + k, 3 * uint32_t(n) + (j + 1) % 3);
            corners.unite(3 * i + (k + 1) % 3, 3 * uint32_t(n) + j);
          }
      }
    std::vector<uint32_t> rootOfVertex(pm.positions.size(), ~0u);
    std::vector<uint32_t> vertexOfRoot(size_t(3) * nk, ~0u);
    for (uint32_t c = 0; c < 3 * nk; ++c) {
      const uint32_t v = pm.triangles[c / 3][c % 3], r = corners.find(c);
      if (vertexOfRoot[r] == ~0u) {
        if (rootOfVertex[v] == ~0u) {
          rootOfVertex[v] = r;
          vertexOfRoot[r] = v;
        } else {
          vertexOfRoot[r] = newVertex(v);
        }
      }
      pm.triangles[c / 3][c % 3] = vertexOfRoot[r];
    }
  }

  // ---- per-triangle attributes
  pm.triangleObject.resize(nk);
  pm.triangleSource.resize(nk);
  pm.triangleMaterial.resize(nk);
  if (options.cornerAttributes) {
    pm.cornerNormals.resize(size_t(3) * nk);
    pm.cornerUVs.resize(size_t(3) * nk);
  }
  {
    size_t o = 0;
    for (uint32_t i = 0; i < nk; ++i) {
      const uint32_t g = keptGlobal[i];
      while (g >= w.objectTriangleOffset[o + 1]) ++o;
      const Object& ob = scene.objects[o];
      const uint32_t t = g - w.objectTriangleOffset[o];
      pm.triangleObject[i] = uint32_t(o);
      pm.triangleSource[i] = t;
      pm.triangleMaterial[i] = ob.triangleMaterial.empty() ? 0u : ob.triangleMaterial[t];
      if (!options.cornerAttributes) continue;
      const glm::uvec3& tr = pm.triangles[i];
      const glm::vec3 fn = faceNormal(pm.positions[tr.x], pm.positions[tr.y], pm.positions[tr.z]);
      const bool turnedOver = !turned.empty() && turned[i];
      for (int k = 0; k < 3; ++k) {
        glm::vec3 n = fn;
        // A turned triangle's corners 1 and 2 are its input corners 2 and 1.
        const int sk = turnedOver ? (3 - k) % 3 : k;
        if (!ob.cornerNormals.empty()) {
          const glm::vec3 in = ob.cornerNormals[3 * size_t(t) + sk];
          const float l = glm::length(in);
          if (std::isfinite(l) && l > 1e-20f) n = in / l;
          // A turned triangle's normals written for its old winding turn with it.
          if (turnedOver && glm::dot(n, fn) < 0.0f) n = -n;
        }
        pm.cornerNormals[3 * size_t(i) + k] = n;
        pm.cornerUVs[3 * size_t(i) + k] =
            ob.cornerUVs.empty() ? glm::vec2(0.0f) : ob.cornerUVs[3 * size_t(t) + sk];
      }
    }
  }
  {
    std::vector<uint8_t> used(w.weldPosition.size(), 0);
    for (uint32_t p : pm.vertexWeld) used[p] = 1;
    pm.splitVertices = pm.positions.size() - size_t(std::count(used.begin(), used.end(), uint8_t(1)));
  }

  if (stats) {
    // Fans at each welded point through any shared edge: a second root means a bowtie.
    std::vector<uint32_t> firstRoot(w.weldPosition.size(), ~0u);
    std::vector<uint8_t> bowtie(w.weldPosition.size(), 0), used(w.weldPosition.size(), 0);
    for (uint32_t c = 0; c < 3 * nk; ++c) {
      if (special[c / 3]) continue;
      const uint32_t p = W[c / 3][c % 3], r = anyFan.find(c);
      used[p] = 1;
      if (firstRoot[p] == ~0u) firstRoot[p] = r;
      else if (firstRoot[p] != r) bowtie[p] = 1;
    }
    stats->nonManifoldVertices = size_t(std::count(bowtie.begin(), bowtie.end(), uint8_t(1)));
    const double tTol = std::max(options.weldTolerance, 1e-6) * w.diagonal;
    stats->tJunctions = countTJunctions(w, borderEdges, used, tTol);
  }
  if (weldedOut) *weldedOut = std::move(w);
  return pm;
}

}  // namespace mesh_detail

void checkPreparedMesh(const PreparedMesh& mesh, const std::string& where, bool complete) {
  const size_t nt = mesh.triangles.size(), nv = mesh.positions.size();
  auto bad = [&](const std::string& what) { throw Error(where + ": PreparedMesh " + what); };
  const bool neighbours = complete || !mesh.neighbours.empty();
  if (neighbours && mesh.neighbours.size() != nt) bad("has " + std::to_string(mesh.neighbours.size()) + " neighbours for " + std::to_string(nt) + " triangles");
  if ((complete || !mesh.triangleMaterial.empty()) && mesh.triangleMaterial.size() != nt)
    bad("has " + std::to_string(mesh.triangleMaterial.size()) + " triangle materials for " + std::to_string(nt) + " triangles");
  if (!mesh.cornerNormals.empty() && mesh.cornerNormals.size() != 3 * nt)
    bad("has " + std::to_string(mesh.cornerNormals.size()) + " corner normals for " + std::to_string(nt) + " triangles");
  if (!mesh.cornerUVs.empty() && mesh.cornerUVs.size() != 3 * nt)
    bad("has " + std::to_string(mesh.cornerUVs.size()) + " corner UVs for " + std::to_string(nt) + " triangles");
  for (size_t t = 0; t < nt; ++t) {
    const glm::uvec3 tri = mesh.triangles[t];
    if (tri.x >= nv || tri.y >= nv || tri.z >= nv)
      bad("triangle " + std::to_string(t) + " has a vertex index out of range (" + std::to_string(nv) + " positions)");
    if (!neighbours) continue;
    const glm::ivec3 n = mesh.neighbours[t];
    for (int k = 0; k < 3; ++k)
      if (n[k] < -1 || n[k] >= int64_t(nt)) bad("triangle " + std::to_string(t) + " has a neighbour out of range");
  }
}

PreparedMesh prepareMesh(const Scene& scene, const PrepareOptions& options) {
  PreparedMesh pm = mesh_detail::prepare(scene, options, nullptr, nullptr);
  // Areas, their squares and form factors are computed in 32-bit floats on the GPU and in the
  // solver: a model a few 1e9 units across overflows them (a 1e10 square failed after its solve,
  // a 1e20 one crashed the hemicube). Refused here, before any work, rather than late or wrong.
  if (!(pm.boundsDiagonal <= kMaxSceneExtent)) {
    char size[32];
    std::snprintf(size, sizeof size, "%.3g", pm.boundsDiagonal);
    throw Error((scene.source.empty() ? std::string("scene") : scene.source) + ": the model is " + size +
                " units across (its bounding box's diagonal); radatlas computes in 32-bit floats, which overflow "
                "beyond 1e9 units: scale it down (e.g. from millimetres to metres)");
  }
  return pm;
}

}  // namespace radatlas
