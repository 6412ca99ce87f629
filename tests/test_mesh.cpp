// Mesh preparation and statistics on hand-made meshes with exact expected numbers, plus an
// independent brute-force checker of the prepared mesh's invariants.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <ctime>

#include "radatlas/io.h"
#include "radatlas/mesh.h"

using namespace radatlas;

namespace {

Object makeObject(std::vector<glm::vec3> positions, std::vector<glm::uvec3> triangles) {
  Object o;
  o.positions = std::move(positions);
  o.triangles = std::move(triangles);
  o.triangleMaterial.assign(o.triangles.size(), 0);
  for (uint32_t t = 0; t < o.triangles.size(); ++t) o.triangleFace.push_back(t);
  return o;
}

Scene makeScene(std::vector<Object> objects) {
  Scene s;
  s.source = "test";
  s.objects = std::move(objects);
  s.materials.push_back(Material{});
  return s;
}

Scene oneObject(std::vector<glm::vec3> positions, std::vector<glm::uvec3> triangles) {
  return makeScene({makeObject(std::move(positions), std::move(triangles))});
}

// A grid of n x n quads in the z = 0 plane, each split into 2 triangles sharing triangleFace.
Object quadGrid(int n, float size = 1.0f, glm::vec3 origin = glm::vec3(0.0f)) {
  Object o;
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x)
      o.positions.push_back(origin + glm::vec3(size * x / n, size * y / n, 0.0f));
  auto id = [n](int x, int y) { return uint32_t(y * (n + 1) + x); };
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const uint32_t face = uint32_t(y * n + x);
      o.triangles.push_back({id(x, y), id(x + 1, y), id(x + 1, y + 1)});
      o.triangles.push_back({id(x, y), id(x + 1, y + 1), id(x, y + 1)});
      o.triangleFace.push_back(face);
      o.triangleFace.push_back(face);
    }
  o.triangleMaterial.assign(o.triangles.size(), 0);
  return o;
}

// A closed unit cube, outward-facing, 8 shared vertices, 12 triangles.
Object cube() {
  Object o;
  for (int i = 0; i < 8; ++i) o.positions.push_back(glm::vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  const uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int f = 0; f < 6; ++f) {
    o.triangles.push_back({quads[f][0], quads[f][1], quads[f][2]});
    o.triangles.push_back({quads[f][0], quads[f][2], quads[f][3]});
    o.triangleFace.push_back(uint32_t(f));
    o.triangleFace.push_back(uint32_t(f));
  }
  o.triangleMaterial.assign(12, 0);
  return o;
}

// Independent checks of what PreparedMesh promises, by brute force over all pairs.
// Does prepared triangle i of a unit cube (corners at 0 and 1) wind outwards?
bool outward(const PreparedMesh& pm, size_t i) {
  const glm::uvec3 t = pm.triangles[i];
  const glm::vec3 a = pm.positions[t.x], b = pm.positions[t.y], c = pm.positions[t.z];
  return glm::dot(glm::cross(b - a, c - a), (a + b + c) / 3.0f - glm::vec3(0.5f)) > 0.0f;
}

void checkPrepared(const Scene& scene, const PreparedMesh& pm) {
  const size_t n = pm.triangles.size();
  ASSERT_EQ(pm.neighbours.size(), n);
  ASSERT_EQ(pm.triangleObject.size(), n);
  ASSERT_EQ(pm.triangleSource.size(), n);
  ASSERT_EQ(pm.triangleMaterial.size(), n);
  ASSERT_EQ(pm.cornerNormals.size(), 3 * n);
  ASSERT_EQ(pm.cornerUVs.size(), 3 * n);
  ASSERT_EQ(pm.vertexWeld.size(), pm.positions.size());
  // Accounting: every input triangle exactly once, kept or removed.
  ASSERT_EQ(pm.inputTriangles, scene.triangleCount());
  ASSERT_EQ(pm.triangles.size() + pm.removed.size(), scene.triangleCount());
  ASSERT_EQ(pm.sourceToPrepared.size(), scene.objects.size());
  std::set<std::pair<uint32_t, uint32_t>> seen;
  for (size_t i = 0; i < n; ++i) {
    EXPECT_TRUE(seen.insert({pm.triangleObject[i], pm.triangleSource[i]}).second);
    EXPECT_EQ(pm.sourceToPrepared[pm.triangleObject[i]][pm.triangleSource[i]], int32_t(i));
  }
  for (size_t k = 0; k < pm.removed.size(); ++k) {
    const RemovedTriangle& r = pm.removed[k];
    EXPECT_TRUE(seen.insert({r.object, r.triangle}).second);
    EXPECT_EQ(pm.sourceToPrepared[r.object][r.triangle], -1 - int32_t(k));
    if (r.reason == RemovalReason::Duplicate) {
      ASSERT_LT(r.twin, n);
      // Same three points as its twin, in some order.
      const Object& o = scene.objects[r.object];
      for (int c = 0; c < 3; ++c) {
        const glm::vec3 p = o.positions[o.triangles[r.triangle][c]];
        float best = 1e30f;
        for (int d = 0; d < 3; ++d)
          best = std::min(best, glm::length(pm.positions[pm.triangles[r.twin][d]] - p));
        EXPECT_LE(best, 1e-3f);
      }
    } else {
      EXPECT_EQ(r.twin, ~0u);
    }
  }
  EXPECT_EQ(seen.size(), scene.triangleCount());
  // Kept triangles sit on their input positions (up to welding) in input order, or turned over
  // (corners 1 and 2 swapped: PreparedMesh::reorientedTriangles of them).
  size_t turned = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const auto prev = std::make_pair(pm.triangleObject[i - 1], pm.triangleSource[i - 1]);
      EXPECT_LT(prev, std::make_pair(pm.triangleObject[i], pm.triangleSource[i]));
    }
    const Object& o = scene.objects[pm.triangleObject[i]];
    const glm::uvec3 in = o.triangles[pm.triangleSource[i]];
    auto offBy = [&](const int order[3]) {
      float worst = 0.0f;
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, glm::length(pm.positions[pm.triangles[i][c]] - o.positions[in[order[c]]]));
      return worst;
    };
    static const int kSame[3] = {0, 1, 2}, kTurned[3] = {0, 2, 1};
    if (offBy(kSame) <= 1e-3f) continue;
    EXPECT_LE(offBy(kTurned), 1e-3f) << "triangle " << i;
    ++turned;
  }
  // A degenerate kept triangle (repeated points) matches both orders: at least that many.
  EXPECT_LE(turned, pm.reorientedTriangles);
  // Edges: at most two triangles per vertex pair, opposite directions, and exactly these
  // pairs are neighbours.
  std::map<std::pair<uint32_t, uint32_t>, std::vector<std::pair<uint32_t, int>>> edges;
  for (uint32_t i = 0; i < n; ++i) {
    const glm::uvec3 t = pm.triangles[i];
    EXPECT_TRUE(t.x != t.y && t.y != t.z && t.z != t.x);
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back({i, k});
    }
  }
  for (const auto& [e, list] : edges) {
    ASSERT_LE(list.size(), 2u) << "edge " << e.first << "-" << e.second;
    if (list.size() == 2) {
      const auto [i, k] = list[0];
      const auto [j, l] = list[1];
      EXPECT_EQ(pm.triangles[i][k], pm.triangles[j][(l + 1) % 3]) << "inconsistent orientation";
      EXPECT_EQ(pm.neighbours[i][k], int(j));
      EXPECT_EQ(pm.neighbours[j][l], int(i));
    } else {
      EXPECT_EQ(pm.neighbours[list[0].first][list[0].second], -1);
    }
  }
  // Vertices: the triangles around each vertex are one fan (connected through edges at it).
  std::vector<std::vector<uint32_t>> around(pm.positions.size());
  for (uint32_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) around[pm.triangles[i][c]].push_back(i);
  for (uint32_t v = 0; v < pm.positions.size(); ++v) {
    const auto& ts = around[v];
    EXPECT_FALSE(ts.empty()) << "unused vertex " << v;
    if (ts.empty()) continue;
    std::set<uint32_t> reached = {ts[0]};
    std::vector<uint32_t> stack = {ts[0]};
    while (!stack.empty()) {
      const uint32_t t = stack.back();
      stack.pop_back();
      for (uint32_t s : ts) {
        if (reached.count(s)) continue;
        int shared = 0;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) shared += pm.triangles[t][a] == pm.triangles[s][b];
        if (shared >= 2) {
          reached.insert(s);
          stack.push_back(s);
        }
      }
    }
    EXPECT_EQ(reached.size(), ts.size()) << "vertex " << v << " has more than one fan";
  }
  // Same welded id, same position.
  std::map<uint32_t, glm::vec3> weldPos;
  for (size_t v = 0; v < pm.positions.size(); ++v) {
    auto [it, fresh] = weldPos.emplace(pm.vertexWeld[v], pm.positions[v]);
    if (!fresh) {
      EXPECT_EQ(it->second, pm.positions[v]);
    }
  }
}

}  // namespace

