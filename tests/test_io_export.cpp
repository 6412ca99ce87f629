// Export tests: OBJ and glTF/GLB written, re-imported with our importer (same triangles,
// positions and UV sets), TEXCOORD_1 / MOZ_lightmap read back with tinygltf, and the files
// checked by the Khronos glTF-Validator when it is installed (tools/gltf, npm ci).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "radatlas/export.h"
#include "radatlas/io.h"
#include "support/test_support.h"

using namespace radatlas;
namespace fs = std::filesystem;

namespace {

std::string data(const std::string& name) { return std::string(RADATLAS_TEST_DATA) + "/io/" + name; }

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// The textured two-object cube, with distinct lightmap UVs per corner.
struct Fixture {
  Scene scene = importScene(data("cube.obj"));
  std::vector<std::vector<glm::vec2>> lightmap;
  ExportOptions options;
  Fixture() {
    for (size_t o = 0; o < scene.objects.size(); ++o) {
      std::vector<glm::vec2> uv;
      for (size_t c = 0; c < 3 * scene.objects[o].triangles.size(); ++c)
        uv.emplace_back(0.01f + 0.37f * float(o) + 0.013f * float(c), 0.9f - 0.011f * float(c));
      lightmap.push_back(uv);
    }
    options.lightmapUVs = &lightmap;
    const std::string png = slurp(data("checker.png"));
    ExportLightmap lm;
    lm.group = "default";
    lm.png.assign(png.begin(), png.end());
    lm.uri = "lightmap_default.png";
    lm.intensity = 1.5f;
    options.lightmaps.push_back(lm);
  }
};

// Corner positions in triangle order, per object: the invariant exports must keep.
std::vector<glm::vec3> corners(const Object& o) {
  std::vector<glm::vec3> c;
  for (const glm::uvec3& t : o.triangles)
    for (int k = 0; k < 3; ++k) c.push_back(o.positions[t[k]]);
  return c;
}

const Object& objectNamed(const Scene& s, const std::string& n) {
  for (const Object& o : s.objects)
    if (o.name == n) return o;
  throw std::runtime_error("no object " + n);
}

void validate(const std::string& file) {
  const std::string root = std::string(RADATLAS_TEST_DATA) + "/../..";
  const bool present = fs::exists(root + "/tools/gltf/node_modules/gltf-validator/package.json") &&
                       std::system("node --version >/dev/null 2>&1") == 0;
  if (!present) {
    if (std::getenv("CI") || std::getenv("RADATLAS_REQUIRE_GLTF_VALIDATOR"))
      FAIL() << "glTF-Validator required but not installed (tools/install-deps.sh --with-node)";
    std::printf("[ note ] glTF-Validator not installed (tools/install-deps.sh --with-node): %s not validated\n",
                file.c_str());
    return;
  }
  const std::string out = test::tempDir() + "/validator.txt";
  const std::string cmd = "node '" + root + "/tools/validate-gltf.js' '" + file + "' > '" + out + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  const std::string report = slurp(out);
  std::printf("[ validator ] %s", report.c_str());
  EXPECT_EQ(rc, 0) << report;
  EXPECT_NE(report.find(": 0 errors, 0 warnings"), std::string::npos) << report;
}

}  // namespace

