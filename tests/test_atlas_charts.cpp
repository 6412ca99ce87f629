// CPU parts of the atlas: initial charts, the two-seed split, LSCM, measures, minimal rectangles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>

#include "atlas/chart.h"
#include "test_atlas_support.h"

using namespace radatlas;
using namespace radatlas::atlas;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<uint32_t> allTriangles(const PreparedMesh& m) {
  std::vector<uint32_t> t(m.triangles.size());
  std::iota(t.begin(), t.end(), 0u);
  return t;
}

void cube(std::vector<glm::vec3>& pos, std::vector<glm::uvec3>& tris) {
  pos = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int q[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (auto& f : q) {
    tris.push_back(glm::uvec3(f[0], f[1], f[2]));
    tris.push_back(glm::uvec3(f[0], f[2], f[3]));
  }
}

bool edgeConnected(const ChartMesh& whole, const std::vector<uint32_t>& part) {
  std::set<uint32_t> in(part.begin(), part.end());
  std::vector<int> local;
  for (size_t i = 0; i < whole.triangles.size(); ++i) local.push_back(in.count(whole.triangles[i]) ? 1 : 0);
  size_t start = std::find(local.begin(), local.end(), 1) - local.begin();
  std::vector<uint32_t> stack{uint32_t(start)};
  local[start] = 2;
  size_t seen = 1;
  while (!stack.empty()) {
    const uint32_t t = stack.back();
    stack.pop_back();
    for (int k = 0; k < 3; ++k) {
      const int o = whole.adj[t][k];
      if (o >= 0 && local[size_t(o)] == 1) local[size_t(o)] = 2, ++seen, stack.push_back(uint32_t(o));
    }
  }
  return seen == part.size();
}

}  // namespace

TEST(AtlasCharts, CubeCutsAtCreasesOnly) {
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  cube(pos, tris);
  const PreparedMesh m = test::makePrepared(pos, tris);
  EXPECT_EQ(initialCharts(m, 88.0f, true).size(), 6u);   // 90-degree edges are creases
  EXPECT_EQ(initialCharts(m, 180.0f, true).size(), 1u);  // no cut: one closed component
  const auto c = extractChart(m, allTriangles(m));
  EXPECT_EQ(c.boundaryEdges, 0u);
  EXPECT_EQ(c.vertices.size(), 8u);
}

TEST(AtlasCharts, MaterialBordersCutWhenAsked) {
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  test::grid(4, 4, [](double u, double v) { return glm::vec3(float(u), float(v), 0.0f); }, pos, tris);
  std::vector<uint32_t> mat(tris.size(), 0);
  for (size_t t = 0; t < tris.size() / 2; ++t) mat[t] = 1;
  const PreparedMesh m = test::makePrepared(pos, tris, mat);
  EXPECT_EQ(initialCharts(m, 88.0f, true).size(), 2u);
  EXPECT_EQ(initialCharts(m, 88.0f, false).size(), 1u);
}

TEST(AtlasCharts, SplitIsTwoContiguousHalvesAndDeterministic) {
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  test::sphere(12, 24, 1.0f, pos, tris);
  const PreparedMesh m = test::makePrepared(pos, tris);
  const ChartMesh c = extractChart(m, allTriangles(m));
  ASSERT_EQ(c.boundaryEdges, 0u);
  for (uint64_t seed : {1ull, 2ull, 99ull}) {
    const auto [a, b] = splitChart(c, seed);
    ASSERT_FALSE(a.empty());
    ASSERT_FALSE(b.empty());
    EXPECT_EQ(a.size() + b.size(), tris.size());
    std::vector<uint32_t> all(a);
    all.insert(all.end(), b.begin(), b.end());
    std::sort(all.begin(), all.end());
    EXPECT_EQ(all, allTriangles(m));
    EXPECT_TRUE(edgeConnected(c, a));
    EXPECT_TRUE(edgeConnected(c, b));
    // Two seeds far apart on a sphere: roughly halves.
    EXPECT_GT(std::min(a.size(), b.size()), tris.size() / 4);
    const auto again = splitChart(c, seed);
    EXPECT_EQ(again.first, a);
    EXPECT_EQ(again.second, b);
  }
}

