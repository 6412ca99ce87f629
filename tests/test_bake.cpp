// The whole bake through files: bakeScene -> writeBakeDirectory -> loadBake -> renderPreview,
// compared with the in-memory path and with the vertex-mode render of the same solution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include <nlohmann/json.hpp>
#include <stb/stb_image.h>
#include <tiny_gltf.h>

#include "radatlas/bake.h"
#include "radatlas/io.h"
#include "support/test_support.h"

using namespace radatlas;

namespace {

BakeOptions smallBake() {
  BakeOptions o;
  o.atlas.width = o.atlas.height = 64;
  o.radiosity.elementTexels = 16;
  o.radiosity.hemicubeResolution = 32;
  o.radiosity.bounces = 3;
  return o;
}

// The final-gather tests' bake: a side x side page, hemicubes of 32, `rays` indirect rays a texel.
BakeOptions gatherBake(uint32_t side, uint32_t rays) {
  BakeOptions o;
  o.atlas.width = o.atlas.height = side;
  o.radiosity.hemicubeResolution = 32;
  o.lightmap.gather.indirectRays = rays;
  return o;
}

double meanAbsDiff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i)
    if (i % 4 != 3) s += std::abs(int(a[i]) - int(b[i]));
  return s / (a.size() * 0.75);
}

}  // namespace

