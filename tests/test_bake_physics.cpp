// Lit scenes checked against what physics says by hand: no light through closed walls, a light
// group's lightmap that does not depend on the other groups, textured albedo in the bounce, and
// a solve that stops short of its tolerance says so.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/png.h"
#include "radatlas/bake.h"
#include "support/test_support.h"

using namespace radatlas;

namespace {

// A quad a-b-c-d cut into an n x n grid of quads (two triangles each), wound as a-b-c.
void addGrid(Object& o, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, int n, uint32_t mat) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      auto at = [&](float u, float v) { return a + (b - a) * u + (d - a) * v + (c - b - d + a) * (u * v); };
      const float u0 = float(i) / n, u1 = float(i + 1) / n, v0 = float(j) / n, v1 = float(j + 1) / n;
      const uint32_t base = uint32_t(o.positions.size());
      for (const glm::vec3& p : {at(u0, v0), at(u1, v0), at(u1, v1), at(u0, v1)}) o.positions.push_back(p);
      o.triangles.push_back({base, base + 1, base + 2});
      o.triangles.push_back({base, base + 2, base + 3});
      for (int k = 0; k < 2; ++k) {
        o.triangleMaterial.push_back(mat);
        o.triangleFace.push_back(uint32_t(o.triangleFace.size()));
      }
    }
}

Material material(const char* name, glm::vec3 albedo) {
  Material m;
  m.name = name;
  m.albedo = albedo;
  return m;
}

// The six walls of the box lo..hi facing inwards, each an n x n grid; material of the floor
// (y = lo.y) `floorMat`, of the others `wallMat`.
Object closedBox(glm::vec3 lo, glm::vec3 hi, int n, uint32_t floorMat, uint32_t wallMat) {
  Object o;
  o.name = "box";
  const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                          {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  addGrid(o, p[0], p[4], p[5], p[1], n, floorMat);   // floor, normal +y
  addGrid(o, p[3], p[2], p[6], p[7], n, wallMat);    // ceiling, -y
  addGrid(o, p[0], p[1], p[2], p[3], n, wallMat);    // z = lo, +z
  addGrid(o, p[4], p[7], p[6], p[5], n, wallMat);    // z = hi, -z
  addGrid(o, p[0], p[3], p[7], p[4], n, wallMat);    // x = lo, +x
  addGrid(o, p[1], p[5], p[6], p[2], n, wallMat);    // x = hi, -x
  return o;
}

BakeOptions quick(uint32_t res) {
  BakeOptions o;
  o.atlas.width = o.atlas.height = res;
  o.radiosity.hemicubeResolution = 32;
  return o;
}

const Lightmap& groupOf(const BakeResult& r, const std::string& name) {
  for (const Lightmap& lm : r.lightmaps)
    if (lm.group == name) return lm;
  throw Error("no group " + name);
}

// World point of every texel whose centre lies well inside a prepared triangle (page 0).
struct TexelPoint {
  size_t texel;
  glm::vec3 p;
  uint32_t triangle;
};
std::vector<TexelPoint> texelPoints(const BakeResult& r) {
  std::vector<TexelPoint> out;
  const float W = float(r.atlas.width), H = float(r.atlas.height);
  for (uint32_t t = 0; t < r.mesh.triangles.size(); ++t) {
    if (!r.atlas.trianglePage.empty() && r.atlas.trianglePage[t] != 0) continue;
    const glm::vec2 a = r.atlas.cornerUV[3 * t] * glm::vec2(W, H), b = r.atlas.cornerUV[3 * t + 1] * glm::vec2(W, H),
                    c = r.atlas.cornerUV[3 * t + 2] * glm::vec2(W, H);
    const float den = (b.y - c.y) * (a.x - c.x) + (c.x - b.x) * (a.y - c.y);
    if (std::abs(den) < 1e-9f) continue;
    const glm::vec2 lo = glm::min(a, glm::min(b, c)), hi = glm::max(a, glm::max(b, c));
    for (int y = int(lo.y); y <= int(hi.y) && y < int(H); ++y)
      for (int x = int(lo.x); x <= int(hi.x) && x < int(W); ++x) {
        const glm::vec2 q(float(x) + 0.5f, float(y) + 0.5f);
        const float l0 = ((b.y - c.y) * (q.x - c.x) + (c.x - b.x) * (q.y - c.y)) / den;
        const float l1 = ((c.y - a.y) * (q.x - c.x) + (a.x - c.x) * (q.y - c.y)) / den;
        const float l2 = 1 - l0 - l1;
        if (std::min({l0, l1, l2}) < 0.02f) continue;
        const glm::uvec3 T = r.mesh.triangles[t];
        out.push_back({size_t(y) * r.atlas.width + size_t(x),
                       l0 * r.mesh.positions[T.x] + l1 * r.mesh.positions[T.y] + l2 * r.mesh.positions[T.z], t});
      }
  }
  return out;
}

// One floor (2 half x 2 half, n x n quads at y = 0, facing up) of one grey material.
Scene floorScene(const char* source, float albedo, float half, int n) {
  Scene scene;
  scene.source = source;
  scene.materials = {material("floor", glm::vec3(albedo))};
  Object floor;
  floor.name = "floor";
  addGrid(floor, {-half, 0, -half}, {-half, 0, half}, {half, 0, half}, {half, 0, -half}, n, 0);
  scene.objects = {floor};
  return scene;
}

// A spot pointing straight down (cone angles in degrees).
Light downSpot(glm::vec3 position, float intensity, float innerDegrees, float outerDegrees, const char* group) {
  Light spot;
  spot.type = Light::Type::Spot;
  spot.position = position;
  spot.direction = {0, -1, 0};
  spot.intensity = intensity;
  spot.innerConeAngle = innerDegrees * float(M_PI) / 180.0f;
  spot.outerConeAngle = outerDegrees * float(M_PI) / 180.0f;
  spot.group = group;
  return spot;
}

// What a point light or spot with nothing in the way gives an upward-facing floor point p, in
// the lightmap's unit (LIGHTS.md): I cos / (pi d^2), times the spot's cone falloff t^2.
float unshadowedOnFloor(const Light& l, glm::vec3 p) {
  const glm::vec3 L = l.position - p;
  const float d2 = glm::dot(L, L), c = L.y / std::sqrt(d2);
  float att = 1.0f;
  if (l.type == Light::Type::Spot) {
    const float co = std::cos(l.outerConeAngle), ci = std::cos(l.innerConeAngle);
    const float t = std::clamp((c - co) / (ci - co), 0.0f, 1.0f);
    att = t * t;
  }
  return l.intensity * att * c / d2 / float(M_PI);
}

}  // namespace