TEST(AtlasCharts, SplitBorderHasNoTeeth) {
  // A finely triangulated sheet (and a sphere): the flood from two seeds meets along a zigzag front
  // one triangle deep. After the split no triangle has more edge neighbours in the other half than
  // in its own (such a tooth costs the packer a gutter round it), and the halves stay connected.
  std::vector<glm::vec3> pos[2];
  std::vector<glm::uvec3> tris[2];
  test::grid(40, 25, [](double u, double v) { return glm::vec3(float(2 * u), float(v), 0.0f); }, pos[0], tris[0]);
  test::sphere(20, 40, 1.0f, pos[1], tris[1]);
  for (int k = 0; k < 2; ++k) {
    const PreparedMesh m = test::makePrepared(pos[k], tris[k]);
    const ChartMesh c = extractChart(m, allTriangles(m));
    for (uint64_t seed : {1ull, 5ull, 17ull}) {
      const auto [a, b] = splitChart(c, seed);
      ASSERT_FALSE(a.empty());
      ASSERT_FALSE(b.empty());
      EXPECT_TRUE(edgeConnected(c, a));
      EXPECT_TRUE(edgeConnected(c, b));
      std::vector<int> half(c.tri.size(), 0);
      const std::set<uint32_t> inB(b.begin(), b.end());
      for (size_t t = 0; t < c.tri.size(); ++t) half[t] = inB.count(c.triangles[t]) ? 1 : 0;
      size_t teeth = 0, border = 0;
      for (size_t t = 0; t < c.tri.size(); ++t) {
        int own = 0, across = 0;
        for (int e = 0; e < 3; ++e)
          if (const int o = c.adj[t][e]; o >= 0) (half[size_t(o)] == half[t] ? own : across) += 1;
        teeth += across > own;
        border += size_t(across);
      }
      EXPECT_GT(border, 0u);
      // Only a seed may be a tooth (seeds never move).
      EXPECT_LE(teeth, 2u) << "mesh " << k << " seed " << seed;
    }
  }
}

TEST(AtlasCharts, TubeIsAnAnnulusSplitAlongItsLength) {
  // A tube of 24 x 60 quads, radius 0.5, 10 long: two boundary loops, V - E + F = 0.
  const PreparedMesh m = test::tubeMesh(24, 60, 0.5, 10);
  const ChartMesh c = extractChart(m, allTriangles(m));
  ASSERT_TRUE(isAnnulus(c));
  const auto [a, b] = splitAnnulus(c, 5);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(a.size() + b.size(), m.triangles.size());
  EXPECT_TRUE(edgeConnected(c, a));
  EXPECT_TRUE(edgeConnected(c, b));
  // Each half runs the tube's whole length (a half-tube, a disk), not a ring of it.
  for (const std::vector<uint32_t>* half : {&a, &b}) {
    const ChartMesh h = extractChart(m, *half);
    EXPECT_FALSE(isAnnulus(h));
    float zlo = 1e9f, zhi = -1e9f;
    for (const glm::dvec3& p : h.pos) zlo = std::min(zlo, float(p.z)), zhi = std::max(zhi, float(p.z));
    EXPECT_LT(zlo, 1e-4f);
    EXPECT_GT(zhi, 10.0f - 1e-4f);
    EXPECT_GT(half->size(), m.triangles.size() / 3);
  }
  // Not annuli: a flat strip (one loop), a closed sphere (no loop).
  std::vector<glm::vec3> p2;
  std::vector<glm::uvec3> t2;
  test::grid(8, 2, [](double u, double v) { return glm::vec3(float(u), float(v), 0.0f); }, p2, t2);
  const PreparedMesh flat = test::makePrepared(p2, t2);
  EXPECT_FALSE(isAnnulus(extractChart(flat, allTriangles(flat))));
  p2.clear(), t2.clear();
  test::sphere(8, 16, 1.0f, p2, t2);
  const PreparedMesh ball = test::makePrepared(p2, t2);
  EXPECT_FALSE(isAnnulus(extractChart(ball, allTriangles(ball))));
}

