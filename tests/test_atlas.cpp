// buildAtlas end to end on lavapipe (validation on): splitting of closed and invalid charts,
// GPU counts against the exact CPU count, determinism, options, input-triangle UVs.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "atlas/chart.h"
#include "gpu/raster_count.h"
#include "radatlas/atlas.h"
#include "radatlas/export.h"
#include "support/test_support.h"
#include "test_atlas_support.h"

using namespace radatlas;

namespace {

constexpr double kPi = 3.14159265358979323846;

double signedUVArea(const Atlas& a, size_t t) {
  const glm::dvec2 p(a.cornerUV[3 * t]), q(a.cornerUV[3 * t + 1]), r(a.cornerUV[3 * t + 2]);
  return 0.5 * ((q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x));
}

/// What every atlas must satisfy: UVs in [0,1], every chart consistently oriented (no flip, no
/// zero-area UV triangle), and no texel centre covered twice on a page (exact CPU count).
void expectValidAtlas(const PreparedMesh& m, const Atlas& a) {
  ASSERT_EQ(a.cornerUV.size(), m.triangles.size() * 3);
  for (const glm::vec2& uv : a.cornerUV) {
    EXPECT_GE(std::min(uv.x, uv.y), 0.0f);
    EXPECT_LE(std::max(uv.x, uv.y), 1.0f);
  }
  size_t flipped = 0, zero = 0;
  for (const AtlasChart& c : a.charts) {
    double pos = 0, neg = 0;
    for (uint32_t t : c.triangles) (signedUVArea(a, t) > 0 ? pos : neg) += 1;
    for (uint32_t t : c.triangles) {
      const double s = signedUVArea(a, t);
      if (s == 0) ++zero;
      else if ((s > 0) != (pos >= neg)) ++flipped;
    }
  }
  EXPECT_EQ(flipped, 0u);
  EXPECT_EQ(zero, 0u);
  for (uint32_t p = 0; p < a.pages; ++p) {
    std::vector<glm::vec2> corners;
    for (size_t t = 0; t < m.triangles.size(); ++t)
      if (a.trianglePage[t] == p)
        for (int k = 0; k < 3; ++k) corners.push_back(a.cornerUV[3 * t + k] * glm::vec2(a.width, a.height));
    const std::vector<uint32_t> counts = gpu::countTrianglesCpu(corners, a.width, a.height, gpu::Coverage::Centre);
    uint32_t worst = 0;
    for (uint32_t c : counts) worst = std::max(worst, c);
    EXPECT_LE(worst, 1u) << "a texel centre is covered twice on page " << p;
  }
  EXPECT_EQ(a.report.overlapTexels, 0u);  // the report counts what this loop checks
}

PreparedMesh sphereMesh() {
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  test::sphere(16, 32, 1.0f, pos, tris);
  return test::makePrepared(pos, tris);
}

std::string readFile(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(Atlas, ClosedSphereIsSplitAndValidates) {
  const PreparedMesh m = sphereMesh();
  AtlasOptions o;
  o.width = o.height = 256;
  const Atlas a = buildAtlas(test::gpu(), m, o);
  EXPECT_EQ(a.report.initialCharts, 1u);
  EXPECT_GE(a.report.splitsClosed, 1u);
  EXPECT_GE(a.report.charts, 2u);
  EXPECT_GE(a.report.validationSubmits, 1u);
  expectValidAtlas(m, a);
  EXPECT_LT(a.report.l2Stretch, 1.05);
  EXPECT_GT(a.report.utilization, 0.3);
  test::expectNoValidationMessages();
}

/// A ribbon (radii 1 to 1.25) winding 2 pi + overlap radians round the z axis, rising `rise` in
/// all: with a small rise LSCM lays it out nearly as the flat annulus sector, whose ends overlap.
PreparedMesh ribbon(double overlap, double rise, int nu = 160) {
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  const double turn = 2 * kPi + overlap;
  test::grid(nu, 3, [&](double u, double v) {
    const double a = turn * u, r = 1.0 + 0.25 * v;
    return glm::vec3(float(r * std::cos(a)), float(r * std::sin(a)), float(rise * u));
  }, pos, tris);
  return test::makePrepared(pos, tris);
}

TEST(Atlas, EveryChartCoversATexelCentreOfItsOwn) {
  // An assembly: one big plate and 300 tiny separate squares (far under a texel at 128^2).
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  test::grid(4, 4, [](double u, double v) { return glm::vec3(float(u), float(v), 0.0f); }, pos, tris);
  for (int i = 0; i < 300; ++i) {
    const float x = 2.0f + float(i % 20) * 0.05f, y = float(i / 20) * 0.05f, d = 0.0005f * float(1 + i % 7);
    test::grid(1, 1, [&](double u, double v) { return glm::vec3(x + d * float(u), y + d * float(v), 0.0f); }, pos, tris);
  }
  const PreparedMesh m = test::makePrepared(pos, tris);
  auto withoutCentre = [&](const Atlas& a) {
    size_t n = 0;
    for (const AtlasChart& c : a.charts) {
      std::vector<glm::vec2> corners;
      for (uint32_t t : c.triangles)
        for (int k = 0; k < 3; ++k) corners.push_back(a.cornerUV[3 * t + k] * glm::vec2(a.width, a.height));
      const auto counts = gpu::countTrianglesCpu(corners, a.width, a.height, gpu::Coverage::Centre);
      n += std::count_if(counts.begin(), counts.end(), [](uint32_t v) { return v != 0; }) == 0;
    }
    return n;
  };
  AtlasOptions o;
  o.width = o.height = 128;
  o.minChartTexels = 0;
  const Atlas off = buildAtlas(test::gpu(), m, o);
  EXPECT_GT(withoutCentre(off), 100u);
  EXPECT_EQ(off.report.chartsWithoutCentre, withoutCentre(off));
  o.minChartTexels = AtlasOptions{}.minChartTexels;
  ASSERT_EQ(o.minChartTexels, 1u);
  const Atlas on = buildAtlas(test::gpu(), m, o);
  EXPECT_EQ(on.report.charts, 301u);
  EXPECT_EQ(withoutCentre(on), 0u);
  EXPECT_EQ(on.report.chartsWithoutCentre, 0u);
  EXPECT_EQ(on.report.chartsUnderMinimum, 0u);
  EXPECT_GT(on.report.shiftedCharts + on.report.grownCharts, 100u);
  expectValidAtlas(m, on);
  test::expectNoValidationMessages();
}

// A flat 40 x 1 strip of 160 x 4 quads.
static PreparedMesh strip40x1() {
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  test::grid(160, 4, [](double u, double v) { return glm::vec3(float(40 * u), float(v), 0.0f); }, pos, tris);
  return test::makePrepared(pos, tris);
}

/// A box with rounded edges (every dihedral angle under the 60-degree crease: one initial chart),
/// sx x sy x sz with edge radius r, n x n quads per face (a cube grid pushed onto the rounded box).
PreparedMesh roundedBox(int n, float r, glm::vec3 size) {
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  std::map<std::array<long long, 3>, uint32_t> ids;
  const glm::vec3 half = 0.5f * size, inner = half - glm::vec3(r);
  auto vertex = [&](glm::vec3 c) {  // c on the surface of the cube [-1, 1]^3
    const glm::vec3 q = c * half, cl = glm::clamp(q, -inner, inner);
    const glm::vec3 d = q - cl;
    const glm::vec3 p = cl + (glm::length(d) > 0 ? r * glm::normalize(d) : glm::vec3(0));
    const std::array<long long, 3> k{std::llround(p.x * 1e6), std::llround(p.y * 1e6), std::llround(p.z * 1e6)};
    auto [it, fresh] = ids.emplace(k, uint32_t(pos.size()));
    if (fresh) pos.push_back(p);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (float side : {1.0f, -1.0f}) {
      std::vector<uint32_t> g((n + 1) * (n + 1));
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          glm::vec3 c(0);
          c[axis] = side;
          c[(axis + 1) % 3] = -1.0f + 2.0f * float(i) / float(n);
          c[(axis + 2) % 3] = -1.0f + 2.0f * float(j) / float(n);
          g[i * (n + 1) + j] = vertex(c);
        }
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          uint32_t a = g[i * (n + 1) + j], b = g[(i + 1) * (n + 1) + j], c = g[(i + 1) * (n + 1) + j + 1],
                   d = g[i * (n + 1) + j + 1];
          if (side < 0) std::swap(b, d);  // outward winding on both sides
          tris.push_back({a, b, c});
          tris.push_back({a, c, d});
        }
    }
  return test::makePrepared(pos, tris);
}

TEST(Atlas, MergesJoinNeighboursThatPassTogether) {
  // The rounded box fails as one chart (closed) and its pieces fail on distortion; the two-seed
  // splits leave neighbours from different halves that together pass every check and fit a box
  // no larger than their two: merged, they save the gutter between them.
  const PreparedMesh m = roundedBox(12, 0.3f, {1, 2, 3});
  AtlasOptions o;
  o.width = o.height = 256;
  o.mergeCharts = false;
  const Atlas split = buildAtlas(test::gpu(), m, o);
  EXPECT_EQ(split.report.chartMerges, 0u);
  EXPECT_FALSE(split.report.unmergedKept);
  EXPECT_EQ(split.report.initialCharts, 1u);
  o.mergeCharts = true;
  const Atlas merged = buildAtlas(test::gpu(), m, o);
  EXPECT_GT(merged.report.chartMerges, 0u);
  EXPECT_FALSE(merged.report.unmergedKept);
  EXPECT_EQ(merged.report.charts + merged.report.chartMerges, split.report.charts);
  EXPECT_GT(merged.report.utilization, split.report.utilization);
  expectValidAtlas(m, merged);
  EXPECT_EQ(merged.report.chartsWithoutCentre, 0u);
  // Every merged chart still meets the bounds each chart is split to meet.
  EXPECT_LE(merged.report.l2Stretch, 1.01);
  // Same input, same atlas, on any number of threads (trials are parameterised in parallel).
  for (unsigned threads : {1u, 3u}) {
    AtlasOptions ot = o;
    ot.threads = threads;
    const Atlas again = buildAtlas(test::gpu(), m, ot);
    ASSERT_EQ(again.cornerUV.size(), merged.cornerUV.size());
    EXPECT_EQ(0, std::memcmp(again.cornerUV.data(), merged.cornerUV.data(), merged.cornerUV.size() * sizeof(glm::vec2)))
        << threads << " threads";
  }
  // Merges stay inside initial charts: with one face of another material, no chart holds both.
  PreparedMesh two = m;
  for (size_t t = 0; t < 2 * 12 * 12; ++t) two.triangleMaterial[t] = 1;
  const Atlas mat = buildAtlas(test::gpu(), two, o);
  for (const AtlasChart& c : mat.charts) {
    std::set<uint32_t> materials;
    for (uint32_t t : c.triangles) materials.insert(two.triangleMaterial[t]);
    EXPECT_EQ(materials.size(), 1u);
  }
  expectValidAtlas(two, mat);
  test::expectNoValidationMessages();
}

TEST(Atlas, LongChartsAreSplitToFillASquarePage) {
  // A 40 x 1 strip: as one chart its length fixes the scale and it fills a twentieth of a square
  // page; split into pieces at most half the page long, it fills most of it.
  const PreparedMesh m = strip40x1();
  AtlasOptions o;
  o.width = 256, o.height = 256;
  o.longChartShare = 0;
  o.packSplits = false;
  const Atlas whole = buildAtlas(test::gpu(), m, o);
  EXPECT_EQ(whole.report.charts, 1u);
  EXPECT_LT(whole.report.utilization, 0.1);
  auto spansWarning = [](const Atlas& a) {
    size_t n = 0;
    for (const std::string& w : a.report.warnings) n += w.rfind("atlas: ", 0) == 0 && w.find("spans the page") != std::string::npos;
    return n;
  };
  // The mostly empty page says why (the strip's length bounds the density) and what would do better.
  EXPECT_EQ(spansWarning(whole), 1u);
  o.longChartShare = AtlasOptions{}.longChartShare;
  o.packSplits = AtlasOptions{}.packSplits;
  const Atlas split = buildAtlas(test::gpu(), m, o);
  EXPECT_GE(split.report.splitsSize, 4u);
  EXPECT_GT(split.report.utilization, 0.5);
  EXPECT_EQ(spansWarning(split), 0u);
  expectValidAtlas(m, split);
  // One long quad of two triangles: no cut along its edges shortens it (the broom handle's facets).
  const PreparedMesh quad = test::makePrepared({{0, 0, 0}, {40, 0, 0}, {40, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
  const Atlas q = buildAtlas(test::gpu(), quad, AtlasOptions{.width = 256, .height = 256});
  EXPECT_LT(q.report.utilization, 0.5);
  ASSERT_EQ(spansWarning(q), 1u);
  expectValidAtlas(quad, q);
  // A page shaped like the strip: the share is of the longer side, so at most a few pieces (the
  // report's split counts include every row-cut trial, kept or not: count the charts).
  o.width = 1024, o.height = 64;
  const Atlas shaped = buildAtlas(test::gpu(), m, o);
  EXPECT_LE(shaped.report.charts, 4u);
  EXPECT_GT(shaped.report.utilization, 0.4);
  expectValidAtlas(m, shaped);
  test::expectNoValidationMessages();
}

TEST(Atlas, PackSplitsFillAPageThatFewChartsLeaveEmpty) {
  // The 40 x 1 strip without the long-chart rule: one chart whose length fixes the scale. The
  // pack-driven splits cut the longest charts and pack again while that pays, keeping the best.
  const PreparedMesh m = strip40x1();
  AtlasOptions o;
  o.width = 256, o.height = 256;
  o.longChartShare = 0;
  o.packSplits = false;
  const Atlas off = buildAtlas(test::gpu(), m, o);
  EXPECT_EQ(off.report.splitsPack, 0u);
  o.packSplits = true;
  const Atlas on = buildAtlas(test::gpu(), m, o);
  EXPECT_GE(on.report.splitsPack, 1u);
  EXPECT_GT(on.report.charts, 1u);
  EXPECT_GT(on.report.utilization, off.report.utilization + 0.2);
  expectValidAtlas(m, on);
  // Deterministic: the same input gives the same UVs.
  const Atlas again = buildAtlas(test::gpu(), m, o);
  EXPECT_EQ(again.cornerUV, on.cornerUV);
  test::expectNoValidationMessages();
}

TEST(Atlas, PackSplitsRunBesideManyChartsOfDuplicates) {
  // The same strip with hundreds of its triangles duplicated (each duplicate, removed by
  // prepareMesh, gets a one-triangle chart of its own): those charts are not the kind the
  // pack-driven splits are for and do not count towards their chart limit, so the strip is still
  // split to fill the page.
  const PreparedMesh strip = strip40x1();
  Scene s = test::makeScene(strip);
  Object& ob = s.objects[0];
  std::set<std::pair<uint32_t, uint32_t>> used;
  const size_t n = ob.triangles.size();
  for (size_t t = 0; t < n; ++t) {
    const glm::uvec3 f = ob.triangles[t];
    auto edge = [&](int k) { return std::minmax(f[k], f[(k + 1) % 3]); };
    if (used.count(edge(0)) || used.count(edge(1)) || used.count(edge(2))) continue;
    for (int k = 0; k < 3; ++k) used.insert(edge(k));
    ob.triangles.push_back(f);
    ob.triangleMaterial.push_back(0);
    ob.triangleFace.push_back(uint32_t(ob.triangleFace.size()));
  }
  const PreparedMesh m = prepareMesh(s);
  ASSERT_GT(m.duplicatesRemoved(), 200u);
  AtlasOptions o;
  o.width = 256, o.height = 256;
  o.longChartShare = 0;
  o.packSplits = false;
  const Atlas off = buildAtlas(test::gpu(), s, m, o);
  EXPECT_EQ(off.report.charts, 1u);
  o.packSplits = true;
  const Atlas on = buildAtlas(test::gpu(), s, m, o);
  EXPECT_GE(on.report.splitsPack, 1u);
  EXPECT_GT(on.report.utilization, off.report.utilization + 0.2);
  test::expectNoValidationMessages();
}

TEST(Atlas, RowCutsFillASquarePageWithLongStripsAndTubes) {
  // Halved, a long strip gives pieces whose lengths do not add up to the page side; cut into
  // pieces of one page row, it fills the rows. Measured (lavapipe): the 40 x 1 strip at 256^2
  // 0.7058 without row cuts (9 charts), 0.8761 with them (6); the tube (radius 0.5, 30 long, the
  // long_pipe of the stress set) at 512^2 0.5843 (74 charts: rings and half-rings; 0.8017 with
  // 8 charts when the merges join the half-rings back into strips) and 0.9357 (6: two half-tubes,
  // each cut into rows).
  AtlasOptions o;
  o.width = o.height = 256;
  const PreparedMesh strip = strip40x1();
  o.rowCuts = false;
  const Atlas halved = buildAtlas(test::gpu(), strip, o);
  o.rowCuts = true;
  const Atlas cut = buildAtlas(test::gpu(), strip, o);
  EXPECT_GT(cut.report.utilization, 0.85);
  EXPECT_GT(cut.report.utilization, halved.report.utilization + 0.1);
  expectValidAtlas(strip, cut);
  EXPECT_EQ(cut.report.chartsWithoutCentre, 0u);
  EXPECT_LT(cut.report.l2Stretch, 1.0001);
  const PreparedMesh tube = test::tubeMesh(24, 240, 0.5, 30);
  o.width = o.height = 512;
  o.rowCuts = false;
  const Atlas tubeHalved = buildAtlas(test::gpu(), tube, o);
  o.rowCuts = true;
  const Atlas tubeCut = buildAtlas(test::gpu(), tube, o);
  EXPECT_GT(tubeCut.report.utilization, 0.9);
  EXPECT_GT(tubeCut.report.utilization, tubeHalved.report.utilization + 0.1);
  EXPECT_LT(tubeCut.report.charts, 10u);
  expectValidAtlas(tube, tubeCut);
  EXPECT_EQ(tubeCut.report.chartsWithoutCentre, 0u);
  EXPECT_LT(tubeCut.report.l2Stretch, 1.0001);
  // Deterministic.
  const Atlas again = buildAtlas(test::gpu(), tube, o);
  EXPECT_EQ(again.cornerUV, tubeCut.cornerUV);
  test::expectNoValidationMessages();
}

TEST(Atlas, FixedDensityTubesAreSplitAlongTheirLength) {
  // --texels-per-unit: the two-seed split cuts a long tube across into shorter tubes and rings; the
  // tube trial splits it along its length into two half-tubes (strips) and keeps that when it packs
  // better. The tube of long_pipe at 17 texels per unit (measured): 512 x 58 texels, 2 charts,
  // utilization 0.927, against 230 x 229, 56 charts (rings and half-rings), 0.515.
  // This tube's quads are planar facets, which the split along creases keeps whole, so that split
  // alone already cuts it along its length (2 charts): creases off, the tube trial is what does it.
  const PreparedMesh tube = test::tubeMesh(24, 240, 0.5, 30);
  AtlasOptions o;
  o.width = o.height = 0;
  o.texelsPerUnit = 17.0f;
  o.creaseAngleDegrees = 180.0f;
  o.tubeTrial = false;
  const Atlas rings = buildAtlas(test::gpu(), tube, o);
  o.tubeTrial = true;
  const Atlas strips = buildAtlas(test::gpu(), tube, o);
  EXPECT_FALSE(rings.report.tubesAlong);
  EXPECT_TRUE(strips.report.tubesAlong);
  EXPECT_GT(strips.report.utilization, rings.report.utilization + 0.15);
  EXPECT_LT(strips.report.charts, rings.report.charts);
  EXPECT_LT(double(strips.width) * strips.height, double(rings.width) * rings.height);
  expectValidAtlas(tube, strips);
  EXPECT_EQ(strips.report.chartsWithoutCentre, 0u);
  EXPECT_LT(strips.report.l2Stretch, 1.0001);
  test::expectNoValidationMessages();
}

TEST(Atlas, LowDensitiesKeepChartsWhole) {
  // --texels-per-unit far under the triangles' size: a sphere of radius 1 at 0.002 texels per unit
  // is 0.004 texels across, its triangles 1e-4 texel. The fold test's tolerance of 1/1000 texel
  // (0.5 units here) spanned several triangles, so every boundary "met itself" and the sphere
  // fell apart into one chart per triangle (fandisk at 0.05: 12,636 charts grown to a texel each,
  // a 337 x 334 page, against 15 charts in 10 x 10 at 0.1). Now the charts are those of a normal
  // density, each grown to a texel centre of its own by the minimum footprint.
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  test::sphere(40, 80, 1.0f, pos, tris);
  const PreparedMesh m = test::makePrepared(pos, tris);
  AtlasOptions o;
  o.width = o.height = 0;
  o.texelsPerUnit = 64.0f;
  const Atlas normal = buildAtlas(test::gpu(), m, o);
  for (float d : {0.002f, 1e-7f}) {
    SCOPED_TRACE(d);
    o.texelsPerUnit = d;
    const Atlas low = buildAtlas(test::gpu(), m, o);
    EXPECT_LE(low.report.charts, normal.report.charts + 4);
    EXPECT_EQ(low.report.splitsOverlap, 0u);
    EXPECT_EQ(low.report.chartsWithoutCentre, 0u);
    EXPECT_EQ(low.report.overlapTexels, 0u);
    EXPECT_TRUE(low.report.warnings.empty()) << low.report.warnings.front();
    EXPECT_LE(std::max(low.width, low.height), 32u);
    expectValidAtlas(m, low);
  }
  test::expectNoValidationMessages();
}

TEST(Atlas, ChartsThatCannotGetTheirTexelCentresAreWarnedAbout) {
  // 600 separate triangles on small pages with a padding of 2: a chart touches at least one texel
  // and keeps two empty ones from the next, so up to 64 x 64 they do not fit at all (an error), and
  // a little above that they fit only as specks that cover no texel centre. Whenever the report
  // counts charts short of AtlasOptions::minChartTexels, one warning says so and names the options
  // to change; on a page large enough there is none (measured: 72 x 72, all 600 without a centre).
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  for (uint32_t i = 0; i < 600; ++i) {
    const float x = float(i % 25) * 2.0f, y = float(i / 25) * 2.0f;
    pos.insert(pos.end(), {{x, y, 0.0f}, {x + 1.0f, y, 0.0f}, {x, y + 1.0f, 0.0f}});
    tris.push_back(glm::uvec3(3 * i, 3 * i + 1, 3 * i + 2));
  }
  const PreparedMesh m = test::makePrepared(pos, tris);
  AtlasOptions o;
  size_t warned = 0;
  for (uint32_t side : {64u, 72u, 80u, 256u}) {
    SCOPED_TRACE(side);
    o.width = o.height = side;
    if (side == 64) {
      EXPECT_THROW(buildAtlas(test::gpu(), m, o), Error);
      continue;
    }
    const Atlas a = buildAtlas(test::gpu(), m, o);
    EXPECT_EQ(a.report.charts, 600u);
    if (a.report.chartsUnderMinimum == 0) {
      EXPECT_TRUE(a.report.warnings.empty());
      EXPECT_NE(atlasReportJson(a).find("\"warnings\": []"), std::string::npos);
      continue;
    }
    ++warned;
    ASSERT_EQ(a.report.warnings.size(), 1u);
    const std::string& w = a.report.warnings[0];
    EXPECT_NE(w.find(std::to_string(a.report.chartsUnderMinimum) + " of 600 charts"), std::string::npos) << w;
    EXPECT_NE(w.find("AtlasOptions::minChartTexels"), std::string::npos) << w;
    EXPECT_NE(w.find("AtlasOptions::width/height"), std::string::npos) << w;
    EXPECT_NE(atlasReportJson(a).find("\"warnings\": [\"atlas: "), std::string::npos);
  }
  EXPECT_GE(warned, 1u);  // the case needs the warning
  o.width = o.height = 256;
  EXPECT_EQ(buildAtlas(test::gpu(), m, o).report.chartsUnderMinimum, 0u);
  test::expectNoValidationMessages();
}

TEST(Atlas, SubTexelFoldOverIsSplit) {
  // The fold-over regression case: the ribbon's ends overlap by 0.0005 radians (a sliver under a
  // texel wide), the fill test is off so that nothing else splits it, and at 97 x 72 the GPU
  // validation (centre coverage at one density) does not see the fold while the final atlas has
  // a texel centre that two triangles of the chart cover (measured without the boundary test:
  // overlapTexels 1, one chart). The exact boundary test splits it.
  AtlasOptions o;
  o.width = 97, o.height = 72;
  o.minFill = 0;
  o.packSplits = false;  // only the fold rules split here (one chart fills the page poorly)
  const PreparedMesh m = ribbon(0.0005, 0.001);
  const Atlas a = buildAtlas(test::gpu(), m, o);
  EXPECT_EQ(a.report.initialCharts, 1u);
  EXPECT_GE(a.report.splitsOverlap, 1u);
  EXPECT_GE(a.report.charts, 2u);
  expectValidAtlas(m, a);
  // The same ribbon a little short of a full turn does not fold: one chart.
  const PreparedMesh open = ribbon(-0.05, 0.001);
  const Atlas b = buildAtlas(test::gpu(), open, o);
  EXPECT_EQ(b.report.splitsOverlap, 0u);
  EXPECT_EQ(b.report.charts, 1u);
  expectValidAtlas(open, b);
  test::expectNoValidationMessages();
}

TEST(Atlas, OpenCylinderIsSplitAndValidates) {
  // A tube (annulus): LSCM with two pins cannot lay it flat without overlap or distortion.
  const PreparedMesh m = test::tubeMesh(48, 12, 1, 3);
  AtlasOptions o;
  o.width = o.height = 256;
  const Atlas a = buildAtlas(test::gpu(), m, o);
  EXPECT_EQ(a.report.initialCharts, 1u);
  EXPECT_EQ(a.report.splitsClosed, 0u);
  EXPECT_GE(a.report.charts, 2u);
  EXPECT_GE(a.report.splitsOverlap + a.report.splitsDistortion, 1u);
  expectValidAtlas(m, a);
  // Pieces of a cylinder are developable: LSCM lays them out isometrically.
  EXPECT_LT(a.report.l2Stretch, 1.0001);
  test::expectNoValidationMessages();
}

TEST(Atlas, ChartWithLargeHoleFailsFillAndSplits) {
  // A planar square frame: the hole leaves 1 - 0.8^2 = 36% of the bounding box filled.
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  const int n = 10;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) pos.push_back(glm::vec3(float(i) / n, float(j) / n, 0.0f));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (i >= 1 && i < n - 1 && j >= 1 && j < n - 1) continue;  // the hole
      const uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 2), d = a + uint32_t(n + 1);
      tris.push_back({a, b, c});
      tris.push_back({a, c, d});
    }
  const PreparedMesh m = test::makePrepared(pos, tris);
  AtlasOptions o;
  o.width = o.height = 512;
  const Atlas a = buildAtlas(test::gpu(), m, o);
  EXPECT_GE(a.report.splitsFill, 1u);
  EXPECT_EQ(a.report.splitsDistortion, 0u);  // planar: projected exactly
  EXPECT_GE(a.report.charts, 2u);
  expectValidAtlas(m, a);
  EXPECT_NEAR(a.report.l2Stretch, 1.0, 1e-6);
  // With the fill test off (and the pack-driven splits, which would cut the frame to fill the
  // page) the frame stays one chart.
  o.minFill = 0.0f;
  o.packSplits = false;
  const Atlas b = buildAtlas(test::gpu(), m, o);
  EXPECT_EQ(b.report.splitsFill, 0u);
  EXPECT_EQ(b.report.charts, 1u);
  test::expectNoValidationMessages();
}

TEST(Atlas, SliverHeavyCadMeshHasNoFlips) {
  // CAD-like: a curved panel whose columns crowd at one end (u^2.5 spacing) and whose first
  // row is 1/500 of the others' height (long slivers, aspect ratios in the thousands), a planar
  // cap fanned from one vertex, and a sharp 90-degree fold between them.
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  const int n = 80;
  for (int j = 0; j <= 4; ++j)
    for (int i = 0; i <= n; ++i) {
      const double u = std::pow(double(i) / n, 2.5);
      pos.push_back(glm::vec3(float(std::cos(u * 2.5)), float(std::sin(u * 2.5)), float(j == 0 ? 0.0 : 0.001 * j + 0.5 * (j - 1))));
    }
  for (int j = 0; j < 4; ++j) {
    const uint32_t row = uint32_t(j * (n + 1)), up = row + uint32_t(n + 1);
    for (int i = 0; i < n; ++i) tris.push_back({row + uint32_t(i), row + uint32_t(i + 1), up + uint32_t(i + 1)});
    for (int i = 0; i < n; ++i) tris.push_back({row + uint32_t(i), up + uint32_t(i + 1), up + uint32_t(i)});
  }
  // Planar cap at z = 0 below the panel's bottom edge: fan from the arc's centre point.
  const uint32_t centre = uint32_t(pos.size());
  pos.push_back(glm::vec3(0.0f, 0.0f, 0.0f));
  for (int i = 0; i < n; ++i) tris.push_back({centre, uint32_t(i + 1), uint32_t(i)});
  const PreparedMesh m = test::makePrepared(pos, tris);
  AtlasOptions o;
  o.width = o.height = 512;
  const Atlas a = buildAtlas(test::gpu(), m, o);
  expectValidAtlas(m, a);
  EXPECT_LT(a.report.l2Stretch, 1.01);
  test::expectNoValidationMessages();
}

TEST(Atlas, GpuTileCountsEqualExactCpuCounts) {
  // Pieces of a sphere, parameterised, drawn as tiles of one counter image: per tile the GPU
  // "used" and "overlap" counts must equal the exact CPU count of that chart alone. Corners
  // are quantised to 1/1024 so that the tile offsets add no float rounding.
  const PreparedMesh m = sphereMesh();
  atlas::ChartMesh whole = atlas::extractChart(m, std::vector<uint32_t>([&] {
    std::vector<uint32_t> t(m.triangles.size());
    std::iota(t.begin(), t.end(), 0u);
    return t;
  }()));
  auto [a, b] = atlas::splitChart(whole, 3);
  std::vector<std::vector<uint32_t>> parts;
  for (auto* half : {&a, &b}) {
    auto [c, d] = atlas::splitChart(atlas::extractChart(m, *half), 5);
    parts.push_back(c), parts.push_back(d);
  }
  std::vector<atlas::RasterChart> charts;
  for (const auto& p : parts) {
    atlas::ChartMesh cm = atlas::extractChart(m, p);
    atlas::ChartParam par = atlas::parameterizeChart(cm);
    ASSERT_TRUE(par.solved);
    glm::dvec2 size = atlas::alignToRectangle(par.uv, atlas::minimalRectangle(par.uv).angle);
    atlas::RasterChart rc;
    for (const glm::uvec3& f : cm.tri)
      for (int k = 0; k < 3; ++k) rc.corners.push_back(glm::vec2(glm::round(par.uv[f[k]] * 1024.0) / 1024.0));
    rc.size = size;
    charts.push_back(rc);
  }
  // One deliberately folded chart: the first chart twice, the copy mirrored over itself.
  atlas::RasterChart folded = charts[0];
  for (size_t i = 0; i < charts[0].corners.size(); ++i) {
    const glm::vec2 c = charts[0].corners[i];
    folded.corners.push_back(glm::vec2(float(charts[0].size.x) - c.x, c.y));
  }
  charts.push_back(folded);
  std::vector<const atlas::RasterChart*> ptrs;
  for (const auto& c : charts) ptrs.push_back(&c);
  gpu::CounterRaster raster(test::gpu());
  const double density = 64.0;
  size_t submits = 0;
  const auto res = atlas::rasterizeCharts(&raster, 1024, ptrs, density, submits);
  EXPECT_EQ(submits, 1u);
  // The CPU path (no raster) rasterises the same tiles at the same places: the same figures.
  size_t cpuSubmits = 0;
  const auto onCpu = atlas::rasterizeCharts(nullptr, 1024, ptrs, density, cpuSubmits, 3);
  EXPECT_EQ(cpuSubmits, 0u);
  ASSERT_EQ(onCpu.size(), res.size());
  for (size_t i = 0; i < res.size(); ++i) {
    EXPECT_EQ(onCpu[i].used, res[i].used) << "chart " << i;
    EXPECT_EQ(onCpu[i].overlap, res[i].overlap) << "chart " << i;
    EXPECT_EQ(onCpu[i].density, res[i].density) << "chart " << i;
  }
  ASSERT_EQ(res.size(), charts.size());
  for (size_t i = 0; i < charts.size(); ++i) {
    const float d = float(res[i].density);
    EXPECT_EQ(d, 64.0f);
    std::vector<glm::vec2> local;
    for (const glm::vec2& c : charts[i].corners) local.push_back(c * d + glm::vec2(1.0f));
    const uint32_t w = uint32_t(std::ceil(charts[i].size.x * d)) + 2, h = uint32_t(std::ceil(charts[i].size.y * d)) + 2;
    const std::vector<uint32_t> cpu = gpu::countTrianglesCpu(local, w, h, gpu::Coverage::Centre);
    uint32_t used = 0, overlap = 0;
    for (uint32_t c : cpu) used += c >= 1, overlap += c >= 2;
    EXPECT_EQ(res[i].used, used) << "chart " << i;
    EXPECT_EQ(res[i].overlap, overlap) << "chart " << i;
    EXPECT_GT(used, 100u);
  }
  EXPECT_EQ(res[0].overlap, 0u);
  EXPECT_GT(res.back().overlap, res.back().used / 4);
  test::expectNoValidationMessages();
}

TEST(Atlas, SameSeedSameBytes) {
  const PreparedMesh m = sphereMesh();
  const Scene s = test::makeScene(m);
  const std::string dir = test::tempDir();
  AtlasOptions o;
  o.width = o.height = 256;
  o.seed = 42;
  std::string bytes[2];
  for (int k = 0; k < 2; ++k) {
    const Atlas a = buildAtlas(test::gpu(), m, o);
    const auto uvs = inputLightmapUVs(s, m, a);
    ExportOptions eo;
    eo.lightmapUVs = &uvs;
    // Same file name in two folders: the OBJ names its MTL file.
    const std::string sub = dir + "/" + std::to_string(k);
    std::filesystem::create_directories(sub);
    const std::string path = sub + "/out.obj";
    writeObj(path, s, eo);
    bytes[k] = readFile(path);
  }
  EXPECT_GT(bytes[0].size(), 1000u);
  EXPECT_TRUE(bytes[0] == bytes[1]) << "two runs with the same seed wrote different OBJ bytes";
  EXPECT_EQ(atlasReportJson(buildAtlas(test::gpu(), m, o)).substr(0, 200),
            atlasReportJson(buildAtlas(test::gpu(), m, o)).substr(0, 200));
  test::expectNoValidationMessages();
}

TEST(Atlas, AbsurdOptionsThrow) {
  const PreparedMesh m = sphereMesh();
  auto fails = [&](auto edit) {
    AtlasOptions o;
    edit(o);
    EXPECT_THROW(buildAtlas(test::gpu(), m, o), Error);
  };
  fails([](AtlasOptions& o) { o.padding = -1; });
  fails([](AtlasOptions& o) { o.padding = 600; });
  fails([](AtlasOptions& o) { o.width = 0, o.height = 0, o.texelsPerUnit = 0; });
  fails([](AtlasOptions& o) { o.width = 0, o.height = 0, o.texelsPerUnit = std::nanf(""); });
  fails([](AtlasOptions& o) { o.width = 100000; });
  fails([](AtlasOptions& o) { o.maxDistortion = 0.5f; });
  fails([](AtlasOptions& o) { o.minFill = 1.5f; });
  fails([](AtlasOptions& o) { o.creaseAngleDegrees = 400; });
}

TEST(Atlas, TexelsPerUnitModeSplitsChartsLargerThanAPage) {
  // A 10 x 1 strip at 20 texels per unit is 200 texels long: over a 64-texel page.
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  test::grid(40, 4, [](double u, double v) { return glm::vec3(float(10 * u), float(v), 0.0f); }, pos, tris);
  const PreparedMesh m = test::makePrepared(pos, tris);
  AtlasOptions o;
  o.width = o.height = 0;
  o.texelsPerUnit = 20;
  o.maxResolution = 64;
  const Atlas a = buildAtlas(test::gpu(), m, o);
  EXPECT_GE(a.report.splitsSize, 1u);
  EXPECT_GE(a.pages, 2u);
  EXPECT_NEAR(a.report.texelsPerUnit, 20.0, 1e-4);
  expectValidAtlas(m, a);
  test::expectNoValidationMessages();
}

TEST(Atlas, ReportJsonEscapesItsStrings) {
  Atlas a;
  a.report.pageChoice = "a \"page\" \\ choice";
  a.report.warnings = {"one\ttab", "two"};
  const std::string j = atlasReportJson(a);
  EXPECT_NE(j.find("\"page_choice\": \"a \\\"page\\\" \\\\ choice\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"warnings\": [\"one\\u0009tab\", \"two\"]"), std::string::npos) << j;
}

TEST(Atlas, ReversedFacesAreWarnedAbout) {
  // A quad whose second triangle is wound against the first: their shared edge is traversed the
  // same way twice (an inconsistently oriented edge), which cuts charts; on an open sheet the
  // reversed face keeps its winding. One warning names the counts; the consistent quad has none.
  for (bool reversed : {false, true}) {
    SCOPED_TRACE(reversed);
    Scene s;
    Object o;
    o.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    o.triangles = {{0, 1, 2}, reversed ? glm::uvec3(0, 3, 2) : glm::uvec3(0, 2, 3)};
    o.triangleMaterial.assign(2, 0);
    o.triangleFace = {0, 1};
    s.objects.push_back(o);
    s.materials.push_back(Material{});
    const PreparedMesh m = prepareMesh(s);
    EXPECT_EQ(m.inconsistentEdges, reversed ? 1u : 0u);
    AtlasOptions ao;
    ao.width = ao.height = 64;
    const Atlas a = buildAtlas(test::gpu(), m, ao);
    ASSERT_EQ(a.report.warnings.size(), reversed ? 1u : 0u);
    if (reversed) {
      EXPECT_EQ(a.report.warnings[0].rfind("atlas: 1 mesh edge joins two triangles wound in opposite", 0), 0u);
      EXPECT_NE(a.report.warnings[0].find("(reversed faces): 1 edge is left on open sheets"), std::string::npos)
          << a.report.warnings[0];
    }
  }
}

TEST(Atlas, EveryInputTriangleGetsUVs) {
  // Through prepareMesh: a quad, a duplicate of one of its triangles, and a zero-area one.
  Scene s;
  Object o;
  o.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0, 0}};
  o.triangles = {{0, 1, 2}, {0, 2, 3}, {2, 1, 0}, {0, 4, 1}};
  o.triangleMaterial.assign(4, 0);
  o.triangleFace = {0, 1, 2, 3};
  s.objects.push_back(o);
  s.materials.push_back(Material{});
  const PreparedMesh m = prepareMesh(s);
  ASSERT_EQ(m.triangles.size(), 2u);
  AtlasOptions ao;
  ao.width = ao.height = 64;
  const Atlas a = buildAtlas(test::gpu(), m, ao);
  const auto uvs = inputLightmapUVs(s, m, a);
  ASSERT_EQ(uvs.size(), 1u);
  ASSERT_EQ(uvs[0].size(), 12u);
  // Kept triangles: their atlas UVs. The duplicate (reversed corners) takes its twin's UVs at
  // the same points. The zero-area triangle is one point on a texel corner.
  for (int k = 0; k < 3; ++k) EXPECT_EQ(uvs[0][k], a.cornerUV[k]);
  EXPECT_EQ(uvs[0][6], uvs[0][2]);
  EXPECT_EQ(uvs[0][7], uvs[0][1]);
  EXPECT_EQ(uvs[0][8], uvs[0][0]);
  EXPECT_EQ(uvs[0][9], uvs[0][10]);
  EXPECT_EQ(uvs[0][10], uvs[0][11]);
  const glm::vec2 t = uvs[0][9] * 64.0f;
  EXPECT_EQ(t, glm::round(t));
  test::expectNoValidationMessages();
}

