// Multi-page bakes (density mode, BakeOptions::atlas.texelsPerUnit): separated boxes whose charts
// cannot share one small page fill several; every output says which page a triangle uses, the
// bake directory reads back, and the render matches a one-page bake of the same scene at the same
// density object by object.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "radatlas/bake.h"
#include "radatlas/export.h"
#include "support/test_support.h"

using namespace radatlas;

namespace {

constexpr float kDensity = 20.0f;  // texels per unit: a 1-unit face is 20 x 20 texels
constexpr int kBoxes = 4;

// Four closed unit boxes in a row, 2 units apart, lit by a point lamp above the first (so that
// each box gets a different light: a render that read the wrong page would show it) and a dim sky.
Scene separatedBoxes() {
  Scene s;
  s.source = "test:separated-boxes";
  Material m;
  m.name = "white";
  m.albedo = glm::vec3(0.7f);
  s.materials.push_back(m);
  s.sky = glm::vec3(0.05f);
  for (int b = 0; b < kBoxes; ++b) {
    Object box;
    box.name = "box" + std::to_string(b);
    const glm::vec3 o(3.0f * b, 0.0f, 0.0f);
    for (int i = 0; i < 8; ++i) box.positions.push_back(o + glm::vec3(i & 1 ? 1 : 0, i & 2 ? 1 : 0, i & 4 ? 1 : 0));
    // Outward faces, counter-clockwise seen from outside.
    const int q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (auto& f : q) {
      box.triangles.push_back({uint32_t(f[0]), uint32_t(f[1]), uint32_t(f[2])});
      box.triangles.push_back({uint32_t(f[0]), uint32_t(f[2]), uint32_t(f[3])});
    }
    box.triangleMaterial.assign(box.triangles.size(), 0);
    for (uint32_t t = 0; t < box.triangles.size(); ++t) box.triangleFace.push_back(t / 2);
    s.objects.push_back(box);
  }
  Light lamp;
  lamp.name = "lamp";
  lamp.position = {0.5f, 2.5f, 1.5f};
  lamp.intensity = 4.0f;
  s.lights.push_back(lamp);
  Camera cam;
  cam.eye = {4.5f, 5.0f, 9.0f};
  cam.target = {4.5f, 0.5f, 0.5f};
  cam.up = {0, 1, 0};
  cam.verticalFovDegrees = 50.0f;
  s.camera = cam;
  return s;
}

BakeOptions densityBake(uint32_t maxRes) {
  BakeOptions o;
  o.atlas.width = o.atlas.height = 0;
  o.atlas.texelsPerUnit = kDensity;
  o.atlas.maxResolution = maxRes;
  o.radiosity.elementTexels = 16;
  o.radiosity.hemicubeResolution = 32;
  o.radiosity.bounces = 3;
  o.lightmap.gather.indirectRays = 64;
  return o;
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f);
}

// Mean sRGB byte of the drawn pixels (alpha 255) of each object rendered alone.
std::vector<double> objectMeans(const RenderInput& in, const RenderOptions& ro) {
  std::vector<double> means;
  for (size_t o = 0; o < in.scene.objects.size(); ++o) {
    RenderInput one = in;
    one.scene.objects = {in.scene.objects[o]};
    one.lightmapUVs = {in.lightmapUVs[o]};
    one.lightmapPages = in.lightmapPages.empty() ? std::vector<std::vector<uint32_t>>{}
                                                 : std::vector<std::vector<uint32_t>>{in.lightmapPages[o]};
    const std::vector<uint8_t> px = renderPreview(test::gpu(), one, ro);
    double sum = 0;
    size_t n = 0;
    for (size_t i = 0; i < px.size(); i += 4)
      if (px[i + 3] == 255) sum += (px[i] + px[i + 1] + px[i + 2]) / 3.0, ++n;
    means.push_back(n ? sum / double(n) : 0.0);
  }
  return means;
}

// The PNG bytes of a glTF image (embedded in the GLB's buffer).
std::vector<uint8_t> imageBytes(const tinygltf::Model& m, int texture) {
  const tinygltf::Image& im = m.images[size_t(m.textures[size_t(texture)].source)];
  const tinygltf::BufferView& bv = m.bufferViews[size_t(im.bufferView)];
  const auto& data = m.buffers[size_t(bv.buffer)].data;
  return {data.begin() + long(bv.byteOffset), data.begin() + long(bv.byteOffset + bv.byteLength)};
}

}  // namespace

