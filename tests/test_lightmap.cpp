// Lightmap stage: conservative splat, coverage, dilation, push-pull mips, EXR/PNG files.
// Inputs are built in code (a PreparedMesh, an Atlas and a RadiosityResult filled by hand), so
// the tests depend on no other stage's algorithms.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <ImfTiledRgbaFile.h>

#include "radatlas/lightmap.h"
#include "support/test_support.h"

using namespace radatlas;

namespace {

// Subdivides the unit barycentric triangle 4^levels times (midpoint quadtree), as radiosity does.
void subdivide(std::array<glm::vec2, 3> b, int levels, std::vector<std::array<glm::vec2, 3>>& out) {
  if (levels == 0) { out.push_back(b); return; }
  glm::vec2 m01 = (b[0] + b[1]) * 0.5f, m12 = (b[1] + b[2]) * 0.5f, m20 = (b[2] + b[0]) * 0.5f;
  subdivide({b[0], m01, m20}, levels - 1, out);
  subdivide({m01, b[1], m12}, levels - 1, out);
  subdivide({m20, m12, b[2]}, levels - 1, out);
  subdivide({m01, m12, m20}, levels - 1, out);
}

// A scene of axis-aligned rectangles in the plane z = 0, each one chart of two triangles, placed
// in the atlas at the given texel rectangles (x0, y0, x1, y1). World position = texel position
// / texelsPerUnit, so that the test can evaluate analytic irradiance at any texel point.
struct Synthetic {
  PreparedMesh mesh;
  Atlas atlas;
  RadiosityResult rad;
  float texelsPerUnit = 1;
};

using Irradiance = std::function<glm::vec3(glm::vec2 texelPoint, uint32_t chart)>;

Synthetic makeRects(uint32_t w, uint32_t h, const std::vector<glm::vec4>& rects, int levels,
                    const std::vector<std::pair<std::string, Irradiance>>& groups) {
  Synthetic s;
  s.atlas.width = w;
  s.atlas.height = h;
  s.atlas.pages = 1;
  for (uint32_t c = 0; c < rects.size(); ++c) {
    glm::vec4 r = rects[c];
    glm::vec2 q[4] = {{r.x, r.y}, {r.z, r.y}, {r.z, r.w}, {r.x, r.w}};
    uint32_t base = uint32_t(s.mesh.positions.size());
    for (auto& p : q) s.mesh.positions.push_back(glm::vec3(p, 0.0f));
    const glm::uvec3 tris[2] = {{base, base + 1, base + 2}, {base, base + 2, base + 3}};
    AtlasChart chart;
    for (const auto& t : tris) {
      uint32_t id = uint32_t(s.mesh.triangles.size());
      s.mesh.triangles.push_back(t);
      for (int k = 0; k < 3; ++k) {
        glm::vec2 p(s.mesh.positions[t[k]]);
        s.atlas.cornerUV.push_back(p / glm::vec2(float(w), float(h)));
      }
      s.atlas.trianglePage.push_back(0);
      s.atlas.triangleChart.push_back(c);
      chart.triangles.push_back(id);
    }
    s.atlas.charts.push_back(chart);
  }
  for (auto& g : groups) {
    LightGroupResult r;
    r.name = g.first;
    s.rad.groups.push_back(r);
  }
  for (uint32_t t = 0; t < s.mesh.triangles.size(); ++t) {
    std::vector<std::array<glm::vec2, 3>> sub;
    subdivide({glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0, 1)}, levels, sub);
    for (auto& b : sub) {
      Element e;
      e.triangle = t;
      e.bary = b;
      s.rad.elements.push_back(e);
      for (size_t g = 0; g < groups.size(); ++g)
        for (int k = 0; k < 3; ++k) {
          const glm::uvec3 tri = s.mesh.triangles[t];
          glm::vec3 p = (1 - b[k].x - b[k].y) * s.mesh.positions[tri[0]] + b[k].x * s.mesh.positions[tri[1]] +
                        b[k].y * s.mesh.positions[tri[2]];
          s.rad.groups[g].cornerIrradiance.push_back(groups[g].second(glm::vec2(p), s.atlas.triangleChart[t]));
        }
    }
  }
  return s;
}