TEST(IoExport, ObjRoundTripWithLightmapUVs) {
  Fixture f;
  const std::string dir = test::tempDir();
  writeObj(dir + "/out.obj", f.scene, f.options);
  ASSERT_TRUE(fs::exists(dir + "/out.mtl"));
  Scene back = importScene(dir + "/out.obj");
  ASSERT_EQ(back.triangleCount(), f.scene.triangleCount());
  ASSERT_EQ(back.objects.size(), f.scene.objects.size());
  for (size_t o = 0; o < f.scene.objects.size(); ++o) {
    const Object& a = f.scene.objects[o];
    const Object& b = objectNamed(back, a.name);
    EXPECT_EQ(corners(b), corners(a));  // 9 significant digits: exact for floats
    EXPECT_EQ(b.cornerUVs, f.lightmap[o]);
    ASSERT_FALSE(a.cornerNormals.empty());
    EXPECT_EQ(b.cornerNormals, a.cornerNormals);  // the file's vn, written back
    // Materials survive through the MTL.
    for (size_t t = 0; t < a.triangles.size(); ++t) {
      const Material& ma = f.scene.materials[a.triangleMaterial[t]];
      const Material& mb = back.materials[b.triangleMaterial[t]];
      EXPECT_EQ(mb.name, ma.name);
      EXPECT_EQ(mb.albedo, ma.albedo);
      EXPECT_EQ(mb.emission, ma.emission);
      ASSERT_EQ(mb.albedoTexture >= 0, ma.albedoTexture >= 0);  // map_Kd, relative to the MTL
      if (ma.albedoTexture >= 0) {
        EXPECT_EQ(back.textures[mb.albedoTexture].encoded, f.scene.textures[ma.albedoTexture].encoded);
      }
    }
  }
  // Without lightmap UVs the material UVs are written.
  writeObj(dir + "/plain.obj", f.scene, ExportOptions{});
  Scene plain = importScene(dir + "/plain.obj");
  EXPECT_EQ(objectNamed(plain, "box").cornerUVs, objectNamed(f.scene, "box").cornerUVs);
  EXPECT_EQ(objectNamed(plain, "box").cornerNormals, objectNamed(f.scene, "box").cornerNormals);
  // Shared normals are written once: the cube's 6 face normals, not one per corner.
  const std::string text = slurp(dir + "/plain.obj");
  size_t vn = 0;
  for (size_t at = text.find("\nvn "); at != std::string::npos; at = text.find("\nvn ", at + 1)) ++vn;
  EXPECT_LE(vn, 12u) << text.substr(0, 400);
}