TEST(Atlas, ChainWeldedCornersKeepTheirPreparedCornersUVs) {
  // Points closer than the weld distance (here 1e-6 D, D = 1243) weld transitively to the first of
  // their chain: x = 0.002, 0.003, 0.00405 become one point at 0.002, so the corner at 0.00405
  // moved 2.05e-3, farther than the 1.42e-3 to its neighbour at 0.0054675 (not welded). Input
  // corners were matched to prepared corners by nearest position, and two corners of one triangle
  // took that neighbour's UV: a zero-area UV triangle and a chart torn at that vertex (atlas-metrics:
  // two charts touching the same texels, 335 texel conflicts at 1024^2). The duplicate of that
  // triangle lost its chart the same way (two corners on one twin corner).
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  const float xs[4] = {0.002f, 0.003f, 0.00405f, 0.0054675f};
  for (float y : {300.0f, 600.0f})
    for (float x : xs) pos.push_back({x, y, 0.0f});
  pos.insert(pos.end(), {{661.92f, 300.0f, 0.0f}, {1206.35f, 300.0f, 0.0f}, {1206.35f, 600.0f, 0.0f}, {661.92f, 600.0f, 0.0f}});
  for (uint32_t c = 0; c < 3; ++c) {
    tris.push_back({c, c + 1, c + 5});
    tris.push_back({c, c + 5, c + 4});
  }
  tris.push_back({8, 9, 10});
  tris.push_back({8, 10, 11});
  tris.push_back({2, 3, 7});  // a duplicate of triangle 4
  const size_t n = tris.size();
  const Scene s = test::oneObjectScene(pos, tris);
  PrepareOptions po;
  po.weldTolerance = 1e-6;
  const PreparedMesh m = prepareMesh(s, po);
  ASSERT_EQ(m.triangles.size(), 4u);  // columns 0 and 1 collapse onto the welded point
  ASSERT_EQ(m.removed.size(), 5u);
  for (const glm::uvec2 size : {glm::uvec2(1024, 1024), glm::uvec2(1000, 1537)}) {
    AtlasOptions ao;
    ao.width = size.x, ao.height = size.y;
    const Atlas a = buildAtlas(test::gpu(), s, m, ao);
    const auto uvs = inputLightmapUVs(s, m, a);
    ASSERT_EQ(uvs[0].size(), 3 * n);
    auto area = [&](size_t t) {
      const glm::dvec2 p(uvs[0][3 * t]), q(uvs[0][3 * t + 1]), r(uvs[0][3 * t + 2]);
      return 0.5 * ((q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x)) * double(size.x) * size.y;
    };
    for (size_t i = 0; i < n; ++i) {
      const int32_t t = m.sourceToPrepared[0][i];
      if (t < 0) continue;
      for (int k = 0; k < 3; ++k) EXPECT_EQ(uvs[0][3 * i + k], a.cornerUV[3 * size_t(t) + k]) << i << " " << k;
      EXPECT_NE(area(i), 0.0) << i;
    }
    // One chart over the strip: input vertex 2 has one UV in both of its kept triangles.
    EXPECT_EQ(uvs[0][3 * 4], uvs[0][3 * 5]);
    // The duplicate has a chart of its own over the twin's three distinct corners.
    EXPECT_NE(area(n - 1), 0.0);
    std::vector<glm::vec2> corners;
    for (const glm::vec2& uv : uvs[0]) corners.push_back(uv * glm::vec2(size));
    const auto counts = gpu::countTrianglesCpu(corners, size.x, size.y, gpu::Coverage::Centre, 16);
    EXPECT_LE(*std::max_element(counts.begin(), counts.end()), 1u);
  }
  test::expectNoValidationMessages();
}