TEST(AtlasCharts, CutAcrossMakesPiecesOfAtMostTheLength) {
  // A 10 x 1 strip of 40 x 4 quads laid out by its own coordinates: pieces of at most 3 along x,
  // cut on the grid lines: 3, 3, 3 and the rest (1).
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  test::grid(40, 4, [](double u, double v) { return glm::vec3(float(10 * u), float(v), 0.0f); }, pos, tris);
  const PreparedMesh m = test::makePrepared(pos, tris);
  const ChartMesh c = extractChart(m, allTriangles(m));
  std::vector<glm::dvec2> uv(c.pos.size());
  for (size_t v = 0; v < uv.size(); ++v) uv[v] = glm::dvec2(c.pos[v].x, c.pos[v].y);
  const auto pieces = cutAcross(c, uv, glm::dvec2(10, 1), 3.0);
  ASSERT_EQ(pieces.size(), 4u);
  size_t total = 0;
  for (size_t i = 0; i < pieces.size(); ++i) {
    total += pieces[i].size();
    EXPECT_TRUE(edgeConnected(c, pieces[i]));
    const ChartMesh h = extractChart(m, pieces[i]);
    double lo = 1e9, hi = -1e9;
    for (const glm::dvec3& p : h.pos) lo = std::min(lo, p.x), hi = std::max(hi, p.x);
    EXPECT_LE(hi - lo, 3.0 + 1e-6);
    EXPECT_NEAR(hi - lo, i + 1 < pieces.size() ? 3.0 : 1.0, 1e-5);
  }
  EXPECT_EQ(total, tris.size());
  // No cut when the chart is no longer than the length.
  EXPECT_EQ(cutAcross(c, uv, glm::dvec2(10, 1), 10.5).size(), 1u);
}