TEST(MeshPrepare, EmptyScene) {
  Scene s = makeScene({});
  PreparedMesh pm = prepareMesh(s);
  EXPECT_EQ(pm.inputTriangles, 0u);
  EXPECT_TRUE(pm.triangles.empty());
  MeshInfo info = analyzeScene(s);
  EXPECT_EQ(info.components, 0u);
  EXPECT_EQ(info.boundaryLoops, 0u);
}

TEST(MeshInfo, BowtieVertex) {
  // Two triangles sharing only the origin, in two objects (welded across objects).
  Scene s = makeScene({makeObject({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}),
                       makeObject({{0, 0, 0}, {-1, 0, 0}, {0, -1, 0}}, {{0, 1, 2}})});
  MeshInfo info = analyzeScene(s);
  EXPECT_EQ(info.objects, 2u);
  EXPECT_EQ(info.triangles, 2u);
  EXPECT_EQ(info.vertices, 6u);
  EXPECT_EQ(info.weldedVertices, 5u);
  EXPECT_EQ(info.nonManifoldVertices, 1u);
  EXPECT_EQ(info.nonManifoldEdges, 0u);
  EXPECT_EQ(info.components, 2u);
  EXPECT_EQ(info.boundaryLoops, 2u);
  EXPECT_EQ(info.tJunctions, 0u);
  PreparedMesh pm = prepareMesh(s);
  checkPrepared(s, pm);
  EXPECT_EQ(pm.positions.size(), 6u);
  EXPECT_EQ(pm.splitVertices, 1u);
  EXPECT_EQ(pm.vertexWeld[pm.triangles[0][0]], pm.vertexWeld[pm.triangles[1][0]]);
  EXPECT_NE(pm.triangles[0][0], pm.triangles[1][0]);
}