namespace {

void checkGltf(const Fixture& f, const std::string& path) {
  SCOPED_TRACE(path);
  // Our importer: geometry, material UVs, normals, materials.
  Scene back = importScene(path);
  ASSERT_EQ(back.triangleCount(), f.scene.triangleCount());
  for (const Object& a : f.scene.objects) {
    const Object& b = objectNamed(back, a.name);
    // Triangles are grouped by material on export; the cube's objects each use one material,
    // so the order is unchanged.
    EXPECT_EQ(corners(b), corners(a));
    EXPECT_EQ(b.cornerUVs, a.cornerUVs);
    ASSERT_EQ(b.cornerNormals.size(), a.cornerNormals.size());
    for (size_t c = 0; c < a.cornerNormals.size(); ++c) EXPECT_LT(glm::length(b.cornerNormals[c] - a.cornerNormals[c]), 1e-6f);
    const Material& ma = f.scene.materials[a.triangleMaterial[0]];
    const Material& mb = back.materials[b.triangleMaterial[0]];
    EXPECT_EQ(mb.name, ma.name);
    EXPECT_LT(glm::length(mb.emission - ma.emission), 1e-5f);
    EXPECT_LT(glm::length(mb.albedo - ma.albedo), 1e-6f);
    EXPECT_EQ(mb.albedoTexture >= 0, ma.albedoTexture >= 0);
  }
  // tinygltf for what our importer does not read: TEXCOORD_1 and MOZ_lightmap.
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                           void*) { return true; },
                        nullptr);
  tinygltf::Model m;
  std::string err, warn;
  const bool glb = path.size() > 4 && path.substr(path.size() - 4) == ".glb";
  ASSERT_TRUE(glb ? loader.LoadBinaryFromFile(&m, &err, &warn, path) : loader.LoadASCIIFromFile(&m, &err, &warn, path)) << err;
  ASSERT_EQ(m.extensionsUsed, std::vector<std::string>({"KHR_materials_emissive_strength", "MOZ_lightmap"}));
  EXPECT_TRUE(m.extensionsRequired.empty());
  for (const tinygltf::Material& mat : m.materials) {
    auto it = mat.extensions.find("MOZ_lightmap");
    ASSERT_NE(it, mat.extensions.end()) << mat.name;
    const int tex = it->second.Get("index").GetNumberAsInt();
    ASSERT_GE(tex, 0);
    EXPECT_EQ(it->second.Get("texCoord").GetNumberAsInt(), 1);
    EXPECT_DOUBLE_EQ(it->second.Get("intensity").GetNumberAsDouble(), 1.5);
    // The one group is listed in the extras too (what a viewer mixing groups reads).
    const tinygltf::Value& groups = mat.extras.Get("radatlas").Get("lightmaps");
    ASSERT_EQ(groups.ArrayLen(), 1u);
    EXPECT_EQ(groups.Get(0).Get("group").Get<std::string>(), "default");
    EXPECT_EQ(groups.Get(0).Get("index").GetNumberAsInt(), tex);
    const tinygltf::Image& im = m.images[m.textures[tex].source];
    EXPECT_TRUE(im.mimeType == "image/png" || im.uri == "lightmap_default.png") << im.uri;
    EXPECT_DOUBLE_EQ(mat.pbrMetallicRoughness.metallicFactor, 0.0);
    EXPECT_DOUBLE_EQ(mat.pbrMetallicRoughness.roughnessFactor, 1.0);
  }
  for (size_t o = 0; o < m.nodes.size(); ++o) {
    const tinygltf::Mesh& mesh = m.meshes[m.nodes[o].mesh];
    const Object& a = objectNamed(f.scene, m.nodes[o].name);
    const size_t oi = size_t(&a - f.scene.objects.data());
    std::vector<glm::vec2> uv1;
    for (const tinygltf::Primitive& p : mesh.primitives) {
      const tinygltf::Accessor& acc = m.accessors[p.attributes.at("TEXCOORD_1")];
      const tinygltf::BufferView& bv = m.bufferViews[acc.bufferView];
      const float* d = reinterpret_cast<const float*>(m.buffers[bv.buffer].data.data() + bv.byteOffset + acc.byteOffset);
      for (size_t i = 0; i < acc.count; ++i) uv1.emplace_back(d[2 * i], d[2 * i + 1]);
      const tinygltf::Accessor& pos = m.accessors[p.attributes.at("POSITION")];
      EXPECT_EQ(pos.minValues.size(), 3u);
      EXPECT_EQ(pos.maxValues.size(), 3u);
    }
    EXPECT_EQ(uv1, f.lightmap[oi]);
  }
  validate(path);
}

}  // namespace

TEST(IoExport, ObjectsWithoutMaterialUvsGetTexcoord0) {
  // The cube without its material UVs: TEXCOORD_1 alone broke glTF's rule that TEXCOORD_n start at
  // 0 (a glTF-Validator error); writeGltf gives such an object the lightmap UVs as TEXCOORD_0 too.
  Fixture f;
  for (Object& o : f.scene.objects) o.cornerUVs.clear();
  f.options.lightmaps.clear();
  const std::string dir = test::tempDir();
  for (const std::string name : {"/plain.gltf", "/plain.glb"}) {
    writeGltf(dir + name, f.scene, f.options);
    const Scene back = importScene(dir + name);
    ASSERT_EQ(back.objects.size(), f.scene.objects.size());
    for (const Object& a : f.scene.objects) {
      const Object& b = objectNamed(back, a.name);
      const size_t oi = size_t(&a - f.scene.objects.data());
      EXPECT_EQ(b.cornerUVs, f.lightmap[oi]) << name;  // read back as TEXCOORD_0
    }
    validate(dir + name);
  }
}

