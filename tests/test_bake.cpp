// The whole bake through files: bakeScene -> writeBakeDirectory -> loadBake -> renderPreview,
// compared with the in-memory path and with the vertex-mode render of the same solution.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "radatlas/bake.h"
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
}

TEST(BakeDirectory, ADirectoryWithoutBakeJsonIsRefused) {
  std::string dir = test::tempDir();
  EXPECT_THROW(loadBake(dir), Error);
}