// Overlap of the open texel square (i,j) with the closed rectangle r, and the rectangle point
// nearest to the texel centre.
bool touches(const glm::vec4& r, uint32_t i, uint32_t j) {
  return r.z > float(i) && r.x < float(i + 1) && r.w > float(j) && r.y < float(j + 1);
}
float overlapArea(const glm::vec4& r, uint32_t i, uint32_t j) {
  float ox = std::max(0.0f, std::min(r.z, float(i + 1)) - std::max(r.x, float(i)));
  float oy = std::max(0.0f, std::min(r.w, float(j + 1)) - std::max(r.y, float(j)));
  return ox * oy;
}
glm::vec2 nearest(const glm::vec4& r, uint32_t i, uint32_t j) {
  return {std::clamp(float(i) + 0.5f, r.x, r.z), std::clamp(float(j) + 0.5f, r.y, r.w)};
}

// Irradiance of a point light of intensity I (W/sr) at height h above the point c of the plane:
// H = I cos(theta) / d^2 = I h / d^3 (texel units double as scene units here).
glm::vec3 pointLight(glm::vec2 p, glm::vec2 c, float h, glm::vec3 I) {
  glm::vec3 d(p - c, -h);
  float r = glm::length(d);
  return I * (h / (r * r * r));
}

std::vector<uint8_t> readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(Lightmap, PointLitPlaneMatchesAnalyticIrradianceWithinOnePercent) {
  // One chart at a fractional offset, so its border texels are partly covered.
  const glm::vec4 rect(8.3f, 6.6f, 55.7f, 41.2f);
  const glm::vec2 light(30.0f, 20.0f);
  Irradiance H = [&](glm::vec2 p, uint32_t) { return pointLight(p, light, 40.0f, glm::vec3(1000, 2000, 3000)); };
  Synthetic s = makeRects(64, 48, {rect}, 5, {{"default", H}});
  std::vector<Lightmap> lms = bakeLightmaps(test::gpu(), s.mesh, s.atlas, s.rad);
  ASSERT_EQ(lms.size(), 1u);
  const LightmapLevel& l = lms[0].levels[0];
  ASSERT_EQ(l.width, 64u);
  ASSERT_EQ(l.height, 48u);
  size_t touched = 0, partial = 0;
  double worst = 0;
  for (uint32_t j = 0; j < l.height; ++j)
    for (uint32_t i = 0; i < l.width; ++i) {
      const glm::vec4 v = l.texels[j * l.width + i];
      if (!touches(rect, i, j)) {
        EXPECT_EQ(v.w, 0.0f) << i << "," << j;
        continue;
      }
      ++touched;
      float area = overlapArea(rect, i, j);
      if (area < 1.0f) ++partial;
      EXPECT_NEAR(v.w, area, 1e-4f) << "coverage at " << i << "," << j;
      glm::vec3 expect = lightmapValue(H(nearest(rect, i, j), 0));
      for (int c = 0; c < 3; ++c) {
        double rel = std::abs(v[c] - expect[c]) / expect[c];
        worst = std::max(worst, rel);
        EXPECT_LT(rel, 0.01) << "texel " << i << "," << j << " channel " << c << ": " << v[c] << " vs " << expect[c];
      }
    }
  EXPECT_EQ(touched, size_t(48 * 36));
  EXPECT_GT(partial, 100u);
  std::printf("point-lit plane: %zu touched texels (%zu partly covered), worst relative error %.5f\n", touched,
              partial, worst);
  test::expectNoValidationMessages();
}

TEST(Lightmap, NoTexelTakesColourFromAnotherChart) {
  // Red and blue charts, a gutter of exactly 2 texels between the texels they touch (A touches
  // columns up to 19, B from 22), stacked vertically too.
  const std::vector<glm::vec4> rects = {{4.2f, 3.5f, 20.0f, 28.0f}, {22.0f, 3.5f, 40.6f, 28.0f},
                                        {4.2f, 30.0f, 40.6f, 45.3f}};
  Irradiance H = [](glm::vec2, uint32_t chart) {
    return chart == 1 ? glm::vec3(0, 0, 3.14159265f) : glm::vec3(3.14159265f, 0, 0);
  };
  Synthetic s = makeRects(48, 48, rects, 2, {{"default", H}});
  LightmapOptions o;
  o.dilation = 4;
  std::vector<Lightmap> lms = bakeLightmaps(test::gpu(), s.mesh, s.atlas, s.rad, o);
  ASSERT_EQ(lms.size(), 1u);
  const LightmapLevel& l = lms[0].levels[0];
  auto at = [&](uint32_t i, uint32_t j) { return l.texels[j * l.width + i]; };
  for (uint32_t j = 0; j < l.height; ++j)
    for (uint32_t i = 0; i < l.width; ++i) {
      for (uint32_t c = 0; c < rects.size(); ++c)
        if (touches(rects[c], i, j)) {
          glm::vec4 v = at(i, j);
          if (c == 1) {
            EXPECT_FLOAT_EQ(v.x, 0.0f) << i << "," << j;
            EXPECT_NEAR(v.z, 1.0f, 1e-5f) << i << "," << j;
          } else {
            EXPECT_NEAR(v.x, 1.0f, 1e-5f) << i << "," << j;
            EXPECT_FLOAT_EQ(v.z, 0.0f) << i << "," << j;
          }
          EXPECT_GT(v.w, 0.0f);
        }
    }
  // Gutter columns 20 and 21 (rows of A and B): nearest chart wins.
  for (uint32_t j = 4; j < 28; ++j) {
    EXPECT_EQ(at(20, j), glm::vec4(1, 0, 0, 0)) << j;
    EXPECT_EQ(at(21, j), glm::vec4(0, 0, 1, 0)) << j;
  }
  // Dilation reaches 4 texels beyond the charts (left of A: columns 0..3 are within 4 of column 4).
  for (uint32_t j = 4; j < 28; ++j) EXPECT_EQ(at(0, j), glm::vec4(1, 0, 0, 0)) << j;
  test::expectNoValidationMessages();
}