// A closed box (each wall a grid, so rays meet shared edges) under a sun and a point light
// outside it is dark inside. Before, shadow rays slipped between two triangles of a wall at
// their shared edge (Embree without RTC_SCENE_FLAG_ROBUST: texels lit at 0.23 inside a room), and
// element corners on the room's edges, lifted along the normal only, started on the adjacent
// wall and left through it (their light, reflected, reached every wall: mean 0.023).
TEST(BakePhysics, ClosedBoxIsDarkUnderLightsOutsideIt) {
  Scene scene;
  scene.source = "test:closed-box";
  scene.materials = {material("white", glm::vec3(0.8f))};
  scene.objects = {closedBox({-2, 0, -2}, {2, 3, 2}, 4, 0, 0)};
  Light sun;
  sun.type = Light::Type::Directional;
  sun.direction = glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f));
  sun.intensity = 3.0f;
  sun.group = "sun";
  Light bulb;
  bulb.type = Light::Type::Point;
  bulb.position = {0.5f, 5.0f, 0.3f};
  bulb.intensity = 30.0f;
  bulb.group = "bulb";
  scene.lights = {sun, bulb};
  const BakeResult r = bakeScene(test::gpu(), scene, quick(96));
  // What the sun would give a floor it reached: E cos / pi.
  const float open = 3.0f * 0.95f / float(M_PI);
  for (const char* g : {"sun", "bulb"}) {
    float worst = 0;
    size_t lit = 0;
    for (const glm::vec4& t : groupOf(r, g).levels[0].texels) {
      worst = std::max({worst, t.x, t.y, t.z});
      lit += t.x > 0 || t.y > 0 || t.z > 0;
    }
    std::printf("%s: brightest texel inside the closed box %.3g (%zu texels lit)\n", g, worst, lit);
    EXPECT_LT(worst, 1e-4f * open) << g;
  }
  for (size_t g = 0; g < r.radiosity.groups.size(); ++g) {
    float worst = 0;
    for (const glm::vec3& c : r.radiosity.groups[g].cornerIrradiance) worst = std::max({worst, c.x, c.y, c.z});
    EXPECT_LT(worst, 1e-4f * open) << "element solution of " << r.radiosity.groups[g].name;
  }
  test::expectNoValidationMessages();
}