TEST(Atlas, ReportCountsThinChartsAtTheEvaluatorsSnapping) {
  // A needle 100 long and 1e-4 wide: the minimum footprint thickens it to a sliver about 0.002
  // texel wide across a row of texel centres (512 of them at 1024^2). The report counted the page
  // at the GPU's 1/256-texel snapping, where that sliver has zero area: utilization 0 where the
  // evaluator (1/65536) finds 512 centres, and a fold in such a chart would not be seen either.
  const Scene s = test::oneObjectScene({{0, 0, 0}, {100, 0, 0.0003f}, {100, 0.0001f, 0.00015f}}, {{0, 1, 2}});
  const PreparedMesh m = prepareMesh(s);
  ASSERT_EQ(m.triangles.size(), 1u);
  for (const glm::uvec2 size : {glm::uvec2(1024, 1024), glm::uvec2(1000, 1537), glm::uvec2(333, 333)}) {
    AtlasOptions ao;
    ao.width = size.x, ao.height = size.y;
    const Atlas a = buildAtlas(test::gpu(), s, m, ao);
    std::vector<glm::vec2> corners;
    for (const glm::vec2& uv : a.cornerUV) corners.push_back(uv * glm::vec2(size));
    const auto counts = gpu::countTrianglesCpu(corners, size.x, size.y, gpu::Coverage::Centre, 16);
    const size_t used = size_t(std::count_if(counts.begin(), counts.end(), [](uint32_t c) { return c != 0; }));
    EXPECT_GT(used, 0u) << size.x << "x" << size.y;
    EXPECT_EQ(a.report.utilization, double(used) / (double(size.x) * size.y)) << size.x << "x" << size.y;
    EXPECT_EQ(a.report.chartsWithoutCentre, 0u);
  }
  test::expectNoValidationMessages();
}