TEST(BakePages, SeparatedBoxesFillSeveralPagesAndEveryOutputNamesThePage) {
  const Scene scene = separatedBoxes();
  const BakeOptions o = densityBake(64);
  const BakeResult r = bakeScene(test::gpu(), scene, o);
  const uint32_t pages = r.atlas.pages;
  ASSERT_GE(pages, 2u) << r.atlas.report.pageChoice;
  EXPECT_NE(r.atlas.report.pageChoice.find("pages of"), std::string::npos) << r.atlas.report.pageChoice;
  EXPECT_FLOAT_EQ(float(r.atlas.report.texelsPerUnit), kDensity);
  EXPECT_TRUE(r.warnings.empty());
  const size_t groups = r.radiosity.groups.size();  // the lamp's and the sky's
  ASSERT_EQ(groups, 2u);
  ASSERT_EQ(r.lightmaps.size(), pages * groups);
  for (size_t i = 0; i < r.lightmaps.size(); ++i) {
    EXPECT_EQ(r.lightmaps[i].page, i / groups);
    EXPECT_EQ(r.lightmaps[i].group, r.radiosity.groups[i % groups].name);
  }
  auto lightmapOf = [&](uint32_t page, size_t g) -> const Lightmap& { return r.lightmaps[page * groups + g]; };

  // Every kept input triangle's page is its prepared triangle's atlas page.
  ASSERT_EQ(r.lightmapPages.size(), scene.objects.size());
  std::vector<size_t> perPage(pages, 0);
  for (size_t ob = 0; ob < scene.objects.size(); ++ob) {
    ASSERT_EQ(r.lightmapPages[ob].size(), scene.objects[ob].triangles.size());
    for (size_t t = 0; t < scene.objects[ob].triangles.size(); ++t) {
      const int32_t code = r.mesh.sourceToPrepared[ob][t];
      ASSERT_GE(code, 0);
      EXPECT_EQ(r.lightmapPages[ob][t], r.atlas.trianglePage[size_t(code)]);
      ++perPage[r.lightmapPages[ob][t]];
    }
  }
  for (uint32_t p = 0; p < pages; ++p) EXPECT_GT(perPage[p], 0u) << "page " << p << " holds no triangle";

  const std::string dir = test::tempDir() + "/pages";
  writeBakeDirectory(dir, scene, r, o);
  for (size_t g = 0; g < groups; ++g) {
    const std::string stem = groupFileStem(r.radiosity.groups[g].name);
    EXPECT_TRUE(std::filesystem::exists(dir + "/lightmap_" + stem + ".exr"));  // page 0 keeps the one-page names
    for (uint32_t p = 1; p < pages; ++p)
      for (const char* ext : {".exr", ".png"})
        EXPECT_TRUE(std::filesystem::exists(dir + "/lightmap_" + stem + "_p" + std::to_string(p) + ext)) << p << ext;
    EXPECT_FALSE(std::filesystem::exists(dir + "/lightmap_" + stem + "_p" + std::to_string(pages) + ".exr"));
  }

  // bake.json: the pages with their files, and per object the primitives (GLB order) with their page.
  const nlohmann::json j = readJson(dir + "/bake.json");
  EXPECT_EQ(j["atlas"]["pages"], pages);
  EXPECT_EQ(j["atlas"]["pageChoice"], r.atlas.report.pageChoice);
  EXPECT_EQ(j["options"]["texelsPerUnit"], kDensity);
  EXPECT_FALSE(j["options"].contains("res"));
  ASSERT_EQ(j["pages"].size(), pages);
  for (uint32_t p = 0; p < pages; ++p) {
    EXPECT_EQ(j["pages"][p]["index"], p);
    EXPECT_EQ(j["pages"][p]["width"], r.atlas.width);
    ASSERT_EQ(j["pages"][p]["lightmaps"].size(), groups);
    for (size_t g = 0; g < groups; ++g) {
      EXPECT_EQ(j["pages"][p]["lightmaps"][g]["group"], r.radiosity.groups[g].name);
      EXPECT_EQ(j["pages"][p]["lightmaps"][g]["exr"], "lightmap_" + lightmapFileStem(r.radiosity.groups[g].name, p) + ".exr");
    }
  }
  ASSERT_EQ(j["objects"].size(), scene.objects.size());
  std::vector<std::vector<uint32_t>> jsonPages(scene.objects.size());  // GLB triangle order
  for (size_t ob = 0; ob < scene.objects.size(); ++ob) {
    for (const auto& prim : j["objects"][ob]["primitives"])
      jsonPages[ob].insert(jsonPages[ob].end(), prim["triangles"].get<size_t>(), prim["page"].get<uint32_t>());
    const std::vector<uint32_t> order = gltfTriangleOrder(scene.objects[ob], r.lightmapPages[ob]);
    ASSERT_EQ(jsonPages[ob].size(), order.size());
    for (size_t i = 0; i < order.size(); ++i) EXPECT_EQ(jsonPages[ob][i], r.lightmapPages[ob][order[i]]) << ob << " " << i;
  }

  // scene.glb: each primitive's material names its page, its MOZ_lightmap is that page's mix and
  // its extras list that page's group images.
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, dir + "/scene.glb")) << err;
  ASSERT_EQ(m.meshes.size(), scene.objects.size());
  for (size_t ob = 0; ob < m.meshes.size(); ++ob) {
    const auto& prims = j["objects"][ob]["primitives"];
    ASSERT_EQ(m.meshes[ob].primitives.size(), prims.size());
    for (size_t k = 0; k < prims.size(); ++k) {
      const tinygltf::Primitive& prim = m.meshes[ob].primitives[k];
      const tinygltf::Material& mat = m.materials[size_t(prim.material)];
      const uint32_t page = prims[k]["page"].get<uint32_t>();
      EXPECT_EQ(m.accessors[size_t(prim.indices)].count, 3 * prims[k]["triangles"].get<size_t>());
      EXPECT_EQ(uint32_t(mat.extras.Get("radatlas").Get("lightmapPage").GetNumberAsInt()), page);
      const int moz = mat.extensions.at("MOZ_lightmap").Get("index").GetNumberAsInt();
      const Lightmap mix = mixLightmaps({lightmapOf(page, 0), lightmapOf(page, 1)});
      EXPECT_EQ(imageBytes(m, moz), encodeLightmapPng(mix, 1.0f / lightmapMaxValue(mix))) << ob << " " << k;
      const tinygltf::Value& list = mat.extras.Get("radatlas").Get("lightmaps");
      ASSERT_EQ(list.ArrayLen(), groups);
      for (size_t g = 0; g < groups; ++g) {
        const Lightmap& lm = lightmapOf(page, g);
        EXPECT_EQ(list.Get(int(g)).Get("group").Get<std::string>(), lm.group);
        EXPECT_EQ(imageBytes(m, list.Get(int(g)).Get("index").GetNumberAsInt()),
                  encodeLightmapPng(lm, 1.0f / lightmapMaxValue(lm)))
            << ob << " " << k << " " << g;
      }
    }
  }

  // loadBake: every page's lightmap, each triangle's page in the GLB's order, and the same picture
  // as the in-memory bake (up to the EXR's half floats); vertex mode reads the vertex file in the
  // GLB's order (an order mismatch would scramble it).
  const RenderInput fromFiles = loadBake(dir);
  ASSERT_EQ(fromFiles.lightmaps.size(), pages * groups);
  for (const Lightmap& lm : fromFiles.lightmaps) EXPECT_LT(lm.page, pages);
  EXPECT_EQ(fromFiles.lightmapPages, jsonPages);
  const RenderInput inMemory = renderInputFromBake(scene, r);
  RenderOptions ro;
  ro.width = ro.height = 96;
  ro.camera = *scene.camera;
  const std::vector<double> a = objectMeans(fromFiles, ro), b = objectMeans(inMemory, ro);
  for (size_t ob = 0; ob < a.size(); ++ob) EXPECT_NEAR(a[ob], b[ob], 0.5) << "box " << ob;
  ro.mode = RenderOptions::Mode::Vertex;
  EXPECT_EQ(renderPreview(test::gpu(), fromFiles, ro), renderPreview(test::gpu(), inMemory, ro));

  // A broken page description is one error naming bake.json and what is wrong, before any read.
  auto expectRefused = [&](const std::function<void(nlohmann::json&)>& breakIt, const std::string& says) {
    nlohmann::json b = j;
    breakIt(b);
    std::ofstream(dir + "/bake.json") << b.dump(2);
    try {
      loadBake(dir);
      ADD_FAILURE() << "no throw: " << says;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bake.json"), std::string::npos) << e.what();
    }
  };
  expectRefused([](nlohmann::json& b) { b.erase("objects"); }, "no objects");
  expectRefused([&](nlohmann::json& b) { b["objects"][0]["primitives"][0]["page"] = pages; }, "page " + std::to_string(pages));
  expectRefused([](nlohmann::json& b) { b["objects"][1]["primitives"][0]["triangles"] = 1000; }, "more triangles");
  expectRefused([](nlohmann::json& b) { b["pages"][1]["lightmaps"][0]["exr"] = b["pages"][0]["lightmaps"][0]["exr"]; },
                "named for two lightmaps");
  expectRefused([](nlohmann::json& b) { b["pages"][1]["lightmaps"][1]["group"] = b["pages"][1]["lightmaps"][0]["group"]; },
                "listed twice on page 1");
  expectRefused([](nlohmann::json& b) { b["pages"][1]["index"] = 5; }, "pages[1].index must be 1");
  test::expectNoValidationMessages();
}