TEST(AtlasCharts, SplitOfTwoTriangles) {
  const PreparedMesh m = test::makePrepared({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
  const ChartMesh c = extractChart(m, allTriangles(m));
  const auto [a, b] = splitChart(c, 7);
  EXPECT_EQ(a.size(), 1u);
  EXPECT_EQ(b.size(), 1u);
}

// A strip of long quads (each two triangles), each quad turned by `bendDegrees` about its edge
// with the previous one, like the bevels and curved panels of furniture and CAD models.
PreparedMesh foldedQuadStrip(int quads, double bendDegrees) {
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  double y = 0, z = 0, a = 0;
  for (int i = 0; i <= quads; ++i) {
    pos.push_back({0.0f, float(y), float(z)});
    pos.push_back({6.0f, float(y), float(z)});
    y += std::cos(a), z += std::sin(a);
    a += bendDegrees * kPi / 180.0;
  }
  for (int i = 0; i < quads; ++i) {
    const uint32_t v = uint32_t(2 * i);
    tris.push_back({v, v + 1, v + 3});
    tris.push_back({v, v + 3, v + 2});
  }
  return test::makePrepared(pos, tris);
}

TEST(AtlasCharts, SplitsFollowCreasesAndKeepPlanarQuadsWhole) {
  // Quad q is triangles 2q and 2q + 1: a split keeps it whole when both go to the same half.
  auto quadsCut = [](const std::pair<std::vector<uint32_t>, std::vector<uint32_t>>& h) {
    const std::set<uint32_t> first(h.first.begin(), h.first.end());
    int cut = 0;
    for (uint32_t t = 0; t < uint32_t(h.first.size() + h.second.size()); t += 2) cut += first.count(t) != first.count(t + 1);
    return cut;
  };
  for (double bend : {40.0, 10.0}) {  // over the split crease (30 degrees), and planar quads under it
    const PreparedMesh m = foldedQuadStrip(8, bend);
    const ChartMesh c = extractChart(m, allTriangles(m));
    int cutBefore = 0;
    for (uint64_t seed = 1; seed <= 8; ++seed) {
      const auto h = splitChart(c, seed, 30.0);
      ASSERT_FALSE(h.first.empty());
      ASSERT_FALSE(h.second.empty());
      EXPECT_EQ(quadsCut(h), 0) << "bend " << bend << " seed " << seed;
      EXPECT_TRUE(edgeConnected(c, h.first));
      EXPECT_TRUE(edgeConnected(c, h.second));
      EXPECT_GE(std::min(h.first.size(), h.second.size()), 2u);
      cutBefore += quadsCut(splitChart(c, seed));  // no creases: the seeds' bisector
    }
    // The case is one where the two-seed split alone cuts quads into triangles.
    EXPECT_GT(cutBefore, 0) << "bend " << bend;
  }
}

TEST(AtlasLscm, DevelopableSurfacesAreIsometric) {
  // A cylinder patch (quads between rulings are planar rectangles: exactly developable) and a
  // strip bent along a cone-free fold profile.
  struct Case { std::function<glm::vec3(double, double)> f; int nu, nv; };
  const std::vector<Case> cases = {
      {[](double u, double v) {
         const double a = u * 2.4;
         return glm::vec3(float(std::cos(a)), float(std::sin(a)), float(2 * v));
       }, 24, 10},
      {[](double u, double v) {
         // A bent strip: profile curve in x-z, extruded along y.
         const double a = 3.0 * u;
         return glm::vec3(float(u * 3), float(v), float(0.4 * std::sin(a * 2)));
       }, 40, 6},
  };
  for (const Case& k : cases) {
    std::vector<glm::vec3> pos;
    std::vector<glm::uvec3> tris;
    test::grid(k.nu, k.nv, k.f, pos, tris);
    const PreparedMesh m = test::makePrepared(pos, tris);
    const ChartMesh c = extractChart(m, allTriangles(m));
    ASSERT_GT(c.boundaryEdges, 0u);
    const ChartParam p = parameterizeChart(c);
    ASSERT_TRUE(p.solved);
    EXPECT_FALSE(p.planar);
    double worst = 0;
    for (const glm::uvec3& f : c.tri) {
      double s1, s2, det;
      triangleSingularValues(c.pos[f.x], c.pos[f.y], c.pos[f.z], p.uv[f.x], p.uv[f.y], p.uv[f.z], s1, s2, det);
      worst = std::max({worst, std::abs(s1 - 1), std::abs(s2 - 1)});
      EXPECT_GT(det, 0);
    }
    // Float positions limit the exactness of the developable input to about 1e-7.
    EXPECT_LT(worst, 1e-6);
    const ChartMeasure me = measureChart(c, p.uv);
    EXPECT_NEAR(std::sqrt(me.l2Sum / me.area3), 1.0, 1e-6);
    EXPECT_NEAR(me.areaDistortion, 1.0, 1e-6);
    EXPECT_EQ(me.flipped, 0u);
  }
}

TEST(AtlasLscm, PlanarChartIsProjected) {
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  test::grid(5, 3, [](double u, double v) { return glm::vec3(float(u * 2), float(v), float(u * 2 + v)); }, pos, tris);
  const PreparedMesh m = test::makePrepared(pos, tris);
  const ChartMesh c = extractChart(m, allTriangles(m));
  const ChartParam p = parameterizeChart(c);
  EXPECT_TRUE(p.planar);
  const ChartMeasure me = measureChart(c, p.uv);
  EXPECT_NEAR(me.areaDistortion, 1.0, 1e-9);
  EXPECT_NEAR(me.areaUV, me.area3, 1e-9 * me.area3);
}

TEST(AtlasLscm, HemisphereIsConformalAndUnflipped) {
  // Curved, not developable: LSCM keeps angles (small L2 excess), never flips here.
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  test::grid(32, 16, [](double u, double v) {
    const double ph = 2 * kPi * u, th = 0.5 * kPi * (0.05 + 0.95 * v);
    return glm::vec3(float(std::sin(th) * std::cos(ph)), float(std::sin(th) * std::sin(ph)), float(std::cos(th)));
  }, pos, tris, true);
  // The grid is an annulus (periodic in u); take the half of it as a disc-like chart.
  std::vector<uint32_t> half;
  for (uint32_t t = 0; t < tris.size(); ++t)
    if ((t / 2) % 32 < 16) half.push_back(t);
  const PreparedMesh m = test::makePrepared(pos, tris);
  const ChartMesh c = extractChart(m, half);
  const ChartParam p = parameterizeChart(c);
  ASSERT_TRUE(p.solved);
  const ChartMeasure me = measureChart(c, p.uv);
  EXPECT_EQ(me.flipped, 0u);
  EXPECT_LT(std::sqrt(me.l2Sum / me.area3), 1.01);
  EXPECT_NEAR(me.areaUV, me.area3, 1e-9 * me.area3);
}

TEST(AtlasLscm, SliverHeavyChartDoesNotFlip) {
  // A curved CAD-like patch: every grid row is fanned from one corner, making long slivers
  // (aspect ratios up to thousands) beside normal triangles.
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  const int n = 60;
  for (int j = 0; j <= 6; ++j)
    for (int i = 0; i <= n; ++i) {
      const double u = std::pow(double(i) / n, 3.0), v = double(j) / 6 * 0.02 + (j > 3 ? 0.5 * (j - 3) : 0);
      pos.push_back(glm::vec3(float(std::cos(u * 2)), float(std::sin(u * 2)), float(v + 0.1 * u * u)));
    }
  for (int j = 0; j < 6; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1) + 1, d = a + uint32_t(n + 1);
      tris.push_back({a, b, c});
      tris.push_back({a, c, d});
    }
  const PreparedMesh m = test::makePrepared(pos, tris);
  const ChartMesh c = extractChart(m, allTriangles(m));
  const ChartParam p = parameterizeChart(c);
  ASSERT_TRUE(p.solved);
  const ChartMeasure me = measureChart(c, p.uv);
  EXPECT_EQ(me.flipped, 0u);
  EXPECT_EQ(me.uvDegenerate, 0u);
}

TEST(AtlasGeometry, MinimalRectangleOfRotatedRectangle) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const double a = std::uniform_real_distribution<double>(-3, 3)(rng), w = 3, h = 1;
    std::vector<glm::dvec2> pts;
    for (int k = 0; k < 200; ++k) {
      const double x = std::uniform_real_distribution<double>(0, w)(rng), y = std::uniform_real_distribution<double>(0, h)(rng);
      pts.push_back(glm::dvec2(std::cos(a) * x - std::sin(a) * y, std::sin(a) * x + std::cos(a) * y));
    }
    for (glm::dvec2 c : {glm::dvec2(0, 0), glm::dvec2(w, 0), glm::dvec2(w, h), glm::dvec2(0, h)})
      pts.push_back(glm::dvec2(std::cos(a) * c.x - std::sin(a) * c.y, std::sin(a) * c.x + std::cos(a) * c.y));
    const MinRect r = minimalRectangle(pts);
    EXPECT_NEAR(r.width * r.height, w * h, 1e-9);
    std::vector<glm::dvec2> q = pts;
    const glm::dvec2 size = alignToRectangle(q, r.angle);
    EXPECT_NEAR(size.x * size.y, w * h, 1e-9);
    for (const glm::dvec2& p : q) EXPECT_GE(std::min(p.x, p.y), -1e-12);
  }
}