// A closed box [lo, hi] facing outwards, as an architectural exporter writes a wall or a slab.
Object solidBox(const char* name, glm::vec3 lo, glm::vec3 hi, uint32_t mat) {
  Object o;
  o.name = name;
  const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                          {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  addGrid(o, p[0], p[1], p[5], p[4], 1, mat);   // y = lo, -y
  addGrid(o, p[3], p[7], p[6], p[2], 1, mat);   // y = hi, +y
  addGrid(o, p[0], p[3], p[2], p[1], 1, mat);   // z = lo, -z
  addGrid(o, p[4], p[5], p[6], p[7], 1, mat);   // z = hi, +z
  addGrid(o, p[0], p[4], p[7], p[3], 1, mat);   // x = lo, -x
  addGrid(o, p[1], p[2], p[6], p[5], 1, mat);   // x = hi, +x
  return o;
}

// A room as architecture exporters model it: a floor slab and a ceiling slab that reach past the
// walls, and four walls, each a separate box standing through both slabs and overlapping at the
// corners; no window, a sky and a sun outside. Inside it must be dark. The floor's and ceiling's
// elements (about 0.4 units here, 1.1 in a 6 x 4 m room) straddled the walls: seen from a
// centroid outside, an element took the sky and carried it to its corners inside the room, where
// the final gather's rays read it (here: interior mean 0.0167 of L_sky, 0.0072 of the sun's open
// value). Elements that geometry cuts are now split (RadiosityOptions::occluderRefineLevels) and a
// corner averages only elements on its side; the bake without the splits (the corner rule alone)
// is printed for comparison: 0.0099 and 0.0061.
TEST(BakePhysics, RoomOfSeparateWallBoxesIsDarkInside) {
  Scene scene;
  scene.source = "test:room-of-boxes";
  scene.materials = {material("wall", glm::vec3(0.7f))};
  const float W = 4, D = 3, H = 2.5f, T = 0.2f;
  scene.objects = {solidBox("slab", {-0.4f, -0.25f, -0.4f}, {W + 0.4f, 0, D + 0.4f}, 0),
                   solidBox("ceiling", {-0.4f, H, -0.4f}, {W + 0.4f, H + 0.25f, D + 0.4f}, 0),
                   solidBox("west", {-T, -0.1f, -T}, {0, H + 0.1f, D + T}, 0),
                   solidBox("east", {W, -0.1f, -T}, {W + T, H + 0.1f, D + T}, 0),
                   solidBox("north", {-T, -0.1f, -T}, {W + T, H + 0.1f, 0}, 0),
                   solidBox("south", {-T, -0.1f, D}, {W + T, H + 0.1f, D + T}, 0)};
  Light sun;
  sun.type = Light::Type::Directional;
  sun.direction = glm::normalize(glm::vec3(0.3f, -0.6f, -1.0f));
  sun.intensity = 10.0f;
  sun.group = "sun";
  scene.lights = {sun};
  scene.sky = glm::vec3(1.0f);
  // Texel value of an open floor: L_sky under the sky, E cos / pi under the sun.
  const float open[2] = {1.0f, 10.0f * 0.6f / glm::length(glm::vec3(0.3f, -0.6f, -1.0f)) / float(M_PI)};
  const char* groups[2] = {"sky", "sun"};
  auto inside = [&](glm::vec3 p) {
    const float e = 1e-3f;
    return p.x > e && p.x < W - e && p.y > -e && p.y < H + e && p.z > e && p.z < D - e;
  };
  float mean[2][2] = {}, worst[2][2] = {};
  for (int pass = 0; pass < 2; ++pass) {
    BakeOptions o = quick(128);
    if (pass == 0) o.radiosity.occluderRefineLevels = 0;
    const BakeResult r = bakeScene(test::gpu(), scene, o);
    for (int g = 0; g < 2; ++g) {
      const Lightmap& lm = groupOf(r, groups[g]);
      double sum = 0;
      size_t n = 0;
      for (const TexelPoint& tp : texelPoints(r)) {
        if (!inside(tp.p)) continue;
        const glm::vec4 t = lm.levels[0].texels[tp.texel];
        const float v = (t.x + t.y + t.z) / 3.0f / open[g];
        sum += v;
        ++n;
        worst[pass][g] = std::max(worst[pass][g], v);
      }
      ASSERT_GT(n, 1000u);
      mean[pass][g] = float(sum / double(n));
      std::printf("%s %s: interior texels (%zu) mean %.3g, brightest %.3g of the open floor's\n",
                  pass ? "now" : "without splits", groups[g], n, mean[pass][g], worst[pass][g]);
    }
  }
  for (int g = 0; g < 2; ++g) {
    EXPECT_LT(mean[1][g], 1e-3f) << groups[g];
    EXPECT_LT(worst[1][g], 0.02f) << groups[g];
    EXPECT_LT(mean[1][g], 0.2f * mean[0][g]) << groups[g];
  }
  test::expectNoValidationMessages();
}

// Under a point light and a spot, with nothing in the way, every texel of a floor is I cos / (pi d^2)
// (times the cone falloff), interpolated or not. The direct pass interpolated its lattice's texels
// when the neighbours agreed within 10%, the falloff with the visibility: straight under the point
// light neighbours on both sides agree and the peak between them was cut, -3.6% at 256^2 (1% of
// the floor's texels over 1% off). Interpolated texels now take their neighbours' visibility and
// their own unshadowed falloff.
TEST(BakePhysics, PointAndSpotLightOnAFloorAreExactAtEveryTexel) {
  Scene scene = floorScene("test:lit-floor", 0.5f, 5.0f, 1);
  Light bulb;
  bulb.type = Light::Type::Point;
  bulb.position = {0.3f, 2.0f, -0.7f};
  bulb.intensity = 10.0f;
  bulb.group = "bulb";
  scene.lights = {bulb, downSpot({-2.0f, 1.5f, 2.0f}, 30.0f, 20.0f, 40.0f, "spot")};
  const BakeResult r = bakeScene(test::gpu(), scene, quick(256));
  EXPECT_LT(4 * r.lightmapReport.directEvaluated, r.lightmapReport.texels);   // most texels were interpolated
  for (const Light& l : scene.lights) {
    const Lightmap& lm = groupOf(r, l.group);
    float worst = 0, peak = 0;
    size_t n = 0;
    for (const TexelPoint& tp : texelPoints(r)) {
      const float want = unshadowedOnFloor(l, tp.p);
      peak = std::max(peak, want);
      const float got = lm.levels[0].texels[tp.texel].x;
      worst = std::max(worst, std::abs(got - want) / std::max(want, 1e-3f * l.intensity));
      ++n;
    }
    std::printf("%s: %zu texels, worst error %.3g%% (peak %.3g)\n", l.group.c_str(), n, 100.0 * worst, peak);
    ASSERT_GT(n, 30000u);
    EXPECT_LT(worst, 0.004f) << l.group;
  }
  test::expectNoValidationMessages();
}

// A spot's lightmap is its own whatever else lights the scene: on a floor under a spot (group
// "spot") and a sun 40 times brighter (group "sun"), the spot's texels follow I cos / d^2 x the
// cone falloff. The interpolation used to judge the neighbours' spread on the sum of the groups,
// so the spot's cone edge, small beside the sun, was interpolated across: +46% there.
TEST(BakePhysics, DimGroupBesideABrightGroupKeepsItsShape) {
  Scene scene = floorScene("test:spot-and-sun", 0.5f, 4.0f, 8);
  const Light spot = downSpot({-1, 2, 0}, 200.0f / float(4 * M_PI), 10.0f, 40.0f, "spot");
  Light sun;
  sun.type = Light::Type::Directional;
  sun.direction = {0, -1, 0};
  sun.intensity = 60.0f;
  sun.group = "sun";
  scene.lights = {spot, sun};
  const BakeResult r = bakeScene(test::gpu(), scene, quick(256));
  const Lightmap& lm = groupOf(r, "spot");
  const float peak = spot.intensity / 4.0f / float(M_PI);
  double worst = 0;
  size_t n = 0;
  for (const TexelPoint& tp : texelPoints(r)) {
    const float want = unshadowedOnFloor(spot, tp.p);
    if (want < 0.05f * peak) continue;   // the cone's rim, where a texel's width is most of the value
    const float got = lm.levels[0].texels[tp.texel].x;
    worst = std::max(worst, std::abs(double(got) / want - 1));
    ++n;
  }
  std::printf("spot beside a bright sun: %zu texels, worst %.2f%% off I cos / d^2 x cone\n", n, 100 * worst);
  ASSERT_GT(n, 1000u);
  EXPECT_LT(worst, 0.08);
  test::expectNoValidationMessages();
}

// The light a textured surface reflects is its colour times its texture: a white floor colour
// with a dark texture (sRGB 20: linear 0.007) bounces as a floor of colour 0.007 does. Before,
// the texture was ignored: the ceiling of a room with such a floor got 62% more light.
TEST(BakePhysics, TexturedAlbedoBouncesWithItsTexture) {
  std::vector<uint8_t> px(8 * 8 * 4, 20);
  for (size_t i = 3; i < px.size(); i += 4) px[i] = 255;
  Texture dark;
  dark.encoded = encodePngRgba(px.data(), 8, 8);
  dark.mimeType = "image/png";
  auto room = [&](bool textured) {
    Scene s;
    s.source = textured ? "test:textured-floor" : "test:dark-floor";
    Material floorMat = material("floor", glm::vec3(textured ? 1.0f : 0.00699541f));
    if (textured) {
      floorMat.albedoTexture = 0;
      s.textures = {dark};
    }
    s.materials = {floorMat, material("wall", glm::vec3(0.7f))};
    s.objects = {closedBox({-2, 0, -2}, {2, 3, 2}, 2, 0, 1)};
    Light l;
    l.position = {0.0f, 2.5f, 0.0f};
    l.intensity = 10.0f;
    s.lights = {l};
    return s;
  };
  auto ceilingMean = [](const BakeResult& r) {
    double s = 0;
    size_t n = 0;
    for (const TexelPoint& tp : texelPoints(r))
      if (tp.p.y > 2.999f) s += r.lightmaps[0].levels[0].texels[tp.texel].x, ++n;
    return n ? s / double(n) : 0.0;
  };
  const BakeResult textured = bakeScene(test::gpu(), room(true), quick(96));
  const BakeResult plain = bakeScene(test::gpu(), room(false), quick(96));
  const double a = ceilingMean(textured), b = ceilingMean(plain);
  std::printf("ceiling mean: textured floor %.4f, floor of the texture's colour %.4f\n", a, b);
  ASSERT_GT(b, 0.0);
  EXPECT_NEAR(a / b, 1.0, 0.02);
  test::expectNoValidationMessages();
}

// A solve stopped by maxIterations short of its tolerance is a warning: a closed white box
// (albedo 1) never converges, and before, 10,000 iterations ended there without a word.
TEST(BakePhysics, UnconvergedSolveWarns) {
  Scene scene;
  scene.source = "test:white-box";
  scene.materials = {material("white", glm::vec3(1.0f))};
  scene.objects = {closedBox({-1, 0, -1}, {1, 2, 1}, 1, 0, 0)};
  Light l;
  l.position = {0.0f, 1.0f, 0.0f};
  scene.lights = {l};
  BakeOptions o = quick(32);
  o.radiosity.maxIterations = 20;
  const BakeResult r = bakeScene(test::gpu(), scene, o);
  EXPECT_EQ(r.radiosity.report.iterations, 20u);
  bool warned = false;
  for (const std::string& w : r.radiosity.report.warnings) warned |= w.find("not converged after 20 iterations") != std::string::npos;
  EXPECT_TRUE(warned);
  // A box that converges says nothing of it.
  scene.materials[0].albedo = glm::vec3(0.5f);
  const BakeResult ok = bakeScene(test::gpu(), scene, quick(32));
  for (const std::string& w : ok.radiosity.report.warnings) EXPECT_EQ(w.find("not converged"), std::string::npos) << w;
  test::expectNoValidationMessages();
}