TEST(Atlas, ZeroAreaPointsSitOnExactTexelCornersAtOddPageSizes) {
  // At 1000 x 1537 a texel corner k / 1537 is not a float that gives k back when multiplied by 1537
  // (it lands 1e-5 texel inside a texel square and touches it: a texel conflict with the chart
  // there). The point of a removed zero-area triangle must be a corner exact in float. These two
  // touch the quad at one corner only (no edge of theirs is the quad's): with the minimum
  // footprint off they stay points (with it they get charts of their own, see below).
  const Scene s = test::oneObjectScene({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {-0.5f, -0.5f, 0}, {-0.5f, -0.5f, 0},
                                  {1.5f, -0.5f, 0}, {1.5f, -0.5f, 0}},
                                 {{0, 1, 2}, {0, 2, 3}, {0, 4, 5}, {1, 6, 7}});
  const PreparedMesh m = prepareMesh(s);
  ASSERT_EQ(m.triangles.size(), 2u);
  for (const glm::uvec2 size : {glm::uvec2(1000, 1537), glm::uvec2(1537, 1000), glm::uvec2(999, 1001)}) {
    AtlasOptions ao;
    ao.width = size.x, ao.height = size.y;
    ao.minChartTexels = 0;
    const Atlas a = buildAtlas(test::gpu(), s, m, ao);
    EXPECT_EQ(a.report.zeroAreaPoints, 2u);
    EXPECT_EQ(a.report.zeroAreaFootprints, 0u);
    EXPECT_EQ(a.report.zeroAreaOnEdges, 0u);
    const auto uvs = inputLightmapUVs(s, m, a);
    for (size_t t = 2; t < 4; ++t)
      for (int k = 0; k < 3; ++k) {
        const glm::vec2 uv = uvs[0][3 * t + k];
        const double x = double(uv.x) * size.x, y = double(uv.y) * size.y;
        EXPECT_EQ(x, std::round(x)) << size.x << "x" << size.y;
        EXPECT_EQ(y, std::round(y)) << size.x << "x" << size.y;
      }
  }
  test::expectNoValidationMessages();
}