TEST(IoExport, ObjUvTextIsPreciseWhenReadAsDouble) {
  // Readers that parse vt into double (atlas-metrics does) must see the float within ~1e-9: a UV
  // on a texel corner (a degenerate triangle's point chart) must not move into a texel. The
  // shortest text that round-trips as a float ("0.12304688" for 252/2048) is 5e-9 off.
  Scene s;
  Object o;
  o.name = "uv";
  o.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const float corners[] = {252.0f / 2048, 1023.0f / 2048, 0.1f, 1.0f / 3.0f, 2047.0f / 2048, 0.7f};
  std::vector<glm::vec2> uv;
  for (size_t k = 0; k < std::size(corners); k += 2) uv.push_back({corners[k], corners[k + 1]});
  for (size_t t = 0; t < uv.size() / 3; ++t) o.triangles.push_back({0, 1, 2});
  o.triangleMaterial.assign(o.triangles.size(), 0);
  o.triangleFace.assign(o.triangles.size(), 0);
  s.objects.push_back(o);
  s.materials.push_back(Material{});
  std::vector<std::vector<glm::vec2>> lm{uv};
  ExportOptions eo;
  eo.lightmapUVs = &lm;
  const std::string path = test::tempDir() + "/uvtext.obj";
  writeObj(path, s, eo);
  std::istringstream in(slurp(path));
  std::string line;
  size_t k = 0;
  while (std::getline(in, line)) {
    if (line.rfind("vt ", 0) != 0) continue;
    std::istringstream l(line.substr(3));
    double u, v;
    l >> u >> v;
    ASSERT_LT(k + 1, std::size(corners));
    EXPECT_NEAR(u, double(corners[k]), 1e-9 * std::max(1.0, std::abs(double(corners[k])))) << line;
    // vt holds OBJ's upward v: 1 - v, exact in double.
    EXPECT_EQ(v, 1.0 - double(corners[k + 1])) << line;
    k += 2;
  }
  EXPECT_EQ(k, std::size(corners));
}

TEST(IoExport, GltfAndGlbRoundTripWithMozLightmap) {
  Fixture f;
  const std::string dir = test::tempDir();
  writeGltf(dir + "/scene.glb", f.scene, f.options);
  checkGltf(f, dir + "/scene.glb");
  EXPECT_FALSE(fs::exists(dir + "/lightmap_default.png"));  // GLB embeds everything
  writeGltf(dir + "/scene.gltf", f.scene, f.options);
  EXPECT_TRUE(fs::exists(dir + "/scene.bin"));
  EXPECT_EQ(slurp(dir + "/lightmap_default.png"), slurp(data("checker.png")));
  checkGltf(f, dir + "/scene.gltf");
  ExportOptions embedded = f.options;
  embedded.gltfEmbedBuffers = true;
  embedded.lightmaps[0].uri.clear();
  writeGltf(dir + "/inline.gltf", f.scene, embedded);
  EXPECT_FALSE(fs::exists(dir + "/inline.bin"));
  checkGltf(f, dir + "/inline.gltf");
  // Same input, same bytes.
  writeGltf(dir + "/again.glb", f.scene, f.options);
  EXPECT_EQ(slurp(dir + "/again.glb"), slurp(dir + "/scene.glb"));
}

TEST(IoExport, ImportedGltfExportsAgain) {
  // Instanced, transformed glTF fixture without lightmaps: plain export, validator clean.
  Scene s = importScene(data("scene.glb"));
  const std::string dir = test::tempDir();
  writeGltf(dir + "/re.glb", s, ExportOptions{});
  Scene back = importScene(dir + "/re.glb");
  ASSERT_EQ(back.triangleCount(), s.triangleCount());
  for (const Object& a : s.objects) {
    // Triangles come back grouped by material; compare as sorted corner lists.
    auto ca = corners(a), cb = corners(objectNamed(back, a.name));
    auto less = [](const glm::vec3& x, const glm::vec3& y) {
      return std::tie(x.x, x.y, x.z) < std::tie(y.x, y.y, y.z);
    };
    std::sort(ca.begin(), ca.end(), less);
    std::sort(cb.begin(), cb.end(), less);
    EXPECT_EQ(ca, cb);
  }
  validate(dir + "/re.glb");
}