TEST(MeshInfo, ThreeFacesOnOneEdge) {
  Scene s = oneObject({{0, 0, 0}, {1, 0, 0}, {0.5f, 1, 0}, {0.5f, -1, 0}, {0.5f, 0, 1}},
                      {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  MeshInfo info = analyzeScene(s);
  EXPECT_EQ(info.nonManifoldEdges, 1u);
  EXPECT_EQ(info.nonManifoldVertices, 0u);
  EXPECT_EQ(info.inconsistentEdges, 0u);
  // The first two pair up (opposite directions); the third is cut off along the edge.
  EXPECT_EQ(info.components, 2u);
  EXPECT_EQ(info.boundaryLoops, 2u);
  PreparedMesh pm = prepareMesh(s);
  checkPrepared(s, pm);
  EXPECT_EQ(pm.neighbours[0][0], 1);
  EXPECT_EQ(pm.neighbours[1][0], 0);
  EXPECT_EQ(pm.neighbours[2], glm::ivec3(-1));
  EXPECT_EQ(pm.positions.size(), 7u);
  EXPECT_EQ(pm.splitVertices, 2u);
  EXPECT_EQ(pm.openMeshRefusals, 0u);
}

TEST(MeshInfo, FourFacesOnOneEdgePairGreedily) {
  // Directions along edge 0-1: +, +, -, -. Greedy pairing in input order: 0 with 2, 1 with 3.
  Scene s = oneObject({{0, 0, 0}, {1, 0, 0}, {0.5f, 1, 0}, {0.5f, 0, 1}, {0.5f, -1, 0}, {0.5f, 0, -1}},
                      {{0, 1, 2}, {0, 1, 3}, {1, 0, 4}, {1, 0, 5}});
  MeshInfo info = analyzeScene(s);
  EXPECT_EQ(info.nonManifoldEdges, 1u);
  EXPECT_EQ(info.components, 2u);
  PreparedMesh pm = prepareMesh(s);
  checkPrepared(s, pm);
  EXPECT_EQ(pm.neighbours[0][0], 2);
  EXPECT_EQ(pm.neighbours[1][0], 3);
}

TEST(MeshInfo, TJunction) {
  // Below: one triangle with the edge (0,0)-(2,0). Above: a strip of three triangles whose
  // vertex (1,0) lies in the middle of that edge. The welded edge is not shared, so the two
  // parts touch only at (0,0) and (2,0), which are therefore bowties too.
  Scene s = oneObject({{2, 0, 0}, {0, 0, 0}, {1, -1, 0}, {1, 0, 0}, {0.5f, 1, 0}, {1.5f, 1, 0},
                       {1.0f, 0.01f, 0.0f}},
                      {{0, 1, 2}, {1, 3, 4}, {3, 0, 5}, {3, 5, 4}});
  MeshInfo info = analyzeScene(s);
  EXPECT_EQ(info.tJunctions, 1u);
  EXPECT_EQ(info.nonManifoldVertices, 2u);
  EXPECT_EQ(info.nonManifoldEdges, 0u);
  EXPECT_EQ(info.components, 2u);
  EXPECT_EQ(info.boundaryLoops, 2u);
  EXPECT_EQ(info.vertices, 7u);  // the unused vertex (1, 0.01) counts as input, not as a T
  PreparedMesh pm = prepareMesh(s);
  checkPrepared(s, pm);
  // The T stays a border: the lower triangle has no neighbour.
  EXPECT_EQ(pm.neighbours[0], glm::ivec3(-1));
}

TEST(MeshInfo, TJunctionToleranceFollowsWeld) {
  // The middle vertex is 1e-4 above the lower edge: a T-junction only with a weld tolerance
  // of that order (relative to the diagonal, here about 2.83).
  Scene s = oneObject({{2, 0, 0}, {0, 0, 0}, {1, -1, 0}, {1, 1e-4f, 0}, {0.5f, 1, 0}, {1.5f, 1, 0}},
                      {{0, 1, 2}, {1, 3, 4}, {3, 0, 5}, {3, 5, 4}});
  EXPECT_EQ(analyzeScene(s).tJunctions, 0u);
  PrepareOptions po;
  po.weldTolerance = 1e-4;
  EXPECT_EQ(analyzeScene(s, po).tJunctions, 1u);
}

TEST(MeshInfo, TJunctionsMatchBruteForce) {
  // Long random triangles (edges crossing many grid cells), a cloud of small ones (a fine
  // grid), and small triangles with one corner placed on a long edge, or just off it.
  std::mt19937 rng(4242);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto rnd = [&] { return glm::vec3(u(rng), u(rng), u(rng)); };
  std::vector<glm::vec3> pts;
  std::vector<glm::uvec3> tris;
  auto add = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    const uint32_t n = uint32_t(pts.size());
    pts.insert(pts.end(), {a, b, c});
    tris.push_back({n, n + 1, n + 2});
  };
  for (int i = 0; i < 60; ++i) add(rnd(), rnd(), rnd());
  for (int i = 0; i < 800; ++i) {
    const glm::vec3 c = rnd();
    add(c, c + 0.01f * rnd(), c + 0.01f * rnd());
  }
  for (int i = 0; i < 200; ++i) {
    const glm::uvec3 t = tris[rng() % 60];
    const int k = int(rng() % 3);
    const glm::vec3 a = pts[t[k]], b = pts[t[(k + 1) % 3]];
    glm::vec3 on = a + u(rng) * (b - a);
    if (i % 2) on += glm::vec3(0.0f, 0.0f, 1e-4f);  // off the edge: not a T at the default
    add(on, on + 0.01f * rnd(), on + 0.01f * rnd());
  }
  Scene s = oneObject(pts, tris);
  const MeshInfo info = analyzeScene(s);
  ASSERT_EQ(info.weldedVertices, pts.size());  // nothing close enough to weld
  ASSERT_EQ(info.degenerateTriangles, 0u);
  // Brute force: every point against every edge (all edges are borders here).
  glm::vec3 lo = pts[0], hi = pts[0];
  for (const glm::vec3& p : pts) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const glm::dvec3 ext = glm::dvec3(hi) - glm::dvec3(lo);
  const double tol = 1e-6 * std::sqrt(glm::dot(ext, ext));
  size_t expected = 0;
  for (uint32_t v = 0; v < pts.size(); ++v) {
    const glm::dvec3 q(pts[v]);
    bool on = false;
    for (const glm::uvec3& t : tris)
      for (int k = 0; k < 3 && !on; ++k) {
        if (t[k] == v || t[(k + 1) % 3] == v) continue;
        const glm::dvec3 a(pts[t[k]]), b(pts[t[(k + 1) % 3]]);
        const double len2 = glm::dot(b - a, b - a);
        const double par = glm::dot(q - a, b - a) / len2;
        if (par <= 0.0 || par >= 1.0) continue;
        if (glm::length(q - a) <= tol || glm::length(q - b) <= tol) continue;
        on = glm::length(q - a - (b - a) * par) <= tol;
      }
    expected += on;
  }
  EXPECT_GE(expected, 90u);  // the 100 placed on an edge (a few may fall within tolerance of an end)
  EXPECT_LE(expected, 110u);
  EXPECT_EQ(info.tJunctions, expected);
}

TEST(MeshInfo, SliverKeptCollinearRemoved) {
  // A sliver of height 1e-3 (diagonal ~1.4, weld distance ~1.4e-6) has area: kept.
  Scene sliver = oneObject({{0, 0, 0}, {1, 0, 0}, {0.5f, 1e-3f, 0}, {0, 1, 0}}, {{0, 1, 2}});
  MeshInfo info = analyzeScene(sliver);
  EXPECT_EQ(info.degenerateTriangles, 0u);
  EXPECT_EQ(info.components, 1u);
  PreparedMesh pm = prepareMesh(sliver);
  EXPECT_EQ(pm.triangles.size(), 1u);
  // Exactly collinear, and a sliver thinner than the weld distance: zero area.
  Scene flat = oneObject({{0, 0, 0}, {1, 0, 0}, {0.5f, 0, 0}, {0.5f, 1e-7f, 0}, {0, 1, 0}},
                         {{0, 1, 2}, {0, 1, 3}});
  info = analyzeScene(flat);
  EXPECT_EQ(info.degenerateTriangles, 2u);
  pm = prepareMesh(flat);
  checkPrepared(flat, pm);
  EXPECT_EQ(pm.triangles.size(), 0u);
  EXPECT_EQ(pm.zeroAreaRemoved(), 2u);
  // With no weld tolerance only the exactly collinear one has zero area.
  PrepareOptions exact;
  exact.weldTolerance = 0.0;
  EXPECT_EQ(analyzeScene(flat, exact).degenerateTriangles, 1u);
}

TEST(MeshInfo, QuadGrid) {
  Scene s = makeScene({quadGrid(3)});
  MeshInfo info = analyzeScene(s);
  EXPECT_EQ(info.triangles, 18u);
  EXPECT_EQ(info.vertices, 16u);
  EXPECT_EQ(info.weldedVertices, 16u);
  EXPECT_EQ(info.polygonsTriangulated, 9u);
  EXPECT_EQ(info.components, 1u);
  EXPECT_EQ(info.boundaryLoops, 1u);
  EXPECT_EQ(info.nonManifoldEdges, 0u);
  EXPECT_EQ(info.nonManifoldVertices, 0u);
  EXPECT_EQ(info.tJunctions, 0u);
  EXPECT_EQ(info.degenerateTriangles, 0u);
  EXPECT_EQ(info.duplicateTriangles, 0u);
  EXPECT_EQ(info.boundsMin, glm::vec3(0.0f));
  EXPECT_EQ(info.boundsMax, glm::vec3(1.0f, 1.0f, 0.0f));
  PreparedMesh pm = prepareMesh(s);
  checkPrepared(s, pm);
  EXPECT_EQ(pm.positions.size(), 16u);
  size_t interior = 0;
  for (const glm::ivec3& n : pm.neighbours)
    for (int k = 0; k < 3; ++k) interior += n[k] >= 0;
  EXPECT_EQ(interior, 2u * 33u - 2u * 12u);  // 33 edges, 12 of them on the border
}

TEST(MeshInfo, ClosedCube) {
  Scene s = makeScene({cube()});
  MeshInfo info = analyzeScene(s);
  EXPECT_EQ(info.boundaryLoops, 0u);
  EXPECT_EQ(info.components, 1u);
  EXPECT_EQ(info.polygonsTriangulated, 6u);
  EXPECT_EQ(info.nonManifoldEdges, 0u);
  EXPECT_EQ(info.nonManifoldVertices, 0u);
  EXPECT_EQ(info.inconsistentEdges, 0u);
  PreparedMesh pm = prepareMesh(s);
  checkPrepared(s, pm);
  for (const glm::ivec3& n : pm.neighbours) EXPECT_TRUE(n.x >= 0 && n.y >= 0 && n.z >= 0);
  // The same cube as 6 objects with their own vertices: welding closes it.
  Object c = cube();
  std::vector<Object> faces;
  for (int f = 0; f < 6; ++f) {
    std::vector<glm::vec3> p;
    std::vector<glm::uvec3> t;
    for (int k = 0; k < 2; ++k) {
      glm::uvec3 tri;
      for (int j = 0; j < 3; ++j) {
        p.push_back(c.positions[c.triangles[2 * f + k][j]]);
        tri[j] = uint32_t(p.size() - 1);
      }
      t.push_back(tri);
    }
    faces.push_back(makeObject(p, t));
  }
  Scene split = makeScene(faces);
  info = analyzeScene(split);
  EXPECT_EQ(info.vertices, 36u);
  EXPECT_EQ(info.weldedVertices, 8u);
  EXPECT_EQ(info.boundaryLoops, 0u);
  EXPECT_EQ(info.components, 1u);
  checkPrepared(split, prepareMesh(split));
}

TEST(MeshPrepare, DuplicatesAndDegenerates) {
  Object o = quadGrid(1);  // triangles 0, 1
  o.triangles.push_back(o.triangles[0]);                                           // 2: duplicate of 0
  o.triangles.push_back({o.triangles[1].z, o.triangles[1].y, o.triangles[1].x});  // 3: reversed 1
  o.triangles.push_back({0, 0, 1});                                                // 4: repeated index
  o.positions.push_back({0.5f, 0.0f, 0.0f});                                       // 4: on edge 0-1
  o.triangles.push_back({0, 1, 4});                                                // 5: collinear
  o.triangles.push_back(o.triangles[0]);                                           // 6: duplicate of 0
  o.triangleMaterial.assign(o.triangles.size(), 0);
  o.triangleFace.assign(o.triangles.size(), 0);
  Scene s = makeScene({o});
  MeshInfo info = analyzeScene(s);
  EXPECT_EQ(info.duplicateTriangles, 3u);
  EXPECT_EQ(info.degenerateTriangles, 2u);
  EXPECT_EQ(info.components, 1u);
  EXPECT_EQ(info.boundaryLoops, 1u);
  EXPECT_EQ(info.nonManifoldEdges, 0u);
  // Vertex 4 lies on the border edge 0-1, but only the removed collinear triangle uses it.
  EXPECT_EQ(info.tJunctions, 0u);
  PreparedMesh pm = prepareMesh(s);
  checkPrepared(s, pm);
  ASSERT_EQ(pm.triangles.size(), 2u);
  ASSERT_EQ(pm.removed.size(), 5u);
  EXPECT_EQ(pm.removed[0].triangle, 2u);
  EXPECT_EQ(pm.removed[0].reason, RemovalReason::Duplicate);
  EXPECT_EQ(pm.removed[0].twin, 0u);
  EXPECT_EQ(pm.removed[1].triangle, 3u);
  EXPECT_EQ(pm.removed[1].reason, RemovalReason::Duplicate);
  EXPECT_EQ(pm.removed[1].twin, 1u);
  EXPECT_EQ(pm.removed[2].triangle, 4u);
  EXPECT_EQ(pm.removed[2].reason, RemovalReason::ZeroArea);
  EXPECT_EQ(pm.removed[2].twin, ~0u);
  EXPECT_EQ(pm.removed[3].triangle, 5u);
  EXPECT_EQ(pm.removed[3].reason, RemovalReason::ZeroArea);
  EXPECT_EQ(pm.removed[4].triangle, 6u);
  EXPECT_EQ(pm.removed[4].twin, 0u);
  EXPECT_EQ(pm.zeroAreaRemoved(), 2u);
  EXPECT_EQ(pm.duplicatesRemoved(), 3u);
  EXPECT_EQ(pm.sourceToPrepared[0], (std::vector<int32_t>{0, 1, -1, -2, -3, -4, -5}));

  // Keeping everything: the repeated-index triangle gets its own vertices, the same-direction
  // duplicates are cut apart, the reversed one closes a two-sided pair.
  PrepareOptions keep;
  keep.removeDegenerate = false;
  keep.removeDuplicates = false;
  PreparedMesh all = prepareMesh(s, keep);
  checkPrepared(s, all);
  EXPECT_EQ(all.triangles.size(), 7u);
  EXPECT_TRUE(all.removed.empty());
  EXPECT_EQ(all.neighbours[4], glm::ivec3(-1));
}

TEST(MeshPrepare, InconsistentOrientationIsBorder) {
  // Two triangles on edge 0-1, both running 0 -> 1.
  Scene s = oneObject({{0, 0, 0}, {1, 0, 0}, {0.5f, 1, 0}, {0.5f, -1, 0}}, {{0, 1, 2}, {0, 1, 3}});
  PreparedMesh pm = prepareMesh(s);
  checkPrepared(s, pm);
  EXPECT_EQ(pm.inconsistentEdges, 1u);
  EXPECT_EQ(pm.neighbours[0], glm::ivec3(-1));
  EXPECT_EQ(pm.neighbours[1], glm::ivec3(-1));
  MeshInfo info = analyzeScene(s);
  EXPECT_EQ(info.inconsistentEdges, 1u);
  EXPECT_EQ(info.components, 2u);
  EXPECT_EQ(info.nonManifoldVertices, 0u);
}

TEST(MeshPrepare, ReversedFacesOfASolidAreTurnedOver) {
  // A unit cube, outward; then the same with its top quad reversed (two triangles, four
  // inconsistent edges around it): the top is turned back, every normal points out again, the
  // four edges pair like the others (a closed cube, no border) and nothing else moves. A cube
  // reversed on most of its surface is turned the right way too. Open sheets: below.
  const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  const std::vector<glm::uvec3> bottom = {{0, 2, 3}, {0, 3, 1}}, top = {{4, 5, 7}, {4, 7, 6}},
                                sides = {{0, 1, 5}, {0, 5, 4}, {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  auto cube = [&](bool withBottom, bool reversedTop) {
    std::vector<glm::uvec3> t = sides;
    if (withBottom) t.insert(t.end(), bottom.begin(), bottom.end());
    for (glm::uvec3 q : top) t.push_back(reversedTop ? glm::uvec3(q.x, q.z, q.y) : q);
    return oneObject(p, t);
  };
  const Scene good = cube(true, false), bad = cube(true, true);
  const PreparedMesh g = prepareMesh(good), b = prepareMesh(bad);
  checkPrepared(bad, b);
  EXPECT_EQ(g.inconsistentEdges, 0u);
  EXPECT_EQ(g.reorientedTriangles, 0u);
  EXPECT_EQ(b.inconsistentEdges, 4u);
  EXPECT_EQ(b.reorientedTriangles, 2u);
  EXPECT_EQ(b.inconsistentBorders, 0u);
  const MeshInfo bi = analyzeScene(bad);
  EXPECT_EQ(bi.inconsistentEdges, 4u);
  EXPECT_EQ(bi.reorientedTriangles, 2u);
  EXPECT_EQ(bi.boundaryLoops, 0u);  // the turned top's edges pair: a closed cube
  ASSERT_EQ(b.triangles.size(), 12u);
  for (size_t i = 0; i < 12; ++i) EXPECT_TRUE(outward(b, i)) << i;
  // Every edge pairs, as on the good cube, whose vertices the turned cube shares one for one;
  // the sides are untouched.
  EXPECT_EQ(b.positions.size(), g.positions.size());
  for (size_t i = 0; i < 12; ++i) EXPECT_EQ(std::count(&b.neighbours[i].x, &b.neighbours[i].x + 3, -1), 0) << i;
  for (size_t i = 0; i < 8; ++i) EXPECT_EQ(b.triangles[i], g.triangles[i]) << i;
  // Reversed on most of its surface (the four sides, 8 of 12 triangles): the sides are the ones
  // turned (the enclosed volume decides, not the smaller area), and the cube faces outwards.
  {
    std::vector<glm::uvec3> t;
    for (glm::uvec3 q : sides) t.push_back(glm::uvec3(q.x, q.z, q.y));
    t.insert(t.end(), bottom.begin(), bottom.end());
    t.insert(t.end(), top.begin(), top.end());
    const Scene mostly = oneObject(p, t);
    const PreparedMesh m = prepareMesh(mostly);
    checkPrepared(mostly, m);
    EXPECT_EQ(m.reorientedTriangles, 8u);
    EXPECT_EQ(m.inconsistentBorders, 0u);
    for (size_t i = 0; i < 12; ++i) EXPECT_TRUE(outward(m, i)) << i;
  }
  // An open box (no bottom) whose reversed top is enclosed by the reversed edges: a piece of the
  // box's sheet wound the other way, turned as on the closed cube.
  const Scene openBad = cube(false, true);
  const PreparedMesh o = prepareMesh(openBad);
  checkPrepared(openBad, o);
  EXPECT_EQ(o.inconsistentEdges, 4u);
  EXPECT_EQ(o.reorientedTriangles, 2u);
  EXPECT_EQ(o.inconsistentBorders, 0u);
  for (size_t i = 0; i < o.triangles.size(); ++i) EXPECT_TRUE(outward(o, i)) << i;
  // Two open quads meeting on one edge, the second wound against the first: a separate part
  // along a seam (one reversed edge, two free ones per triangle side), which keeps its windings.
  {
    const Scene seam = oneObject({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0.5f}, {2, 1, 0.5f}},
                                 {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}});
    Scene flipped = seam;
    for (size_t t = 2; t < 4; ++t) std::swap(flipped.objects[0].triangles[t].y, flipped.objects[0].triangles[t].z);
    const PreparedMesh m = prepareMesh(flipped);
    checkPrepared(flipped, m);
    EXPECT_EQ(m.inconsistentEdges, 1u);
    EXPECT_EQ(m.reorientedTriangles, 0u);
    EXPECT_EQ(m.inconsistentBorders, 1u);
  }
  // The open box with input normals: where they point outwards everywhere (the modeller's front,
  // against the reversed top's winding), the top turns and its edges pair; where they follow each
  // triangle's winding they say each triangle's front, and the top keeps its winding.
  for (bool outwardNormals : {true, false}) {
    SCOPED_TRACE(outwardNormals);
    Scene withNormals = openBad;
    Object& ob = withNormals.objects[0];
    for (const glm::uvec3& t : ob.triangles) {
      const glm::vec3 a = ob.positions[t.x], b = ob.positions[t.y], c = ob.positions[t.z];
      glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
      if (outwardNormals && glm::dot(n, (a + b + c) / 3.0f - glm::vec3(0.5f)) < 0.0f) n = -n;
      for (int k = 0; k < 3; ++k) ob.cornerNormals.push_back(n);
    }
    const PreparedMesh m = prepareMesh(withNormals);
    checkPrepared(withNormals, m);
    EXPECT_EQ(m.inconsistentEdges, 4u);
    EXPECT_EQ(m.reorientedTriangles, outwardNormals ? 2u : 0u);
    EXPECT_EQ(m.inconsistentBorders, outwardNormals ? 0u : 4u);
    if (outwardNormals) {
      for (size_t i = 0; i < m.triangles.size(); ++i) EXPECT_TRUE(outward(m, i)) << i;
    }
  }
}

TEST(MeshPrepare, InsideOutPartsTurnWhereTheirNormalsFaceOutwards) {
  // A closed cube wound inwards all over (no reversed edge: every edge pairs), as an exporter
  // writes a mirrored part when it flips the windings and not the normals. With outward normals
  // it is turned over; with normals that follow its windings (a room seen from within, or a
  // cavity) or none, it stays and is counted. An outward cube is left alone.
  const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  const std::vector<glm::uvec3> cubeOut = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                                           {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  std::vector<glm::uvec3> cubeIn;
  for (glm::uvec3 q : cubeOut) cubeIn.push_back(glm::uvec3(q.x, q.z, q.y));
  // normals: 0 none, 1 outward (from the centre), -1 inward.
  auto cube = [&](const std::vector<glm::uvec3>& tris, int normals) {
    Scene s = oneObject(p, tris);
    if (normals != 0)
      for (const glm::uvec3& t : tris) {
        const glm::vec3 c = (p[t.x] + p[t.y] + p[t.z]) / 3.0f - glm::vec3(0.5f);
        glm::vec3 n(0.0f);
        const int axis = std::abs(c.x) > std::abs(c.y) ? (std::abs(c.x) > std::abs(c.z) ? 0 : 2) : (std::abs(c.y) > std::abs(c.z) ? 1 : 2);
        n[axis] = c[axis] > 0 ? 1.0f : -1.0f;
        for (int k = 0; k < 3; ++k) s.objects[0].cornerNormals.push_back(float(normals) * n);
      }
    return s;
  };
  {
    const Scene s = cube(cubeIn, 1);
    const PreparedMesh m = prepareMesh(s);
    checkPrepared(s, m);
    EXPECT_EQ(m.inconsistentEdges, 0u);
    EXPECT_EQ(m.reorientedTriangles, 12u);
    EXPECT_EQ(m.insideOutTurned, 12u);
    EXPECT_EQ(m.insideOutTurnedParts, 1u);
    EXPECT_EQ(m.insideOutParts, 0u);
    for (size_t i = 0; i < m.triangles.size(); ++i) EXPECT_TRUE(outward(m, i)) << i;
    // The outputs write them turned over, with their normals, which already faced outwards.
    Scene written = s;
    const auto turned = turnedInputTriangles(m);
    EXPECT_EQ(turned[0].size(), 12u);
    turnInputTriangles(written, turned);
    const MeshInfo wi = analyzeScene(written);
    EXPECT_EQ(wi.reorientedTriangles, 0u);
    EXPECT_EQ(wi.insideOutParts, 0u);
    EXPECT_EQ(written.objects[0].cornerNormals, s.objects[0].cornerNormals);
    const MeshInfo si = analyzeScene(s);
    EXPECT_EQ(si.insideOutTurnedParts, 1u);
  }
  for (int normals : {0, -1}) {
    SCOPED_TRACE(normals);
    const Scene s = cube(cubeIn, normals);
    const PreparedMesh m = prepareMesh(s);
    checkPrepared(s, m);
    EXPECT_EQ(m.reorientedTriangles, 0u);
    EXPECT_EQ(m.insideOutTurned, 0u);
    EXPECT_EQ(m.insideOutParts, 1u);
    for (size_t i = 0; i < m.triangles.size(); ++i) EXPECT_FALSE(outward(m, i)) << i;
    EXPECT_EQ(analyzeScene(s).insideOutParts, 1u);
  }
  for (int normals : {0, 1, -1}) {
    SCOPED_TRACE(normals);
    const PreparedMesh m = prepareMesh(cube(cubeOut, normals));
    EXPECT_EQ(m.reorientedTriangles, 0u);
    EXPECT_EQ(m.insideOutParts, 0u);
    EXPECT_EQ(m.insideOutTurnedParts, 0u);
  }
}

TEST(MeshPrepare, BackwardSheetsTurnWhereTheirNormalsSayTheirFront) {
  // A single-sided panel (an arched 6 x 4 grid, open, no reversed edge) wound downwards all over,
  // as a CAD exporter writes a car's mirrored roof panel when it flips the windings and not the
  // normals, which point up. It was kept and lit on its inside (sky 0.139 where the outside's is
  // 0.317, found baking such a roof under sky and sun). With upward normals it is turned over and
  // counted; with normals that follow the windings, or none, it keeps them; an upward-wound
  // panel with upward normals is left alone.
  std::vector<glm::vec3> p;
  std::vector<glm::vec3> up;
  const int nu = 6, nv = 4;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const float a = (float(j) / nv - 0.5f) * 1.2f;
      p.push_back({float(i) / nu, std::cos(a), std::sin(a)});
      up.push_back(glm::normalize(glm::vec3(0, std::cos(a), std::sin(a))));
    }
  std::vector<glm::uvec3> down, upward;
  auto at = [&](int i, int j) { return uint32_t(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      // (x, then along the arch): cross((1,0,0), (0,-sin,cos)) faces the arch's centre (down).
      down.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      down.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  for (glm::uvec3 t : down) upward.push_back({t.x, t.z, t.y});
  auto sheet = [&](const std::vector<glm::uvec3>& tris, int normals) {   // normals: 1 up, -1 down, 0 none
    Scene s = oneObject(p, tris);
    if (normals != 0)
      for (const glm::uvec3& t : tris)
        for (int k = 0; k < 3; ++k) s.objects[0].cornerNormals.push_back(float(normals) * up[t[k]]);
    return s;
  };
  auto facesUp = [](const PreparedMesh& m, size_t i) {
    const glm::uvec3 t = m.triangles[i];
    const glm::vec3 a = m.positions[t.x], b = m.positions[t.y], c = m.positions[t.z];
    return glm::dot(glm::cross(b - a, c - a), (a + b + c) / 3.0f) > 0.0f;   // away from the arch's axis
  };
  {
    const Scene s = sheet(down, 1);
    const PreparedMesh m = prepareMesh(s);
    checkPrepared(s, m);
    EXPECT_EQ(m.inconsistentEdges, 0u);
    EXPECT_EQ(m.reorientedTriangles, down.size());
    EXPECT_EQ(m.backwardSheetsTurned, down.size());
    EXPECT_EQ(m.backwardSheetsTurnedParts, 1u);
    EXPECT_EQ(m.insideOutTurned, 0u);
    for (size_t i = 0; i < m.triangles.size(); ++i) EXPECT_TRUE(facesUp(m, i)) << i;
    EXPECT_EQ(analyzeScene(s).backwardSheetsTurnedParts, 1u);
    // The outputs write it turned over: read again, nothing is left to turn.
    Scene written = s;
    turnInputTriangles(written, turnedInputTriangles(m));
    EXPECT_EQ(analyzeScene(written).reorientedTriangles, 0u);
  }
  for (int normals : {0, -1}) {
    SCOPED_TRACE(normals);
    const PreparedMesh m = prepareMesh(sheet(down, normals));
    EXPECT_EQ(m.reorientedTriangles, 0u);
    EXPECT_EQ(m.backwardSheetsTurnedParts, 0u);
    for (size_t i = 0; i < m.triangles.size(); ++i) EXPECT_FALSE(facesUp(m, i)) << i;
  }
  const PreparedMesh good = prepareMesh(sheet(upward, 1));
  EXPECT_EQ(good.reorientedTriangles, 0u);
  EXPECT_EQ(good.backwardSheetsTurnedParts, 0u);
}

TEST(MeshPrepare, WeldToleranceOption) {
  // Two unit triangles sharing an edge, the second's copy of it moved by 1e-5 (relative to a
  // diagonal of sqrt(2)).
  const float e = 1e-5f;
  Scene s = makeScene({makeObject({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}),
                       makeObject({{1, e, 0}, {e, 1, 0}, {1, 1, 0}}, {{0, 2, 1}})});
  PrepareOptions po;
  EXPECT_EQ(analyzeScene(s, po).weldedVertices, 6u);
  EXPECT_EQ(analyzeScene(s, po).components, 2u);
  po.weldTolerance = 1e-4;
  MeshInfo info = analyzeScene(s, po);
  EXPECT_EQ(info.weldedVertices, 4u);
  EXPECT_EQ(info.components, 1u);
  PreparedMesh pm = prepareMesh(s, po);
  checkPrepared(s, pm);
  EXPECT_EQ(pm.neighbours[0][1], 1);
  // The welded point keeps the first input vertex's position exactly.
  EXPECT_EQ(pm.positions[pm.triangles[1][0]], glm::vec3(1, 0, 0));
  // 0 welds exact equality only (and -0 equals 0).
  Scene z = makeScene({makeObject({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}),
                       makeObject({{1, -0.0f, 0}, {0, 1, 0}, {1, 1, 0}}, {{0, 2, 1}})});
  po.weldTolerance = 0.0;
  EXPECT_EQ(analyzeScene(z, po).weldedVertices, 4u);
  // Absurd tolerances are refused with one line naming the scene.
  for (double bad : {-1.0, 0.5, std::nan("")}) {
    po.weldTolerance = bad;
    try {
      prepareMesh(s, po);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& err) {
      EXPECT_NE(std::string(err.what()).find("test: PrepareOptions::weldTolerance"), std::string::npos) << err.what();
    }
  }
}

TEST(MeshPrepare, WeldIsTransitiveAndChainsAcrossCells) {
  // Points 0.6 weld distances apart chain into one point.
  Scene s = oneObject({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  const double d = std::sqrt(2.0) * 1e-3;
  for (int i = 1; i <= 5; ++i) s.objects[0].positions.push_back({float(0.6 * d * i), 0.0f, 0.0f});
  PrepareOptions po;
  po.weldTolerance = 1e-3;
  EXPECT_EQ(analyzeScene(s, po).weldedVertices, 3u);
}

TEST(MeshPrepare, WeldMatchesBruteForce) {
  // Clustered random points, tolerances from exact to huge: both grid regimes (point by point,
  // and cells as clusters) must give the transitive closure of "distance <= weld distance".
  std::mt19937 rng(99);
  std::normal_distribution<float> blob(0.0f, 1.0f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int round = 0; round < 6; ++round) {
    std::vector<glm::vec3> pts;
    const int blobs = 1 + round;
    for (int b = 0; b < blobs; ++b) {
      const glm::vec3 c(u(rng), u(rng), u(rng));
      const float spread = 0.002f * float(1 + round * 5);
      for (int i = 0; i < 150; ++i) pts.push_back(c + spread * glm::vec3(blob(rng), blob(rng), blob(rng)));
    }
    for (int i = 0; i < 30; ++i) pts.push_back(pts[rng() % pts.size()]);  // exact repeats
    glm::vec3 lo = pts[0], hi = pts[0];
    for (const glm::vec3& p : pts) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    const glm::dvec3 ext = glm::dvec3(hi) - glm::dvec3(lo);
    const double diag = std::sqrt(glm::dot(ext, ext));
    for (double tol : {0.0, 1e-6, 1e-3, 5e-3, 0.02, 0.1}) {
      std::vector<int> parent(pts.size());
      for (size_t i = 0; i < pts.size(); ++i) parent[i] = int(i);
      auto root = [&](int x) {
        while (parent[x] != x) x = parent[x];
        return x;
      };
      const double wd = tol * diag;
      for (size_t i = 0; i < pts.size(); ++i)
        for (size_t j = i + 1; j < pts.size(); ++j) {
          const glm::dvec3 d = glm::dvec3(pts[i]) - glm::dvec3(pts[j]);
          if (glm::dot(d, d) <= wd * wd) parent[root(int(j))] = root(int(i));
        }
      size_t clusters = 0;
      for (size_t i = 0; i < pts.size(); ++i) clusters += root(int(i)) == int(i);
      Scene s = oneObject(pts, {{0, 1, 2}});
      PrepareOptions po;
      po.weldTolerance = tol;
      EXPECT_EQ(analyzeScene(s, po).weldedVertices, clusters) << "round " << round << " tolerance " << tol;
    }
  }
}

TEST(MeshPrepare, LargeWeldToleranceStaysFast) {
  // 80k vertices in a 200 x 200 grid of quads, welded at 1% and 10% of the diagonal: the dense
  // regime must not compare all pairs (that would be billions of distance tests).
  Object o = quadGrid(199);
  Scene s = makeScene({o});
  for (double tol : {0.01, 0.1}) {
    PrepareOptions po;
    po.weldTolerance = tol;
    const auto t0 = std::chrono::steady_clock::now();
    MeshInfo info = analyzeScene(s, po);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GE(info.weldedVertices, 1u);
    EXPECT_EQ(info.triangles, 2u * 199u * 199u);
    EXPECT_LT(secs, 20.0) << "tolerance " << tol;
    // Everything within 1% (0.014) of its neighbours chains: the grid spacing is 0.005.
    if (tol == 0.01) {
      EXPECT_EQ(info.weldedVertices, 1u);
    }
  }
}

TEST(MeshPrepare, BadInputThrowsOneLine) {
  Scene s = oneObject({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 3}});
  s.source = "broken.obj";
  try {
    prepareMesh(s);
    ADD_FAILURE();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos);
    EXPECT_EQ(m.rfind("broken.obj: object 0", 0), 0u) << m;
    EXPECT_NE(m.find("out of range"), std::string::npos) << m;
  }
  Scene nan = oneObject({{0, 0, 0}, {1, std::nanf(""), 0}, {0, 1, 0}}, {{0, 1, 2}});
  EXPECT_THROW(prepareMesh(nan), Error);
  Scene mat = oneObject({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  mat.objects[0].triangleMaterial[0] = 7;
  EXPECT_THROW(analyzeScene(mat), Error);
  Scene sizes = oneObject({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  sizes.objects[0].cornerNormals.resize(2);
  EXPECT_THROW(prepareMesh(sizes), Error);
}

TEST(MeshPrepare, OddGeometry) {
  // Every vertex at one point: the diagonal is 0, everything welds, nothing has area.
  Scene point = oneObject({{1, 2, 3}, {1, 2, 3}, {1, 2, 3}, {1, 2, 3}}, {{0, 1, 2}, {1, 2, 3}});
  PreparedMesh pm = prepareMesh(point);
  checkPrepared(point, pm);
  EXPECT_EQ(pm.zeroAreaRemoved(), 2u);
  MeshInfo info = analyzeScene(point);
  EXPECT_EQ(info.weldedVertices, 1u);
  EXPECT_EQ(info.components, 0u);
  // Near the float range: described, but not prepared (kMaxSceneExtent: the bake's floats overflow).
  Scene huge = oneObject({{-3e38f, 0, 0}, {3e38f, 0, 0}, {0, 3e38f, 0}, {0, 0, 1e-30f}, {1e-30f, 0, 1e-30f},
                          {0, 1e-30f, 1e-30f}},
                         {{0, 1, 2}, {3, 4, 5}, {0, 2, 1}});
  try {
    prepareMesh(huge);
    ADD_FAILURE() << "a model 6.7e38 across was prepared";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("units across"), std::string::npos) << e.what();
    EXPECT_EQ(e.kind(), Error::Input);
  }
  info = analyzeScene(huge);
  EXPECT_EQ(info.weldedVertices, 4u);
  EXPECT_EQ(info.components, 1u);
  // Tiny features next to huge ones, at the largest extent prepared.
  huge = oneObject({{-3e8f, 0, 0}, {3e8f, 0, 0}, {0, 3e8f, 0}, {0, 0, 1e-30f}, {1e-30f, 0, 1e-30f}, {0, 1e-30f, 1e-30f}},
                   {{0, 1, 2}, {3, 4, 5}, {0, 2, 1}});
  pm = prepareMesh(huge);
  checkPrepared(huge, pm);
  // The tiny triangle's corners weld into one point at this scale; the reversed copy of the
  // huge one is a duplicate.
  EXPECT_EQ(pm.triangles.size(), 1u);
  EXPECT_EQ(pm.zeroAreaRemoved(), 1u);
  EXPECT_EQ(pm.duplicatesRemoved(), 1u);
  info = analyzeScene(huge);
  EXPECT_EQ(info.weldedVertices, 4u);
  EXPECT_EQ(info.components, 1u);
  EXPECT_EQ(info.boundaryLoops, 1u);
  // Objects without triangles, and an object with unused vertices only.
  Scene empty = makeScene({Object{}, makeObject({{0, 0, 0}, {5, 5, 5}}, {}), quadGrid(1)});
  pm = prepareMesh(empty);
  checkPrepared(empty, pm);
  EXPECT_EQ(pm.sourceToPrepared[0].size(), 0u);
  EXPECT_EQ(pm.sourceToPrepared[2], (std::vector<int32_t>{0, 1}));
}

TEST(MeshPrepare, CornerAttributes) {
  Object o = quadGrid(1);
  o.cornerUVs = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  o.cornerNormals.assign(6, glm::vec3(0, 0, 2));
  o.cornerNormals[5] = glm::vec3(0.0f);  // unusable: falls back to the face normal
  Scene s = makeScene({o});
  s.materials.push_back(Material{});
  s.objects[0].triangleMaterial = {0, 1};
  PreparedMesh pm = prepareMesh(s);
  EXPECT_EQ(pm.cornerUVs[4], glm::vec2(1, 1));
  EXPECT_EQ(pm.cornerNormals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(pm.cornerNormals[5], glm::vec3(0, 0, 1));
  EXPECT_EQ(pm.triangleMaterial, (std::vector<uint32_t>{0, 1}));
  // Without input normals: the face normal (counter-clockwise seen from +z here).
  Scene plain = makeScene({quadGrid(1)});
  pm = prepareMesh(plain);
  for (const glm::vec3& n : pm.cornerNormals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
  for (const glm::vec2& uv : pm.cornerUVs) EXPECT_EQ(uv, glm::vec2(0));
  // cornerAttributes = false: neither is filled, everything else is the same.
  PrepareOptions geometryOnly;
  geometryOnly.cornerAttributes = false;
  const PreparedMesh full = prepareMesh(s), bare = prepareMesh(s, geometryOnly);
  EXPECT_TRUE(bare.cornerNormals.empty());
  EXPECT_TRUE(bare.cornerUVs.empty());
  EXPECT_EQ(bare.positions, full.positions);
  EXPECT_EQ(bare.triangles, full.triangles);
  EXPECT_EQ(bare.neighbours, full.neighbours);
  EXPECT_EQ(bare.triangleMaterial, full.triangleMaterial);
  EXPECT_EQ(bare.triangleSource, full.triangleSource);
  EXPECT_EQ(bare.sourceToPrepared, full.sourceToPrepared);
}

TEST(MeshInfo, ConcavePolygon) {
  // An L-shaped hexagon, triangulated by ear clipping (not a fan: a fan from vertex 1 would
  // leave the polygon).
  const std::vector<glm::vec3> poly = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  const std::vector<uint32_t> idx = triangulatePolygon(poly);
  ASSERT_EQ(idx.size(), 12u);
  Object o;
  o.positions = poly;
  double area = 0.0;
  for (size_t t = 0; t < idx.size(); t += 3) {
    o.triangles.push_back({idx[t], idx[t + 1], idx[t + 2]});
    const glm::vec3 n = glm::cross(poly[idx[t + 1]] - poly[idx[t]], poly[idx[t + 2]] - poly[idx[t]]);
    EXPECT_GT(n.z, 0.0f);  // same orientation as the polygon
    area += 0.5 * n.z;
    const glm::vec3 c = (poly[idx[t]] + poly[idx[t + 1]] + poly[idx[t + 2]]) / 3.0f;
    EXPECT_FALSE(c.x > 1.0f && c.y > 1.0f) << "triangle outside the L";
  }
  EXPECT_NEAR(area, 3.0, 1e-6);
  o.triangleFace.assign(4, 0);
  o.triangleMaterial.assign(4, 0);
  Scene s = makeScene({o});
  MeshInfo info = analyzeScene(s);
  EXPECT_EQ(info.polygonsTriangulated, 1u);
  EXPECT_EQ(info.components, 1u);
  EXPECT_EQ(info.boundaryLoops, 1u);
  EXPECT_EQ(info.tJunctions, 0u);
  EXPECT_EQ(info.nonManifoldVertices, 0u);
  checkPrepared(s, prepareMesh(s));
}

TEST(MeshPrepare, RandomSoupsBecomeManifold) {
  // Random triangles over few points: many non-manifold edges, bowties, inconsistent
  // orientations, duplicates and degenerates. The independent checker must always pass.
  std::mt19937 rng(12345);
  size_t refusals = 0, splits = 0;
  for (int round = 0; round < 200; ++round) {
    const int np = 5 + round % 7;
    std::vector<glm::vec3> pts;
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int i = 0; i < np; ++i) pts.push_back({u(rng), u(rng), u(rng)});
    std::vector<Object> objects;
    const int nobj = 1 + round % 3;
    for (int ob = 0; ob < nobj; ++ob) {
      std::vector<glm::uvec3> tris;
      std::uniform_int_distribution<uint32_t> pick(0, uint32_t(np - 1));
      const int nt = 5 + int(rng() % 40);
      for (int t = 0; t < nt; ++t) tris.push_back({pick(rng), pick(rng), pick(rng)});
      objects.push_back(makeObject(pts, tris));
    }
    Scene s = makeScene(objects);
    for (int mode = 0; mode < 2; ++mode) {
      PrepareOptions po;
      po.removeDegenerate = po.removeDuplicates = mode == 0;
      SCOPED_TRACE("round " + std::to_string(round) + " mode " + std::to_string(mode));
      PreparedMesh pm = prepareMesh(s, po);
      checkPrepared(s, pm);
      if (::testing::Test::HasFatalFailure() || ::testing::Test::HasNonfatalFailure()) return;
      refusals += pm.openMeshRefusals;
      splits += pm.splitVertices;
      MeshInfo info = analyzeScene(s, po);
      EXPECT_EQ(info.triangles, s.triangleCount());
      EXPECT_EQ(pm.nonManifoldEdges, info.nonManifoldEdges);
    }
  }
  // The soups must reach both repair paths: fan splitting and OpenMesh's refusals.
  EXPECT_GT(splits, 0u);
  EXPECT_GT(refusals, 0u);
}

TEST(MeshPrepare, Deterministic) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<uint32_t> pick(0, 30);
  Object o = quadGrid(5);
  for (int t = 0; t < 40; ++t) o.triangles.push_back({pick(rng), pick(rng), pick(rng)});
  o.triangleMaterial.assign(o.triangles.size(), 0);
  o.triangleFace.assign(o.triangles.size(), 0);
  Scene s = makeScene({o, quadGrid(4, 1.0f, {0.5f, 0.5f, 0.0f})});
  PreparedMesh a = prepareMesh(s), b = prepareMesh(s);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.neighbours, b.neighbours);
  EXPECT_EQ(a.vertexWeld, b.vertexWeld);
  EXPECT_EQ(a.sourceToPrepared, b.sourceToPrepared);
}

namespace {
// A wavy n x n grid (2 n^2 triangles), mildly non-planar so no triangle is degenerate.
Scene bigGrid(int n) {
  Object o;
  o.positions.reserve(size_t(n + 1) * (n + 1));
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x)
      o.positions.push_back({float(x), float(y), 0.1f * std::sin(0.05f * x) * std::cos(0.07f * y)});
  auto id = [n](int x, int y) { return uint32_t(y * (n + 1) + x); };
  o.triangles.reserve(size_t(2) * n * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      o.triangles.push_back({id(x, y), id(x + 1, y), id(x + 1, y + 1)});
      o.triangles.push_back({id(x, y), id(x + 1, y + 1), id(x, y + 1)});
    }
  o.triangleMaterial.assign(o.triangles.size(), 0);
  return makeScene({o});
}

// CPU seconds of this thread: wall time on a shared machine says little.
double cpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

void timeGrid(int n) {
  Scene s = bigGrid(n);
  const auto w0 = std::chrono::steady_clock::now();
  const double t0 = cpuSeconds();
  PreparedMesh pm = prepareMesh(s);
  const double t1 = cpuSeconds();
  MeshInfo info = analyzeScene(s);
  const double t2 = cpuSeconds();
  const auto w2 = std::chrono::steady_clock::now();
  EXPECT_EQ(pm.triangles.size(), size_t(2) * n * n);
  EXPECT_EQ(info.components, 1u);
  EXPECT_EQ(info.boundaryLoops, 1u);
  EXPECT_EQ(info.tJunctions, 0u);
  std::printf("[ mesh ] %zu triangles: prepareMesh %.3f CPU-s, analyzeScene %.3f CPU-s (both: %.3f s wall)\n",
              pm.triangles.size(), t1 - t0, t2 - t1, std::chrono::duration<double>(w2 - w0).count());
}
}  // namespace

TEST(MeshPrepare, ScalesToLargeGrid) { timeGrid(150); }  // 45k triangles: quick, prints the time

// 1M triangles: run with --gtest_also_run_disabled_tests (Release) to measure.
TEST(MeshPrepare, DISABLED_OneMillionTriangles) { timeGrid(708); }