TEST(AtlasFold, BoundaryMeetsItselfOnlyWhereItFolds) {
  // A flat annulus sector (radii 1 to 1.25) of 2 pi + overlap radians, laid out as it lies:
  // every triangle keeps its orientation, and the ends overlap when overlap > 0.
  auto sector = [](double overlap, std::vector<glm::dvec2>& uv) {
    std::vector<glm::vec3> pos;
    std::vector<glm::uvec3> tris;
    test::grid(120, 2, [&](double u, double v) {
      const double a = (2 * M_PI + overlap) * u, r = 1.0 + 0.25 * v;
      return glm::vec3(float(r * std::cos(a)), float(r * std::sin(a)), 0.0f);
    }, pos, tris);
    const PreparedMesh m = test::makePrepared(pos, tris);
    std::vector<uint32_t> all(m.triangles.size());
    std::iota(all.begin(), all.end(), 0u);
    ChartMesh c = extractChart(m, all);
    uv.clear();
    for (uint32_t v : c.vertices) uv.emplace_back(m.positions[v].x, m.positions[v].y);
    return c;
  };
  std::vector<glm::dvec2> uv;
  ChartMesh c = sector(0.01, uv);
  EXPECT_TRUE(boundaryMeetsItself(c, uv, 0.0));
  c = sector(1e-4, uv);  // a sliver overlap: 1e-4 radians
  EXPECT_TRUE(boundaryMeetsItself(c, uv, 0.0));
  c = sector(-0.05, uv);  // a gap of 0.05 radians (at least 0.05 units) between the ends
  EXPECT_FALSE(boundaryMeetsItself(c, uv, 0.0));
  EXPECT_FALSE(boundaryMeetsItself(c, uv, 0.04));
  EXPECT_TRUE(boundaryMeetsItself(c, uv, 0.07));  // closer than eps counts as meeting
}