TEST(IoExport, FailuresLeaveNoFile) {
  Fixture f;
  const std::string dir = test::tempDir();
  std::vector<std::vector<glm::vec2>> wrong = f.lightmap;
  wrong[0].pop_back();
  ExportOptions bad = f.options;
  bad.lightmapUVs = &wrong;
  EXPECT_THROW(writeGltf(dir + "/bad.glb", f.scene, bad), Error);
  EXPECT_THROW(writeObj(dir + "/bad.obj", f.scene, bad), Error);
  EXPECT_THROW(writeGltf(dir + "/nodir/x.glb", f.scene, f.options), Error);
  EXPECT_THROW(writeGltf(dir + "/x.fbx", f.scene, f.options), Error);
  ExportOptions noUV = f.options;
  noUV.lightmapUVs = nullptr;
  EXPECT_THROW(writeGltf(dir + "/x.glb", f.scene, noUV), Error);  // lightmaps need lightmap UVs
  // A NaN position (a scene edited in code) was written: "nan" in the OBJ, an invalid glTF accessor.
  Scene nan = f.scene;
  nan.objects[0].positions[1].y = std::nanf("");
  EXPECT_EQ(test::errorOf([&] { writeGltf(dir + "/nan.glb", nan, f.options); }),
            dir + "/nan.glb: object '" + nan.objects[0].name + "' vertex 1 has a non-finite position");
  EXPECT_THROW(writeObj(dir + "/nan.obj", nan, f.options), Error);
  EXPECT_TRUE(fs::is_empty(dir)) << "a failed export left files behind";
}

TEST(IoExport, MultiPageLightmapsPerPrimitive) {
  // Two pages, two groups and a mix on page 0 only: a primitive per (material, page); each page's
  // materials show that page's mix (else its first image) through MOZ_lightmap and list its groups
  // in extras.radatlas; TEXCOORD_1 follows gltfTriangleOrder.
  Fixture f;
  std::vector<std::vector<uint32_t>> pages;
  for (const Object& o : f.scene.objects) {
    pages.emplace_back();
    for (size_t t = 0; t < o.triangles.size(); ++t) pages.back().push_back(uint32_t(t % 3 == 1));
  }
  ExportOptions eo = f.options;
  eo.lightmapPages = &pages;
  const ExportLightmap base = eo.lightmaps[0];
  eo.lightmaps.clear();
  // Intensity 10 * page + group (+ 5 for the mix) tells the entries apart.
  for (uint32_t page : {1u, 0u})
    for (const char* group : {"default", "lamp"}) {
      ExportLightmap l = base;
      l.group = group;
      l.page = page;
      l.uri = "lm_" + std::string(group) + std::to_string(page) + ".png";
      l.intensity = 10.0f * page + (group == std::string("lamp") ? 1.0f : 0.0f);
      eo.lightmaps.push_back(l);
    }
  ExportLightmap mix = base;
  mix.mix = true;
  mix.group.clear();
  mix.uri = "lm_mix0.png";
  mix.intensity = 5.0f;
  eo.lightmaps.push_back(mix);
  const std::string dir = test::tempDir();
  writeGltf(dir + "/pages.glb", f.scene, eo);

  tinygltf::TinyGLTF loader;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                           void*) { return true; },
                        nullptr);
  tinygltf::Model m;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, dir + "/pages.glb")) << err;
  ASSERT_EQ(m.images.size(), 5u + f.scene.textures.size());  // 5 lightmaps + the cube's textures
  for (size_t n = 0; n < m.nodes.size(); ++n) {
    const Object& a = objectNamed(f.scene, m.nodes[n].name);
    const size_t oi = size_t(&a - f.scene.objects.data());
    const std::vector<uint32_t> order = gltfTriangleOrder(a, pages[oi]);
    std::vector<glm::vec2> expected, uv1;
    for (uint32_t t : order)
      for (int k = 0; k < 3; ++k) expected.push_back(f.lightmap[oi][3 * t + k]);
    size_t at = 0;
    for (const tinygltf::Primitive& p : m.meshes[m.nodes[n].mesh].primitives) {
      const tinygltf::Accessor& acc = m.accessors[p.attributes.at("TEXCOORD_1")];
      const tinygltf::BufferView& bv = m.bufferViews[acc.bufferView];
      const float* d = reinterpret_cast<const float*>(m.buffers[bv.buffer].data.data() + bv.byteOffset + acc.byteOffset);
      for (size_t i = 0; i < acc.count; ++i) uv1.emplace_back(d[2 * i], d[2 * i + 1]);
      // Every triangle of a primitive is on one page, the page its material names.
      const uint32_t page = pages[oi][order[at / 3]];
      for (size_t i = 0; i < acc.count; i += 3) EXPECT_EQ(pages[oi][order[(at + i) / 3]], page);
      at += acc.count;
      const tinygltf::Material& mat = m.materials[p.material];
      const tinygltf::Value& ex = mat.extras.Get("radatlas");
      EXPECT_EQ(ex.Get("lightmapPage").GetNumberAsInt(), int(page));
      const double moz = mat.extensions.at("MOZ_lightmap").Get("intensity").GetNumberAsDouble();
      EXPECT_DOUBLE_EQ(moz, page == 0 ? 5.0 : 10.0);  // page 0: the mix; page 1: its first image
      const tinygltf::Value& list = ex.Get("lightmaps");
      ASSERT_EQ(list.ArrayLen(), 2u);
      EXPECT_EQ(list.Get(0).Get("group").Get<std::string>(), "default");
      EXPECT_EQ(list.Get(1).Get("group").Get<std::string>(), "lamp");
      EXPECT_DOUBLE_EQ(list.Get(1).Get("intensity").GetNumberAsDouble(), 10.0 * page + 1.0);
    }
    EXPECT_EQ(uv1, expected);
  }
  validate(dir + "/pages.glb");
  EXPECT_EQ(importScene(dir + "/pages.glb").triangleCount(), f.scene.triangleCount());

  // A page without images, or pages of the wrong size, are refused with one line.
  std::vector<std::vector<uint32_t>> bad = pages;
  bad[0][0] = 2;
  eo.lightmapPages = &bad;
  EXPECT_THROW(writeGltf(dir + "/bad.glb", f.scene, eo), Error);
  bad = pages;
  bad[0].pop_back();
  EXPECT_THROW(writeGltf(dir + "/bad.glb", f.scene, eo), Error);
  EXPECT_FALSE(fs::exists(dir + "/bad.glb"));
}