TEST(Atlas, ZeroAreaTrianglesOffKeptEdgesGetAFootprintOfTheirOwn) {
  // A quad and four degenerate triangles none of whose edges is an edge of a kept triangle: a
  // needle touching the quad at one corner only, a collinear one touching it at another corner,
  // an isolated collinear one and an isolated point (three equal corners). An evaluator that joins
  // triangles by shared edges and equal UVs (atlas-metrics) sees each as a chart of its own, so a
  // point UV would be a chart without a texel centre; each gets a small chart that covers one.
  Scene s;
  Object o;
  o.positions = {{0, 0, 0},     {1, 0, 0},     {1, 1, 0},     {0, 1, 0},        {-0.5f, -0.5f, 0}, {-0.5f, -0.5f, 0},
                 {1.5f, 1.5f, 0}, {2, 2, 0},    {3, 0, 0},     {3.5f, 0, 0},     {4, 0, 0},         {3, 3, 0}};
  o.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 4, 5}, {2, 6, 7}, {8, 9, 10}, {11, 11, 11}};
  o.triangleMaterial.assign(6, 0);
  o.triangleFace = {0, 1, 2, 3, 4, 5};
  s.objects.push_back(o);
  s.materials.push_back(Material{});
  const PreparedMesh m = prepareMesh(s);
  ASSERT_EQ(m.triangles.size(), 2u);
  ASSERT_EQ(m.removed.size(), 4u);
  for (const glm::uvec2 size : {glm::uvec2(256, 256), glm::uvec2(1000, 1537)}) {
    SCOPED_TRACE(size.x);
    AtlasOptions ao;
    ao.width = size.x, ao.height = size.y;
    const Atlas a = buildAtlas(test::gpu(), s, m, ao);
    EXPECT_EQ(a.report.zeroAreaFootprints, 4u);
    EXPECT_EQ(a.report.zeroAreaPoints, 0u);
    EXPECT_EQ(a.report.zeroAreaOnEdges, 0u);
    EXPECT_EQ(a.report.charts, 1u);
    EXPECT_EQ(a.report.removedCharts, 4u);
    EXPECT_EQ(a.report.chartsWithoutCentre, 0u);
    EXPECT_EQ(a.report.chartsUnderMinimum, 0u);
    for (uint8_t h : a.removedHasChart) EXPECT_EQ(h, 1);
    const auto uvs = inputLightmapUVs(s, m, a);
    ASSERT_EQ(uvs[0].size(), 18u);
    // Each triangle alone covers a texel centre (at the evaluator's 1/65536-texel snapping), no
    // centre is covered twice, and no two triangles touch a texel within the padding of each other
    // (each is its own chart here).
    std::vector<std::vector<uint32_t>> touched;
    for (size_t t = 0; t < 6; ++t) {
      std::vector<glm::vec2> c;
      for (int k = 0; k < 3; ++k) c.push_back(uvs[0][3 * t + k] * glm::vec2(size));
      if (t >= 2) {
        const auto centres = gpu::countTrianglesCpu(c, size.x, size.y, gpu::Coverage::Centre, 16);
        EXPECT_GE(std::count(centres.begin(), centres.end(), 1u), 1) << t;
      }
      touched.push_back(gpu::countTrianglesCpu(c, size.x, size.y, gpu::Coverage::Conservative, 16));
    }
    std::vector<glm::vec2> all;
    for (const glm::vec2& uv : uvs[0]) all.push_back(uv * glm::vec2(size));
    const auto counts = gpu::countTrianglesCpu(all, size.x, size.y, gpu::Coverage::Centre, 16);
    EXPECT_LE(*std::max_element(counts.begin(), counts.end()), 1u);
    auto chartOf = [](size_t t) { return t < 2 ? size_t(0) : t - 1; };
    std::vector<int> label(size_t(size.x) * size.y, -1);
    size_t conflicts = 0;
    for (size_t t = 0; t < 6; ++t)
      for (size_t i = 0; i < label.size(); ++i)
        if (touched[t][i]) {
          const int x = int(i % size.x), y = int(i / size.x);
          for (int dy = -int(ao.padding); dy <= int(ao.padding); ++dy)
            for (int dx = -int(ao.padding); dx <= int(ao.padding); ++dx) {
              const int xx = x + dx, yy = y + dy;
              if (xx < 0 || yy < 0 || xx >= int(size.x) || yy >= int(size.y)) continue;
              const int l = label[size_t(yy) * size.x + xx];
              conflicts += l >= 0 && size_t(l) != chartOf(t);
            }
          label[i] = int(chartOf(t));
        }
    EXPECT_EQ(conflicts, 0u);
  }
  test::expectNoValidationMessages();
}