TEST(AtlasFold, FanOfMoreThanAFullTurnIsAFold) {
  // The fold assembly_1m kept after three repacks (atlas-metrics --explain, texel (1752, 1924)):
  // five triangles round one boundary vertex V whose corner angles sum to 361.3 degrees. The two
  // boundary edges at V (V-D, V-F) share V and never cross, so only the angle sum sees it.
  auto fan = [](const std::vector<glm::dvec2>& rim, bool closed, std::vector<glm::dvec2>& uv) {
    ChartMesh c;
    uv = {glm::dvec2(0.0)};
    for (const glm::dvec2& p : rim) uv.push_back(p);
    const uint32_t n = uint32_t(rim.size());
    for (uint32_t i = 0; i + 1 < n + (closed ? 1 : 0); ++i) c.tri.push_back(glm::uvec3(0, 1 + i, 1 + (i + 1) % n));
    c.pos.assign(uv.size(), glm::dvec3(0.0));
    c.adj.assign(c.tri.size(), glm::ivec3(-1));
    c.boundaryVertex.assign(uv.size(), 1);
    c.boundaryVertex[0] = closed ? 0 : 1;
    return c;
  };
  const glm::dvec2 V(1752.525390, 1924.192260);
  const std::vector<glm::dvec2> rim = {{1752.414306, 1925.656861}, {1749.917237, 1925.686524}, {1751.508546, 1923.506348},
                                       {1753.193359, 1922.902587}, {1755.759399, 1923.951782}, {1752.265746, 1926.836060}};
  std::vector<glm::dvec2> rel;  // F, E, A, B, C, D round V, counter-clockwise
  for (const glm::dvec2& p : rim) rel.push_back(p - V);
  std::vector<glm::dvec2> uv;
  ChartMesh c = fan(rel, false, uv);
  EXPECT_TRUE(fanOverlaps(c, uv));
  EXPECT_TRUE(boundaryMeetsItself(c, uv, 0.0));
  // The same fan without its last triangle turns by about 262 degrees: no fold.
  std::vector<glm::dvec2> shorter(rel.begin(), rel.end() - 1);
  c = fan(shorter, false, uv);
  EXPECT_FALSE(fanOverlaps(c, uv));
  // An interior vertex: a closed fan of one turn is fine; one that winds round twice is not.
  std::vector<glm::dvec2> ring, twice;
  for (int i = 0; i < 8; ++i) ring.push_back({std::cos(i * kPi / 4), std::sin(i * kPi / 4)});
  for (int i = 0; i < 16; ++i) twice.push_back({(1 + 0.01 * i) * std::cos(i * kPi / 4), (1 + 0.01 * i) * std::sin(i * kPi / 4)});
  c = fan(ring, true, uv);
  EXPECT_FALSE(fanOverlaps(c, uv));
  c = fan(twice, true, uv);
  EXPECT_TRUE(fanOverlaps(c, uv));
}