TEST(Lightmap, MipLevelsHoldOnlyCoveredColour) {
  // Constant colour everywhere: push-pull must give that colour in every texel of every level;
  // any average with an undefined texel would pull it towards black (or NaN).
  const std::vector<glm::vec4> rects = {{3.3f, 2.7f, 11.9f, 9.1f}, {20.5f, 4.0f, 31.25f, 17.5f},
                                        {6.0f, 20.2f, 13.7f, 33.9f}};
  const glm::vec3 value(0.25f, 0.5f, 0.75f);
  Irradiance H = [&](glm::vec2, uint32_t) { return value * 3.14159265f; };
  Synthetic s = makeRects(37, 35, rects, 1, {{"default", H}});
  std::vector<Lightmap> lms = bakeLightmaps(test::gpu(), s.mesh, s.atlas, s.rad);
  ASSERT_EQ(lms.size(), 1u);
  const Lightmap& lm = lms[0];
  ASSERT_EQ(lm.levels.size(), 6u);  // 37x35, 18x17, 9x8, 4x4, 2x2, 1x1
  for (size_t k = 0; k < lm.levels.size(); ++k) {
    const LightmapLevel& l = lm.levels[k];
    EXPECT_EQ(l.width, std::max(1u, 37u >> k));
    EXPECT_EQ(l.height, std::max(1u, 35u >> k));
    for (const glm::vec4& v : l.texels) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(std::isfinite(v[c]));
        ASSERT_NEAR(v[c], value[c], 1e-5f) << "level " << k;
      }
      ASSERT_GE(v.w, 0.0f);
      ASSERT_LE(v.w, 1.0f);
    }
  }
  // Coverage is a true fraction at every level: the mean of level 0's alpha is kept by 2x2
  // averaging as long as dimensions are even; on the 1x1 level it is close to it.
  double sum0 = 0;
  for (const glm::vec4& v : lm.levels[0].texels) sum0 += v.w;
  double area = 0;
  for (auto& r : rects) area += double(r.z - r.x) * (r.w - r.y);
  EXPECT_NEAR(sum0, area, 1e-2);
  test::expectNoValidationMessages();
}

TEST(Lightmap, PushPullFillsHolesFromCoveredTexelsOnly) {
  // A hand-made level 0: two covered texels of different colours in a sea of garbage-valued
  // undefined texels (alpha 0): the garbage must not appear anywhere.
  Lightmap lm;
  lm.group = "g";
  LightmapLevel l;
  l.width = 16;
  l.height = 8;
  l.texels.assign(16 * 8, glm::vec4(100.0f, -5.0f, std::nanf(""), 0.0f));
  l.texels[2 * 16 + 3] = glm::vec4(1, 0, 0, 1);
  l.texels[5 * 16 + 12] = glm::vec4(0, 1, 0, 0.5f);
  lm.levels.push_back(l);
  buildPushPullMips(lm);
  ASSERT_EQ(lm.levels.size(), 5u);
  for (const LightmapLevel& lv : lm.levels)
    for (const glm::vec4& v : lv.texels) {
      EXPECT_GE(v.x, -1e-6f);
      EXPECT_LE(v.x, 1.0f + 1e-6f);
      EXPECT_GE(v.y, -1e-6f);
      EXPECT_LE(v.y, 1.0f + 1e-6f);
      EXPECT_NEAR(v.x + v.y, 1.0f, 1e-5f);   // a mix of the two covered colours only
      EXPECT_TRUE(std::isfinite(v.z));
      EXPECT_NEAR(v.z, 0.0f, 1e-6f);
    }
  // The covered texels keep their values; the 1x1 level is their coverage-weighted mean.
  EXPECT_EQ(lm.levels[0].texels[2 * 16 + 3], glm::vec4(1, 0, 0, 1));
  EXPECT_NEAR(lm.levels.back().texels[0].x, 1.0f / 1.5f, 1e-6f);
  EXPECT_NEAR(lm.levels.back().texels[0].w, 1.5f / 128.0f, 1e-7f);
}