TEST(IoExport, EmissionTextureWithoutEmissionColourStaysDark) {
  // An emissive texture on a material whose emission colour is 0 (glTF emissiveTexture with the
  // default emissiveFactor, MTL map_Ke without Ke) emits nothing in the bake; the export wrote
  // emissiveFactor [1, 1, 1] for it, so scene.glb glowed where the lightmap is dark and, read
  // again, had one more light source. A material that emits keeps its factor and texture.
  Fixture f;
  ASSERT_EQ(f.scene.materials.size(), 2u);
  Material& dark = f.scene.materials[0];
  Material& lamp = f.scene.materials[1];
  ASSERT_GE(dark.albedoTexture, 0);
  ASSERT_EQ(dark.emission, glm::vec3(0.0f));
  ASSERT_GT(lamp.emission.x, 1.0f);
  dark.emissionTexture = lamp.emissionTexture = dark.albedoTexture;
  const std::string dir = test::tempDir();
  writeGltf(dir + "/e.glb", f.scene, f.options);
  const Scene back = importScene(dir + "/e.glb");
  std::set<std::string> emitting;  // names: a material may be written once per UV variant and page
  for (const Material& m : back.materials) {
    if (m.name == dark.name) {
      EXPECT_EQ(m.emission, glm::vec3(0.0f));
      EXPECT_EQ(m.emissionTexture, -1);
    }
    if (m.name == lamp.name) {
      EXPECT_LT(glm::length(m.emission - lamp.emission), 1e-4f);
      EXPECT_GE(m.emissionTexture, 0);
    }
    if (m.emission.x > 0 || m.emission.y > 0 || m.emission.z > 0) emitting.insert(m.name);
  }
  EXPECT_EQ(emitting, std::set<std::string>{lamp.name});
  validate(dir + "/e.glb");
}