TEST(Atlas, ZeroAreaTrianglesOnAKeptEdgeJoinThatChart) {
  // A quad and three degenerate triangles along its edges: two T-junction fillers (a corner in
  // the middle of a quad edge; it copies an end, a tie going to the edge's second end) and a
  // needle with two corners at one point. As points they would be charts of their own
  // without a texel centre (atlas-metrics joins triangles by shared edges with equal UVs); on the
  // edge they copy the chart's UVs there, have zero UV area, and cover no centre.
  Scene s;
  Object o;
  o.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0, 0}, {1, 1, 0}, {0, 0.25f, 0}};
  o.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 4, 1}, {1, 5, 2}, {3, 6, 0}};
  o.triangleMaterial.assign(5, 0);
  o.triangleFace = {0, 1, 2, 3, 4};
  s.objects.push_back(o);
  s.materials.push_back(Material{});
  const PreparedMesh m = prepareMesh(s);
  ASSERT_EQ(m.triangles.size(), 2u);
  ASSERT_EQ(m.removed.size(), 3u);
  for (const glm::uvec2 size : {glm::uvec2(256, 256), glm::uvec2(1000, 1537)}) {
    AtlasOptions ao;
    ao.width = size.x, ao.height = size.y;
    const Atlas a = buildAtlas(test::gpu(), s, m, ao);
    EXPECT_EQ(a.report.zeroAreaOnEdges, 3u);
    EXPECT_EQ(a.report.zeroAreaPoints, 0u);
    for (uint8_t h : a.removedHasChart) EXPECT_EQ(h, 2);
    const auto uvs = inputLightmapUVs(s, m, a);
    // Each corner's UV is the chart's UV of a kept corner at the same point or at the nearer end
    // of the shared edge (never a new point), and the UV area is exactly zero.
    auto uvAt = [&](const glm::vec3& p) {
      for (size_t c = 0; c < 6; ++c)
        if (o.positions[o.triangles[c / 3][c % 3]] == p) return uvs[0][c];
      return glm::vec2(-1.0f);
    };
    const size_t expectCorner[3][3] = {{0, 1, 1}, {1, 2, 2}, {3, 0, 0}};  // input vertex each corner copies
    for (size_t t = 2; t < 5; ++t) {
      for (int k = 0; k < 3; ++k) EXPECT_EQ(uvs[0][3 * t + k], uvAt(o.positions[expectCorner[t - 2][k]])) << t << k;
      const glm::dvec2 p(uvs[0][3 * t]), q(uvs[0][3 * t + 1]), r(uvs[0][3 * t + 2]);
      EXPECT_EQ((q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x), 0.0) << t;
    }
    std::vector<glm::vec2> corners;
    for (const glm::vec2& uv : uvs[0]) corners.push_back(uv * glm::vec2(size));
    const auto counts = gpu::countTrianglesCpu(corners, size.x, size.y, gpu::Coverage::Centre);
    EXPECT_LE(*std::max_element(counts.begin(), counts.end()), 1u);
  }
  test::expectNoValidationMessages();
}