TEST(Lightmap, ConservativeFootprintMatchesExactCpuTest) {
  // Random triangles (slivers included): the texels with a value are exactly those whose open
  // square meets a closed triangle, decided here by the separating-axis test in double.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> pos(2.0f, 30.0f), off(-4.0f, 4.0f);
  Synthetic s;
  s.atlas.width = 32;
  s.atlas.height = 32;
  std::vector<std::array<glm::dvec2, 3>> tris;
  LightGroupResult g;
  g.name = "default";
  s.mesh.positions.push_back(glm::vec3(0.0f));  // the splat reads UVs only; indices must still be valid
  for (int t = 0; t < 60; ++t) {
    glm::vec2 a(pos(rng), pos(rng));
    glm::vec2 b = glm::clamp(a + glm::vec2(off(rng), off(rng)), 0.5f, 31.5f);
    glm::vec2 c = t % 5 == 0 ? glm::mix(a, b, 0.37f) + glm::vec2(0.01f, -0.013f)   // sliver
                             : glm::clamp(a + glm::vec2(off(rng), off(rng)), 0.5f, 31.5f);
    s.mesh.triangles.push_back(glm::uvec3(0));
    for (auto p : {a, b, c}) s.atlas.cornerUV.push_back(p / 32.0f);
    s.atlas.trianglePage.push_back(0);
    s.atlas.triangleChart.push_back(uint32_t(t));
    Element e;
    e.triangle = uint32_t(t);
    e.bary = {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0, 1)};
    s.rad.elements.push_back(e);
    for (int k = 0; k < 3; ++k) g.cornerIrradiance.push_back(glm::vec3(1.0f));
    // The CPU test uses the float texel positions the GPU sees.
    tris.push_back({glm::dvec2(s.atlas.cornerUV[3 * t] * 32.0f), glm::dvec2(s.atlas.cornerUV[3 * t + 1] * 32.0f),
                    glm::dvec2(s.atlas.cornerUV[3 * t + 2] * 32.0f)});
  }
  s.rad.groups.push_back(g);
  auto touchesCpu = [](const std::array<glm::dvec2, 3>& T, int i, int j) {
    glm::dvec2 lo(i, j), hi(i + 1, j + 1), centre = (lo + hi) * 0.5;
    glm::dvec2 mn = glm::min(glm::min(T[0], T[1]), T[2]), mx = glm::max(glm::max(T[0], T[1]), T[2]);
    if (!(mx.x > lo.x && mn.x < hi.x && mx.y > lo.y && mn.y < hi.y)) return false;
    for (int k = 0; k < 3; ++k) {
      glm::dvec2 e = T[(k + 1) % 3] - T[k], n(-e.y, e.x);
      double t0 = glm::dot(n, T[0]), t1 = glm::dot(n, T[1]), t2 = glm::dot(n, T[2]);
      double r = 0.5 * (std::abs(n.x) + std::abs(n.y)), sc = glm::dot(n, centre);
      if (!(std::max({t0, t1, t2}) > sc - r && std::min({t0, t1, t2}) < sc + r)) return false;
    }
    return true;
  };
  LightmapOptions o;
  o.mipmaps = false;
  std::vector<Lightmap> lms = bakeLightmaps(test::gpu(), s.mesh, s.atlas, s.rad, o);
  ASSERT_EQ(lms.size(), 1u);
  const LightmapLevel& l = lms[0].levels[0];
  EXPECT_EQ(lms[0].levels.size(), 1u);
  size_t mismatches = 0, covered = 0;
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 32; ++i) {
      bool cpu = false;
      for (auto& T : tris) cpu = cpu || touchesCpu(T, i, j);
      bool gpu = l.texels[j * 32 + i].w > 0.0f;
      covered += cpu;
      if (cpu != gpu) {
        ++mismatches;
        ADD_FAILURE() << "texel " << i << "," << j << ": cpu " << cpu << " gpu " << gpu;
      }
    }
  EXPECT_GT(covered, 200u);
  EXPECT_EQ(mismatches, 0u);
  test::expectNoValidationMessages();
}