TEST(BakePages, RenderMatchesAOnePageBakeAtTheSameDensityObjectByObject) {
  const Scene scene = separatedBoxes();
  const BakeResult multi = bakeScene(test::gpu(), scene, densityBake(64));
  const BakeResult single = bakeScene(test::gpu(), scene, densityBake(1024));
  ASSERT_GE(multi.atlas.pages, 2u);
  ASSERT_EQ(single.atlas.pages, 1u);
  EXPECT_EQ(multi.atlas.report.texelsPerUnit, single.atlas.report.texelsPerUnit);
  RenderOptions ro;
  ro.width = ro.height = 96;
  ro.camera = *scene.camera;
  const std::vector<double> m = objectMeans(renderInputFromBake(scene, multi), ro);
  const std::vector<double> s = objectMeans(renderInputFromBake(scene, single), ro);
  // The same texel density: only the texels' positions on their charts differ (the gather's
  // sample points and the packing), a fraction of a grey level on the mean.
  constexpr double kTolerance = 2.0;  // of 255
  for (size_t ob = 0; ob < m.size(); ++ob) {
    EXPECT_GT(s[ob], 5.0) << "box " << ob << " is not lit";
    EXPECT_NEAR(m[ob], s[ob], kTolerance) << "box " << ob;
  }
  // The check can fail: the multi-page bake drawn as if every triangle were on page 0.
  RenderInput wrong = renderInputFromBake(scene, multi);
  wrong.lightmapPages.clear();
  const std::vector<double> w = objectMeans(wrong, ro);
  double worst = 0;
  for (size_t ob = 0; ob < w.size(); ++ob) worst = std::max(worst, std::abs(w[ob] - s[ob]));
  EXPECT_GT(worst, 4 * kTolerance);
  std::printf("box means, multi-page vs one page vs page 0 only:");
  for (size_t ob = 0; ob < m.size(); ++ob) std::printf(" %.2f/%.2f/%.2f", m[ob], s[ob], w[ob]);
  std::printf("\n");
  test::expectNoValidationMessages();
}