TEST(Atlas, SceneOverloadGivesRemovedTrianglesTheirOwnCharts) {
  // A quad, a reversed duplicate of both its triangles (a double-sided face), and a thin but
  // not degenerate sliver that prepareMesh drops as zero-area (height under 1e-6 D).
  Scene s;
  Object o;
  o.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 1e-7f, 0}};
  o.triangles = {{0, 1, 2}, {0, 2, 3}, {2, 1, 0}, {3, 2, 0}, {0, 4, 1}};
  o.triangleMaterial.assign(5, 0);
  o.triangleFace = {0, 1, 2, 3, 4};
  s.objects.push_back(o);
  s.materials.push_back(Material{});
  const PreparedMesh m = prepareMesh(s);
  ASSERT_EQ(m.triangles.size(), 2u);
  ASSERT_EQ(m.removed.size(), 3u);
  AtlasOptions ao;
  ao.width = ao.height = 256;
  const Atlas a = buildAtlas(test::gpu(), s, m, ao);
  ASSERT_EQ(a.removedHasChart.size(), 3u);
  EXPECT_EQ(a.removedHasChart[0] + a.removedHasChart[1] + a.removedHasChart[2], 3);
  EXPECT_EQ(a.report.charts, 1u);
  EXPECT_EQ(a.report.removedCharts, 2u);  // the duplicated quad, the sliver
  const auto uvs = inputLightmapUVs(s, m, a);
  auto area = [&](size_t t) {
    const glm::dvec2 p(uvs[0][3 * t]), q(uvs[0][3 * t + 1]), r(uvs[0][3 * t + 2]);
    return 0.5 * ((q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x)) * 256.0 * 256.0;
  };
  // Every triangle has UV area; the duplicates agree in orientation with each other (one
  // chart, not flipped), and their texels are not the quad's.
  for (size_t t = 0; t < 5; ++t) EXPECT_NE(area(t), 0.0) << t;
  EXPECT_EQ(area(2) > 0, area(3) > 0);
  EXPECT_NE(uvs[0][6], uvs[0][2]);
  std::vector<glm::vec2> corners;
  for (const glm::vec2& uv : uvs[0]) corners.push_back(uv * 256.0f);
  const auto counts = gpu::countTrianglesCpu(corners, 256, 256, gpu::Coverage::Centre);
  EXPECT_LE(*std::max_element(counts.begin(), counts.end()), 1u);
  test::expectNoValidationMessages();
}