TEST(RenderBake, CornellBakeDirectoryRoundTrips) {
  const Scene scene = cornellBox();
  const BakeOptions o = smallBake();
  BakeResult r = bakeScene(test::gpu(), scene, o);
  ASSERT_EQ(r.lightmaps.size(), 1u);
  const std::string dir = test::tempDir() + "/bake";
  writeBakeDirectory(dir, scene, r, o);
  for (const char* f : {"bake.json", "bake-timings.json", "scene.glb", "lightmap_default.exr", "lightmap_default.png",
                        "vertex_default.bin"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  EXPECT_FALSE(std::filesystem::exists(dir + "/scene.obj"));

  // bake.json says what the files mean and has no wall-clock value.
  std::ifstream jf(dir + "/bake.json");
  nlohmann::json j = nlohmann::json::parse(jf);
  EXPECT_EQ(j["format"], "radatlas-bake");
  EXPECT_EQ(j["groups"][0]["name"], "default");
  EXPECT_EQ(j["atlas"]["width"], 64);
  EXPECT_FALSE(j.contains("timings"));
  EXPECT_TRUE(j.contains("camera"));
  EXPECT_EQ(bakeJson(scene, r, o), [&] {
    std::ifstream f(dir + "/bake.json");
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }());

  RenderInput fromFiles = loadBake(dir);
  RenderInput inMemory = renderInputFromBake(scene, r);
  ASSERT_TRUE(fromFiles.scene.camera.has_value());
  EXPECT_EQ(fromFiles.scene.triangleCount(), scene.triangleCount());
  ASSERT_EQ(fromFiles.lightmaps.size(), 1u);
  EXPECT_EQ(fromFiles.lightmaps[0].levels.size(), r.lightmaps[0].levels.size());
  ASSERT_EQ(fromFiles.vertexColors.size(), 1u);

  RenderOptions ro;
  ro.width = 96;
  ro.height = 96;
  ro.camera = defaultCamera(fromFiles.scene);
  EXPECT_EQ(ro.camera.eye, scene.camera->eye);
  std::vector<uint8_t> a = renderPreview(test::gpu(), fromFiles, ro);
  std::vector<uint8_t> b = renderPreview(test::gpu(), inMemory, ro);
  // Same picture up to the EXR's half-float rounding.
  const double fileVsMemory = meanAbsDiff(a, b);
  EXPECT_LT(fileVsMemory, 0.5);
  // Something is lit: the mean is well above black.
  double mean = 0;
  for (size_t i = 0; i < a.size(); ++i)
    if (i % 4 != 3) mean += a[i];
  mean /= a.size() * 0.75;
  EXPECT_GT(mean, 20.0);

  // Vertex mode draws the same solution, interpolated per input triangle: close on average.
  ro.mode = RenderOptions::Mode::Vertex;
  std::vector<uint8_t> v = renderPreview(test::gpu(), fromFiles, ro);
  std::vector<uint8_t> vm = renderPreview(test::gpu(), inMemory, ro);
  EXPECT_EQ(v, vm);  // float32 in both: identical
  const double vertexVsLightmap = meanAbsDiff(a, v);
  EXPECT_LT(vertexVsLightmap, 25.0);
  std::printf("file vs memory %.3f, vertex vs lightmap %.2f (of 255), mean %.1f\n", fileVsMemory, vertexVsLightmap, mean);

  // A weight of 0 for the only group leaves emission only: the light stays lit, walls go black.
  ro.mode = RenderOptions::Mode::Lightmap;
  ro.weights = {{"default", 0.0f}};
  std::vector<uint8_t> dark = renderPreview(test::gpu(), fromFiles, ro);
  double darkMean = 0;
  for (size_t i = 0; i < dark.size(); ++i)
    if (i % 4 != 3) darkMean += dark[i];
  darkMean /= dark.size() * 0.75;
  EXPECT_LT(darkMean, 5.0);
  test::expectNoValidationMessages();
}

TEST(RenderBake, BrokenBakeDirectoriesGiveOneLineErrors) {
  const std::string dir = test::tempDir();
  EXPECT_THROW(loadBake(dir + "/missing"), Error);
  { std::ofstream(dir + "/bake.json") << "{ not json"; }
  try {
    loadBake(dir);
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bake.json"), std::string::npos);
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
  { std::ofstream(dir + "/bake.json") << R"({"format": "radatlas-bake", "formatVersion": 1, "files": {"scene": "scene.glb"}})"; }
  EXPECT_THROW(loadBake(dir), Error);  // scene.glb missing
  // A value of the wrong JSON type (fuzz_bake_json's finding: an array for "format") is the file's
  // error, naming it, not an internal one.
  { std::ofstream(dir + "/bake.json") << R"({"format": ["radatlas-bake"], "formatVersion": 1})"; }
  try {
    loadBake(dir);
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bake.json"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

TEST(BakeDirectory, ADirectoryWithoutBakeJsonIsRefused) {
  std::string dir = test::tempDir();
  EXPECT_THROW(loadBake(dir), Error);
}


namespace {

uint8_t srgb8(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  const float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
  return uint8_t(std::lround(std::clamp(s, 0.0f, 1.0f) * 255.0f));
}

// A 2 x 2 m floor (one quad) with a closed 0.5 m cube standing on it, open to a uniform sky.
Scene floorWithCube() {
  Scene s;
  s.source = "test:floor-with-cube";
  Material m;
  m.name = "grey";
  m.albedo = glm::vec3(0.5f);
  s.materials.push_back(m);
  s.sky = glm::vec3(1.0f);
  Object floor;
  floor.name = "floor";
  floor.positions = {{-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  floor.triangleMaterial = {0, 0};
  floor.triangleFace = {0, 1};
  Object cube;
  cube.name = "cube";
  const float h = 0.25f;
  for (int i = 0; i < 8; ++i) cube.positions.push_back({i & 1 ? h : -h, i & 2 ? 2 * h : 0.0f, i & 4 ? h : -h});
  // Outward faces, counter-clockwise seen from outside.
  const int q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (auto& f : q) {
    cube.triangles.push_back({uint32_t(f[0]), uint32_t(f[1]), uint32_t(f[2])});
    cube.triangles.push_back({uint32_t(f[0]), uint32_t(f[2]), uint32_t(f[3])});
  }
  cube.triangleMaterial.assign(cube.triangles.size(), 0);
  for (uint32_t t = 0; t < cube.triangles.size(); ++t) cube.triangleFace.push_back(t);
  s.objects = {floor, cube};
  return s;
}

}  // namespace

TEST(BakeDirectory, SceneGlbCarriesEveryLightGroupWithItsRange) {
  // The Cornell box plus a bright lamp in a second group: far above 1 near the lamp, which an
  // 8-bit image at a fixed exposure would clip.
  Scene scene = cornellBox();
  Light lamp;
  lamp.name = "lamp";
  lamp.group = "lamp";
  lamp.position = {0.42f, 0.12f, 0.15f};
  lamp.intensity = 0.2f;
  scene.lights.push_back(lamp);
  const BakeOptions o = smallBake();
  const BakeResult r = bakeScene(test::gpu(), scene, o);
  ASSERT_EQ(r.lightmaps.size(), 2u);
  EXPECT_GT(lightmapMaxValue(r.lightmaps[1]), 1.0f);  // the range a fixed-exposure PNG would clip
  const std::string dir = test::tempDir() + "/groups";
  writeBakeDirectory(dir, scene, r, o);

  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, dir + "/scene.glb")) << err;
  const Lightmap mix = mixLightmaps(r.lightmaps);
  const double pi = 3.14159265358979323846;
  // The image of texture `tex` decodes to srgb(rgb / max) of `lm`, so that texel * intensity / pi
  // gives the lightmap value back: nothing clipped, the maximum at 255.
  auto expectImage = [&](int tex, const Lightmap& lm, double intensity) {
    const double scale = lightmapMaxValue(lm);
    EXPECT_NEAR(intensity, pi * scale, 1e-5 * intensity) << lm.group;
    const tinygltf::Image& im = m.images[m.textures[tex].source];
    const tinygltf::BufferView& bv = m.bufferViews[im.bufferView];
    int w = 0, h = 0, n = 0;
    unsigned char* px = stbi_load_from_memory(m.buffers[bv.buffer].data.data() + bv.byteOffset, int(bv.byteLength),
                                              &w, &h, &n, 4);
    ASSERT_NE(px, nullptr);
    ASSERT_EQ(uint32_t(w), lm.levels[0].width);
    int maxByte = 0;
    size_t off = 0;
    for (size_t t = 0; t < lm.levels[0].texels.size(); ++t)
      for (int c = 0; c < 3; ++c) {
        maxByte = std::max(maxByte, int(px[4 * t + c]));
        if (std::abs(int(px[4 * t + c]) - int(srgb8(float(lm.levels[0].texels[t][c] / scale)))) > 1) ++off;
      }
    stbi_image_free(px);
    EXPECT_EQ(maxByte, 255) << lm.group;
    EXPECT_EQ(off, 0u) << lm.group;
  };
  ASSERT_FALSE(m.materials.empty());
  for (const tinygltf::Material& mat : m.materials) {
    SCOPED_TRACE(mat.name);
    const tinygltf::Value& moz = mat.extensions.at("MOZ_lightmap");
    expectImage(moz.Get("index").GetNumberAsInt(), mix, moz.Get("intensity").GetNumberAsDouble());
    const tinygltf::Value& list = mat.extras.Get("radatlas").Get("lightmaps");
    ASSERT_TRUE(list.IsArray());
    ASSERT_EQ(list.ArrayLen(), 2u);
    for (size_t g = 0; g < 2; ++g) {
      EXPECT_EQ(list.Get(int(g)).Get("group").Get<std::string>(), r.lightmaps[g].group);
      EXPECT_EQ(list.Get(int(g)).Get("texCoord").GetNumberAsInt(), 1);
      expectImage(list.Get(int(g)).Get("index").GetNumberAsInt(), r.lightmaps[g],
                  list.Get(int(g)).Get("intensity").GetNumberAsDouble());
    }
  }
  // The mix image is not a group; bake.json names what MOZ_lightmap shows.
  std::ifstream jf(dir + "/bake.json");
  nlohmann::json j = nlohmann::json::parse(jf);
  EXPECT_EQ(j["gltf"]["mozLightmap"], "mix of all groups at weight 1");
  EXPECT_NEAR(j["groups"][1]["gltfMaxValue"].get<double>(), lightmapMaxValue(r.lightmaps[1]),
              1e-5 * lightmapMaxValue(r.lightmaps[1]));
  // The file still reads back and renders as before.
  EXPECT_EQ(loadBake(dir).lightmaps.size(), 2u);
  test::expectNoValidationMessages();
}

TEST(FinalGather, TexelsUnderGeometryAreInvalidAndFilledFromTheirChart) {
  const Scene scene = floorWithCube();
  BakeOptions o = gatherBake(128, 32);
  BakeResult r = bakeScene(test::gpu(), scene, o);
  const LightmapReport& lr = r.lightmapReport;
  EXPECT_EQ(lr.method, "final gather");
  EXPECT_GT(lr.invalid, 0u);       // the floor under the cube (and the cube's bottom face)
  EXPECT_EQ(lr.unfilled, 0u);
  EXPECT_GT(lr.gathered, 0u);
  EXPECT_EQ(lr.gathered + lr.interpolated + lr.invalid, lr.texels);
  // The floor's chart is lit by the sky everywhere; without the fill its texels under the cube
  // would read 0 (they see only the cube's back faces).
  ASSERT_EQ(r.lightmaps.size(), 1u);
  const LightmapLevel& l0 = r.lightmaps[0].levels[0];
  const uint32_t floorChart = r.atlas.triangleChart[0];
  float lo = 1e30f, hi = 0;
  for (uint32_t t = 0; t < r.mesh.triangles.size(); ++t) {
    if (r.atlas.triangleChart[t] != floorChart) continue;
    for (int k = 0; k < 3; ++k) {
      // Sample the texels along the triangle from each corner towards the centroid.
      const glm::vec2 c = (r.atlas.cornerUV[3 * t] + r.atlas.cornerUV[3 * t + 1] + r.atlas.cornerUV[3 * t + 2]) / 3.0f;
      for (float s = 0.05f; s <= 1.0f; s += 0.05f) {
        const glm::vec2 uv = glm::mix(r.atlas.cornerUV[3 * t + k], c, s);
        const uint32_t x = uint32_t(uv.x * l0.width), y = uint32_t(uv.y * l0.height);
        const float v = l0.texels[size_t(y) * l0.width + x].y;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  EXPECT_GT(lo, 0.05f * hi) << "a floor texel is dark: lo " << lo << " hi " << hi;
  test::expectNoValidationMessages();
}

TEST(FinalGather, GlassPaneLetsTheSkyThrough) {
  // The floor with its cube under a 6 x 6 pane at height 1.5 (facing the sky): of opacity 0.2
  // (glass, under kSeeThroughOpacity) the floor's lightmap is what it is without the pane; opaque,
  // the floor is dark. The lightmap's final gather and the solve both see through glass.
  auto floorMean = [](const BakeResult& r) {
    const LightmapLevel& l0 = r.lightmaps[0].levels[0];
    double sum = 0;
    int n = 0;
    for (uint32_t t = 0; t < r.mesh.triangles.size(); ++t) {
      if (r.mesh.triangleObject[t] != 0) continue;  // the floor
      for (float a = 0.1f; a < 0.9f; a += 0.1f)
        for (float b = 0.1f; a + b < 0.9f; b += 0.1f) {
          const glm::vec2 uv = r.atlas.cornerUV[3 * t] * (1 - a - b) + r.atlas.cornerUV[3 * t + 1] * a + r.atlas.cornerUV[3 * t + 2] * b;
          sum += l0.texels[size_t(uv.y * l0.height) * l0.width + size_t(uv.x * l0.width)].y;
          ++n;
        }
    }
    return sum / n;
  };
  BakeOptions o = gatherBake(128, 64);
  const double open = floorMean(bakeScene(test::gpu(), floorWithCube(), o));
  double withPane[2];
  for (int glass = 0; glass < 2; ++glass) {
    Scene s = floorWithCube();
    Material m;
    m.name = glass ? "glass" : "board";
    m.opacity = glass ? 0.2f : 1.0f;
    s.materials.push_back(m);
    Object pane;
    pane.name = "pane";
    pane.positions = {{-3, 1.5f, -3}, {-3, 1.5f, 3}, {3, 1.5f, 3}, {3, 1.5f, -3}};
    pane.triangles = {{0, 1, 2}, {0, 2, 3}};
    pane.triangleMaterial = {1, 1};
    pane.triangleFace = {0, 1};
    s.objects.push_back(pane);
    withPane[glass] = floorMean(bakeScene(test::gpu(), s, o));
  }
  EXPECT_GT(open, 0.5);
  EXPECT_NEAR(withPane[1], open, 0.02 * open);
  EXPECT_LT(withPane[0], 0.3 * open);
  test::expectNoValidationMessages();
}

TEST(FinalGather, CabinOfOneSidedPanelsSeenThroughGlassIsGatheredNotFilled) {
  // A car's cabin as CAD exports it: single-sided panels facing out (a 2 x 1 x 2 box: roof, two
  // opaque side walls, glass front and back of opacity 0.2) on a 6 x 6 floor under a sky of 1,
  // and a floor mat 1 mm over the floor in one half of the cabin. Inside, a point sees the
  // panels' backs (which occlude and reflect nothing) and the sky through the glass: its texel is
  // the share of its cosine-weighted hemisphere that leaves through the glass, computed here
  // exactly from the box. Before, 25% of validity rays on back faces made such texels invalid:
  // the floor's inside took the outside's values from its chart (0.68 against 0.27) and the mat,
  // a chart with no valid texel, was set to 0 (now 0.270 and 0.263 against 0.270 and 0.267).
  // Found baking a car cabin of one-sided panels behind glass: seat tops black, the floor around
  // them lit as outdoors.
  Scene s;
  s.source = "test:glass-cabin";
  Material grey, glass;
  grey.name = "grey";
  grey.albedo = glm::vec3(0.5f);
  glass.name = "glass";
  glass.albedo = glm::vec3(0.5f);
  glass.opacity = 0.2f;
  s.materials = {grey, glass};
  s.sky = glm::vec3(1.0f);
  auto quad = [&](const char* name, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, uint32_t material) {
    Object q;
    q.name = name;
    q.positions = {a, b, c, d};   // counter-clockwise seen from the front
    q.triangles = {{0, 1, 2}, {0, 2, 3}};
    q.triangleMaterial = {material, material};
    q.triangleFace = {0, 1};
    s.objects.push_back(q);
  };
  quad("floor", {-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, 0);
  quad("mat", {-0.8f, 0.001f, -0.8f}, {-0.8f, 0.001f, 0.8f}, {0, 0.001f, 0.8f}, {0, 0.001f, -0.8f}, 0);
  quad("roof", {-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, 0);
  quad("wall+x", {1, 0, -1}, {1, 1, -1}, {1, 1, 1}, {1, 0, 1}, 0);
  quad("wall-x", {-1, 0, 1}, {-1, 1, 1}, {-1, 1, -1}, {-1, 0, -1}, 0);
  quad("glass+z", {1, 0, 1}, {1, 1, 1}, {-1, 1, 1}, {-1, 0, 1}, 1);
  quad("glass-z", {-1, 0, -1}, {-1, 1, -1}, {1, 1, -1}, {1, 0, -1}, 1);
  // The share of p's hemisphere (cosine-weighted, around +y) that leaves the box through z = +-1.
  auto throughGlass = [](glm::dvec3 p) {
    const int N = 96;
    int open = 0;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) {
        const double u = (i + 0.5) / N, phi = 2 * 3.14159265358979 * (j + 0.5) / N, r = std::sqrt(u);
        const glm::dvec3 d(r * std::cos(phi), std::sqrt(1 - u), r * std::sin(phi));
        const double tx = d.x > 0 ? (1 - p.x) / d.x : d.x < 0 ? (-1 - p.x) / d.x : 1e30;
        const double ty = (1 - p.y) / d.y;
        const double tz = d.z > 0 ? (1 - p.z) / d.z : d.z < 0 ? (-1 - p.z) / d.z : 1e30;
        open += tz < tx && tz < ty;
      }
    return double(open) / (N * N);
  };
  BakeOptions o = gatherBake(128, 64);
  const BakeResult r = bakeScene(test::gpu(), s, o);
  ASSERT_EQ(r.lightmaps.size(), 1u);
  const LightmapLevel& l0 = r.lightmaps[0].levels[0];
  // Texel and exact value at interior points of an object's triangles inside the region.
  auto compare = [&](uint32_t object, glm::vec2 xlo, glm::vec2 xhi, double& baked, double& exact) {
    baked = exact = 0;
    int n = 0;
    for (uint32_t t = 0; t < r.mesh.triangles.size(); ++t) {
      if (r.mesh.triangleObject[t] != object) continue;
      const glm::uvec3 tri = r.mesh.triangles[t];
      for (float a = 0.02f; a < 1.0f; a += 0.04f)
        for (float b = 0.02f; a + b < 1.0f; b += 0.04f) {
          const glm::vec3 p = r.mesh.positions[tri.x] * (1 - a - b) + r.mesh.positions[tri.y] * a + r.mesh.positions[tri.z] * b;
          if (p.x < xlo.x || p.x > xhi.x || p.z < xlo.y || p.z > xhi.y) continue;
          const glm::vec2 uv = r.atlas.cornerUV[3 * t] * (1 - a - b) + r.atlas.cornerUV[3 * t + 1] * a + r.atlas.cornerUV[3 * t + 2] * b;
          baked += l0.texels[size_t(uv.y * l0.height) * l0.width + size_t(uv.x * l0.width)].y;
          exact += throughGlass(glm::dvec3(p));
          ++n;
        }
    }
    ASSERT_GT(n, 20) << "object " << object;
    baked /= n;
    exact /= n;
  };
  double floorBaked, floorExact, matBaked, matExact;
  compare(0, {0.15f, -0.85f}, {0.85f, 0.85f}, floorBaked, floorExact);   // the cabin's floor beside the mat
  compare(1, {-0.8f, -0.8f}, {0.0f, 0.8f}, matBaked, matExact);
  EXPECT_GT(floorExact, 0.15);
  EXPECT_NEAR(floorBaked, floorExact, 0.1 * floorExact) << "the floor inside the cabin";
  EXPECT_NEAR(matBaked, matExact, 0.1 * matExact) << "the floor mat";
  EXPECT_EQ(r.lightmapReport.unfilled, 0u);
  test::expectNoValidationMessages();
}

TEST(FinalGather, TexelsPastTheHalfRangeAreClampedAndSaid) {
  // A sky of 1e5 W/(sr m^2) (irradiance ~3e5 on the floor) is past the half-float EXR's range:
  // such texels read back as inf before. Now they are written as 65504 and the bake says so.
  Scene scene = floorWithCube();
  scene.sky = glm::vec3(1e5f);
  BakeOptions o = gatherBake(64, 16);
  const BakeResult r = bakeScene(test::gpu(), scene, o);
  bool said = false;
  for (const std::string& w : r.warnings) said |= w.find("past the half-float EXR's largest value 65504") != std::string::npos;
  EXPECT_TRUE(said);
  const std::string exr = test::tempDir() + "/lightmap_sky.exr";
  writeLightmapExr(exr, r.lightmaps[0]);
  const Lightmap back = readLightmapExr(exr);
  float top = 0;
  for (const glm::vec4& v : back.levels[0].texels) {
    ASSERT_TRUE(std::isfinite(v.x + v.y + v.z + v.w));
    top = std::max(top, v.y);
  }
  EXPECT_EQ(top, kLightmapExrMax);
  test::expectNoValidationMessages();
}

TEST(FinalGather, SameBytesEveryRunAndWithAnyThreadCount) {
  const Scene scene = cornellBox();
  BakeOptions o = gatherBake(96, 16);
  o.lightmap.gather.threads = 1;
  BakeResult a = bakeScene(test::gpu(), scene, o);
  o.lightmap.gather.threads = 3;
  BakeResult b = bakeScene(test::gpu(), scene, o);
  ASSERT_EQ(a.lightmaps.size(), b.lightmaps.size());
  const auto& ta = a.lightmaps[0].levels[0].texels;
  const auto& tb = b.lightmaps[0].levels[0].texels;
  ASSERT_EQ(ta.size(), tb.size());
  EXPECT_EQ(0, std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(glm::vec4)));
  EXPECT_EQ(a.lightmapReport.rays, b.lightmapReport.rays);
  test::expectNoValidationMessages();
}

TEST(FinalGather, DisabledGivesTheSplatOfTheElementSolution) {
  const Scene scene = cornellBox();
  BakeOptions o;
  o.atlas.width = o.atlas.height = 64;
  o.radiosity.hemicubeResolution = 32;
  o.lightmap.gather.enabled = false;
  BakeResult r = bakeScene(test::gpu(), scene, o);
  EXPECT_EQ(r.lightmapReport.method, "splat");
  EXPECT_EQ(r.lightmapReport.rays, 0.0);
  const std::vector<Lightmap> direct = bakeLightmaps(test::gpu(), r.mesh, r.atlas, r.radiosity, o.lightmap);
  ASSERT_EQ(direct.size(), r.lightmaps.size());
  EXPECT_EQ(0, std::memcmp(direct[0].levels[0].texels.data(), r.lightmaps[0].levels[0].texels.data(),
                           direct[0].levels[0].texels.size() * sizeof(glm::vec4)));
  test::expectNoValidationMessages();
}

TEST(FinalGather, NothingEmittingSkipsTheGather) {
  Scene scene = floorWithCube();
  scene.sky = glm::vec3(0.0f);
  BakeOptions o;
  o.atlas.width = o.atlas.height = 64;
  BakeResult r = bakeScene(test::gpu(), scene, o);
  EXPECT_EQ(r.lightmapReport.method, "splat (nothing emits)");
  EXPECT_EQ(r.lightmapReport.rays, 0.0);
  EXPECT_EQ(r.radiosity.report.hemicubes, 0u);
  ASSERT_FALSE(r.radiosity.report.warnings.empty());
  for (const glm::vec4& t : r.lightmaps[0].levels[0].texels) EXPECT_EQ(glm::vec3(t), glm::vec3(0));
  test::expectNoValidationMessages();
}

TEST(BakeInputs, BadOptionsAndEditedMeshesAreErrorsNotMemoryFaults) {
  // Found by a consumer of the library: each read or wrote out of bounds, ran a host out of
  // memory, or baked black without a word.
  const Scene scene = cornellBox();
  const PreparedMesh mesh = prepareMesh(scene);
  // A PreparedMesh edited after prepareMesh (a vertex index out of range): buildAtlas read there.
  PreparedMesh edited = mesh;
  edited.triangles[0].x = 9999;
  AtlasOptions ao;
  ao.width = ao.height = 32;
  EXPECT_NE(test::errorOf([&] { buildAtlas(test::gpu(), edited, ao); }).find("buildAtlas: PreparedMesh triangle 0 has a vertex index out of range"),
            std::string::npos);
  // An explicit element size far under the budget: refused from the count, not after building
  // millions of elements (1e-4 in this 0.55 m box took gigabytes before).
  RadiosityOptions ro;
  ro.maxElementSize = 1e-4f;
  EXPECT_NE(test::errorOf([&] { solveRadiosity(test::gpu(), scene, mesh, ro); }).find("exceed RadiosityOptions::elementBudget"),
            std::string::npos);
  // No indirect rays, or a lattice stride that is not a power of two: refused, not a black lightmap.
  BakeOptions bo;
  bo.atlas.width = bo.atlas.height = 32;
  bo.radiosity.elementTexels = 16;
  bo.radiosity.hemicubeResolution = 16;
  bo.lightmap.gather.indirectRays = 0;
  EXPECT_NE(test::errorOf([&] { bakeScene(test::gpu(), scene, bo); }).find("GatherOptions::indirectRays must be >= 1"),
            std::string::npos);
  bo.lightmap.gather.indirectRays = 8;
  bo.lightmap.gather.interpolationStep = 3;
  EXPECT_NE(test::errorOf([&] { bakeScene(test::gpu(), scene, bo); }).find("GatherOptions::interpolationStep must be a power of two"),
            std::string::npos);
  // Scene values no importer lets through, in a scene built in code: a NaN emission read as no
  // emitter, a NaN light position as no light.
  Scene nanEmission = scene;
  nanEmission.materials.back().emission.x = std::nanf("");
  EXPECT_NE(test::errorOf([&] { solveRadiosity(test::gpu(), nanEmission, mesh, RadiosityOptions{}); }).find("non-finite emission"),
            std::string::npos);
  Scene nanLight = scene;
  nanLight.lights.push_back(Light{});
  nanLight.lights.back().position.y = std::nanf("");
  EXPECT_NE(test::errorOf([&] { solveRadiosity(test::gpu(), nanLight, mesh, RadiosityOptions{}); }).find("light 0 ('') has a non-finite position"),
            std::string::npos);
  // A level whose texel count is not its size: the PNG encoder wrote past its buffer.
  Lightmap lm;
  lm.group = "g";
  lm.levels.push_back({2, 2, std::vector<glm::vec4>(4096, glm::vec4(1.0f))});
  EXPECT_NE(test::errorOf([&] { encodeLightmapPng(lm, 1.0f); }).find("level 0 has 4096 texels for its 2x2"), std::string::npos);
}