TEST(BakePages, MorePagesThanMaxPagesLowerTheDensityWithAWarning) {
  const Scene scene = separatedBoxes();
  BakeOptions o = densityBake(64);
  o.maxPages = 1;
  const BakeResult r = bakeScene(test::gpu(), scene, o);
  EXPECT_EQ(r.atlas.pages, 1u);
  EXPECT_LT(r.atlas.report.texelsPerUnit, kDensity);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("BakeOptions::maxPages 1"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("BakeOptions::atlas.texelsPerUnit 20"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.atlas.report.pageChoice.find("BakeOptions::maxPages"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(bakeJson(scene, r, o));  // reports record it
  ASSERT_TRUE(j.contains("warnings"));
  EXPECT_EQ(j["warnings"], nlohmann::json(r.warnings));
}

TEST(BakePages, BadModesAreInputErrors) {
  const Scene scene = separatedBoxes();
  BakeOptions o = densityBake(64);
  o.atlas.texelsPerUnit = 0;
  EXPECT_THROW(bakeScene(test::gpu(), scene, o), Error);
  o = densityBake(64);
  o.atlas.width = 64;  // height 0: neither mode
  EXPECT_THROW(bakeScene(test::gpu(), scene, o), Error);
  o = densityBake(64);
  o.maxPages = 0;
  EXPECT_THROW(bakeScene(test::gpu(), scene, o), Error);
}

TEST(BakePages, PageSuffixesCannotCollideWithGroupNames) {
  const std::string dir = test::tempDir() + "/names";
  EXPECT_EQ(lightmapFileStem("default", 0), "default");
  EXPECT_EQ(lightmapFileStem("a b", 3), "a_b_p3");
  // "a" on page 1 is lightmap_a_p1: a group named "a_p1" takes the same file.
  EXPECT_THROW(checkBakeDirectory(dir, {"a", "a_p1"}, 2), Error);
  EXPECT_THROW(checkBakeDirectory(dir, {"a_p1", "a"}, 0), Error);  // pages not known yet: refused
  EXPECT_NO_THROW(checkBakeDirectory(dir, {"a", "a_p1"}, 1));      // one page: no suffix
  EXPECT_NO_THROW(checkBakeDirectory(dir, {"a", "a_p2"}, 2));      // pages 0 and 1 only
  EXPECT_NO_THROW(checkBakeDirectory(dir, {"a", "a_p0", "a_p01"}, 0));  // never a page's suffix
  try {
    checkBakeDirectory(dir, {"a", "a_p1"}, 2);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lightmap_a_p1.exr"), std::string::npos) << e.what();
  }
}