TEST(Atlas, EmptyAndOneTriangleMeshes) {
  const PreparedMesh empty = test::makePrepared({}, {});
  AtlasOptions o;
  o.width = o.height = 64;
  const Atlas a = buildAtlas(test::gpu(), empty, o);
  EXPECT_EQ(a.report.charts, 0u);
  EXPECT_TRUE(a.cornerUV.empty());
  const PreparedMesh one = test::makePrepared({{0, 0, 0}, {1, 0, 0}, {0, 1, 1}}, {{0, 1, 2}});
  const Atlas b = buildAtlas(test::gpu(), one, o);
  EXPECT_EQ(b.report.charts, 1u);
  expectValidAtlas(one, b);
  EXPECT_NEAR(b.report.l2Stretch, 1.0, 1e-6);
  test::expectNoValidationMessages();
}

TEST(Atlas, GpuSourceOverloadMatchesAndRethrows) {
  // The context handed over lazily (what the CLI does while the driver starts) gives the same
  // atlas; a source that fails makes buildAtlas throw its error, not hang or crash. Under
  // Validation::Auto a small mesh is validated on the CPU and the source is never called; the
  // atlas is the same again.
  Scene s;
  Object o;
  std::vector<glm::uvec3> tris;
  test::sphere(16, 32, 1.0f, o.positions, tris);
  o.triangles = tris;
  o.triangleMaterial.assign(o.triangles.size(), 0);
  o.triangleFace.resize(o.triangles.size());
  std::iota(o.triangleFace.begin(), o.triangleFace.end(), 0u);
  s.objects.push_back(o);
  s.materials.push_back(Material{});
  const PreparedMesh m = prepareMesh(s);
  AtlasOptions ao;
  ao.width = ao.height = 256;
  const Atlas a = buildAtlas(test::gpu(), s, m, ao);
  EXPECT_TRUE(a.report.validatedOnGpu);
  auto expectSame = [&](const Atlas& b) {
    EXPECT_EQ(atlasReportJson(a).substr(0, 300), atlasReportJson(b).substr(0, 300));
    ASSERT_EQ(a.cornerUV.size(), b.cornerUV.size());
    EXPECT_EQ(0, std::memcmp(a.cornerUV.data(), b.cornerUV.data(), a.cornerUV.size() * sizeof(glm::vec2)));
  };
  int calls = 0;
  const auto counted = [&]() -> gpu::Context& { ++calls; return test::gpu(); };
  const auto failing = []() -> gpu::Context& { throw Error("no device"); };
  EXPECT_FALSE(atlasNeedsGpu(ao, m));
  const Atlas onCpu = buildAtlas(counted, s, m, ao);
  EXPECT_EQ(calls, 0);
  EXPECT_FALSE(onCpu.report.validatedOnGpu);
  expectSame(onCpu);
  EXPECT_NO_THROW(buildAtlas(failing, s, m, ao));
  ao.validation = Validation::Gpu;
  EXPECT_TRUE(atlasNeedsGpu(ao, m));
  const Atlas b = buildAtlas(counted, s, m, ao);
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(b.report.validatedOnGpu);
  expectSame(b);
  EXPECT_THROW(buildAtlas(failing, s, m, ao), Error);
  // A context handed in is used under Auto; Cpu never touches it.
  ao.validation = Validation::Cpu;
  EXPECT_FALSE(buildAtlas(test::gpu(), s, m, ao).report.validatedOnGpu);
  test::expectNoValidationMessages();
}