TEST(Lightmap, ExrReadsBackWithOpenExrAndPngIsDeterministic) {
  const std::vector<glm::vec4> rects = {{2.5f, 2.5f, 20.0f, 13.0f}, {3.0f, 16.0f, 29.5f, 30.0f}};
  Irradiance H0 = [](glm::vec2 p, uint32_t) { return glm::vec3(0.1f + p.x * 0.05f, 0.2f, 0.3f + p.y * 0.01f); };
  Irradiance H1 = [](glm::vec2 p, uint32_t c) { return glm::vec3(c ? 2.0f : 0.5f, p.y * 0.1f, 1.0f); };
  Synthetic s = makeRects(32, 32, rects, 2, {{"a", H0}, {"b", H1}});
  std::string dir = test::tempDir();
  std::vector<std::vector<uint8_t>> bytes[2];
  for (int run = 0; run < 2; ++run) {
    std::vector<Lightmap> lms = bakeLightmaps(test::gpu(), s.mesh, s.atlas, s.rad);
    ASSERT_EQ(lms.size(), 2u);
    EXPECT_EQ(lms[0].group, "a");
    EXPECT_EQ(lms[1].group, "b");
    for (const Lightmap& lm : lms) {
      std::string exr = dir + "/lightmap_" + lm.group + ".exr", png = dir + "/lightmap_" + lm.group + ".png";
      writeLightmapExr(exr, lm);
      writeLightmapPng(png, lm, 2.0f);
      bytes[run].push_back(readFile(exr));
      bytes[run].push_back(readFile(png));
      if (run == 1) continue;
      // OpenEXR sees a tiled half RGBA file with the full ROUND_DOWN mip chain.
      Imf::TiledRgbaInputFile in(exr.c_str());
      EXPECT_EQ(in.levelMode(), Imf::MIPMAP_LEVELS);
      EXPECT_EQ(in.levelRoundingMode(), Imf::ROUND_DOWN);
      EXPECT_EQ(in.numLevels(), int(lm.levels.size()));
      Lightmap back = readLightmapExr(exr);
      EXPECT_EQ(back.group, lm.group);
      ASSERT_EQ(back.levels.size(), lm.levels.size());
      for (size_t k = 0; k < lm.levels.size(); ++k) {
        ASSERT_EQ(back.levels[k].width, lm.levels[k].width);
        ASSERT_EQ(back.levels[k].height, lm.levels[k].height);
        for (size_t t = 0; t < lm.levels[k].texels.size(); ++t)
          for (int c = 0; c < 4; ++c) {
            float a = lm.levels[k].texels[t][c], b = back.levels[k].texels[t][c];
            ASSERT_NEAR(a, b, std::abs(a) * 1e-3f + 1e-4f) << "level " << k;   // half precision
          }
      }
      // No temporary left behind.
      for (auto& e : std::filesystem::directory_iterator(dir))
        EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
    }
  }
  ASSERT_EQ(bytes[0].size(), bytes[1].size());
  for (size_t i = 0; i < bytes[0].size(); ++i) EXPECT_TRUE(bytes[0][i] == bytes[1][i]) << "file " << i << " differs";
  test::expectNoValidationMessages();
}

TEST(Lightmap, BadInputThrowsOneLineErrors) {
  EXPECT_THROW(readLightmapExr("/nonexistent/lightmap_x.exr"), Error);
  std::string dir = test::tempDir();
  {
    std::ofstream(dir + "/bad.exr") << "not an exr";
  }
  try {
    readLightmapExr(dir + "/bad.exr");
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("bad.exr"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  Lightmap empty;
  EXPECT_THROW(writeLightmapExr(dir + "/e.exr", empty), Error);
  Synthetic s = makeRects(16, 16, {{1, 1, 5, 5}}, 0, {{"default", [](glm::vec2, uint32_t) { return glm::vec3(1); }}});
  s.rad.groups[0].cornerIrradiance.pop_back();
  EXPECT_THROW(bakeLightmaps(test::gpu(), s.mesh, s.atlas, s.rad), Error);
  s = makeRects(16, 16, {{1, 1, 5, 5}}, 0, {{"default", [](glm::vec2, uint32_t) { return glm::vec3(NAN); }}});
  EXPECT_THROW(bakeLightmaps(test::gpu(), s.mesh, s.atlas, s.rad), Error);
}
