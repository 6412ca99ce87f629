// Import tests: exact counts, transforms and materials on the fixtures in tests/data/io
// (written by tests/data/io/make_fixtures.py) and on binary files written here.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include "radatlas/io.h"
#include "support/test_support.h"

using namespace radatlas;
using test::errorOf;
using test::quadPly;

namespace {

std::string data(const std::string& name) { return std::string(RADATLAS_TEST_DATA) + "/io/" + name; }

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

Scene fromString(const std::string& name, const std::string& text, ImportOptions o = {}) {
  o.readExternalFiles = false;
  return importSceneFromMemory(name, text.data(), text.size(), o);
}

double area(const Object& o, size_t t) {
  const glm::uvec3 T = o.triangles[t];
  return 0.5 * glm::length(glm::cross(glm::dvec3(o.positions[T.y] - o.positions[T.x]),
                                      glm::dvec3(o.positions[T.z] - o.positions[T.x])));
}

double totalArea(const Object& o) {
  double a = 0;
  for (size_t t = 0; t < o.triangles.size(); ++t) a += area(o, t);
  return a;
}

const Object& objectNamed(const Scene& s, const std::string& n) {
  for (const Object& o : s.objects)
    if (o.name == n) return o;
  throw std::runtime_error("no object " + n);
}

bool near(glm::vec3 a, glm::vec3 b, float eps = 1e-5f) { return glm::length(a - b) <= eps; }

void expectConsistent(const Scene& s) {
  for (const Object& o : s.objects) {
    ASSERT_EQ(o.triangleMaterial.size(), o.triangles.size());
    ASSERT_EQ(o.triangleFace.size(), o.triangles.size());
    if (!o.cornerNormals.empty()) {
      ASSERT_EQ(o.cornerNormals.size(), 3 * o.triangles.size());
    }
    if (!o.cornerUVs.empty()) {
      ASSERT_EQ(o.cornerUVs.size(), 3 * o.triangles.size());
    }
    for (uint32_t m : o.triangleMaterial) ASSERT_LT(m, s.materials.size());
    for (const glm::uvec3& t : o.triangles)
      for (int k = 0; k < 3; ++k) ASSERT_LT(t[k], o.positions.size());
  }
}

}  // namespace

TEST(IoTriangulate, ConcaveCombHasExactAreaAndOrientation) {
  // A comb: each tooth is concave; the ear clipper must never cut across a slot.
  std::vector<glm::vec3> p = {{0, 0, 0}, {6, 0, 0}, {6, 3, 0}, {5, 3, 0}, {5, 1, 0}, {4, 1, 0},
                              {4, 3, 0}, {3, 3, 0}, {3, 1, 0}, {2, 1, 0}, {2, 3, 0}, {1, 3, 0},
                              {1, 1, 0}, {0, 1, 0}};
  std::vector<uint32_t> idx = triangulatePolygon(p);
  ASSERT_EQ(idx.size(), 3 * (p.size() - 2));
  double sum = 0;
  for (size_t t = 0; t < idx.size(); t += 3) {
    glm::vec3 n = glm::cross(p[idx[t + 1]] - p[idx[t]], p[idx[t + 2]] - p[idx[t]]);
    EXPECT_GE(n.z, 0.0f) << "triangle " << t / 3 << " is flipped";
    sum += 0.5 * n.z;
  }
  // 6x3 minus two 1x2 slots, minus the 1x2 notch at the top-left.
  EXPECT_NEAR(sum, 18.0 - 4.0 - 2.0, 1e-9);
  // A fan from corner 0 would cover the slots: the absolute areas would not add up.
}

TEST(IoTriangulate, DegenerateInputsKeepNMinus2Triangles) {
  // Collinear points, a repeated point, all points equal, and a polygon that doubles back.
  std::vector<std::vector<glm::vec3>> cases = {
      {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}},
      {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
      {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}},
      {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}},
  };
  for (const auto& c : cases) {
    std::vector<uint32_t> idx = triangulatePolygon(c);
    ASSERT_EQ(idx.size(), 3 * (c.size() - 2));
    for (uint32_t i : idx) ASSERT_LT(i, c.size());
  }
  // The square with a doubled corner: the real area is still covered once.
  std::vector<glm::vec3> sq = {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<uint32_t> idx = triangulatePolygon(sq);
  double a = 0;
  for (size_t t = 0; t < idx.size(); t += 3)
    a += 0.5 * glm::length(glm::cross(sq[idx[t + 1]] - sq[idx[t]], sq[idx[t + 2]] - sq[idx[t]]));
  EXPECT_NEAR(a, 1.0, 1e-6);
  EXPECT_TRUE(triangulatePolygon({{0, 0, 0}, {1, 0, 0}}).empty());
}

TEST(IoTriangulate, LargeStarIsTriangulatedQuickly) {
  // 2000-point star (every other point reflex): exact area, no time blow-up.
  std::vector<glm::vec3> p;
  const int n = 2000;
  double expect = 0;
  for (int i = 0; i < n; ++i) {
    double a = 2 * M_PI * i / n, r = i % 2 ? 0.5 : 1.0;
    p.emplace_back(float(r * std::cos(a)), float(r * std::sin(a)), 0.0f);
  }
  for (int i = 0; i < n; ++i) {
    const glm::vec3 &a = p[i], &b = p[(i + 1) % n];
    expect += 0.5 * (double(a.x) * b.y - double(b.x) * a.y);
  }
  std::vector<uint32_t> idx = triangulatePolygon(p);
  ASSERT_EQ(idx.size(), size_t(3 * (n - 2)));
  double sum = 0;
  for (size_t t = 0; t < idx.size(); t += 3) {
    glm::dvec3 e = glm::cross(glm::dvec3(p[idx[t + 1]] - p[idx[t]]), glm::dvec3(p[idx[t + 2]] - p[idx[t]]));
    EXPECT_GE(e.z, -1e-9);
    sum += 0.5 * std::fabs(e.z);
  }
  EXPECT_NEAR(sum, expect, 1e-4);
}

TEST(IoObj, CubeWithMaterialsObjectsAndTexture) {
  Scene s = importScene(data("cube.obj"));
  expectConsistent(s);
  ASSERT_EQ(s.objects.size(), 2u);
  const Object& box = objectNamed(s, "box");
  const Object& lid = objectNamed(s, "lid");
  EXPECT_EQ(box.triangles.size(), 8u);  // 4 quads, one of them joined by a line continuation
  EXPECT_EQ(lid.triangles.size(), 4u);
  EXPECT_EQ(box.positions.size(), 8u);
  EXPECT_EQ(lid.positions.size(), 8u);  // the -8/-4/-1/-5 face: vertices 1 5 8 4
  EXPECT_NEAR(totalArea(box) + totalArea(lid), 6.0, 1e-6);
  for (size_t t = 0; t < box.triangles.size(); ++t) EXPECT_EQ(box.triangleFace[t], t / 2);
  ASSERT_EQ(box.cornerUVs.size(), 24u);
  ASSERT_EQ(box.cornerNormals.size(), 24u);
  EXPECT_TRUE(near(box.cornerNormals[0], {0, 0, -1}));
  // Materials from cube.mtl.
  ASSERT_EQ(s.materials.size(), 2u);
  const Material& red = s.materials[box.triangleMaterial[0]];
  const Material& lamp = s.materials[lid.triangleMaterial[0]];
  EXPECT_EQ(red.name, "red");
  EXPECT_TRUE(near(red.albedo, {0.8f, 0.1f, 0.1f}));
  EXPECT_FLOAT_EQ(red.opacity, 0.5f);
  ASSERT_GE(red.albedoTexture, 0);
  const Texture& tex = s.textures[red.albedoTexture];
  EXPECT_EQ(std::filesystem::path(tex.uri).filename(), "checker.png");
  EXPECT_EQ(tex.mimeType, "image/png");
  EXPECT_EQ(std::string(tex.encoded.begin(), tex.encoded.end()), slurp(data("checker.png")));
  EXPECT_EQ(lamp.name, "lamp");
  EXPECT_TRUE(near(lamp.albedo, glm::vec3(0.5f)));
  EXPECT_TRUE(near(lamp.emission, {10, 9, 8}));
  EXPECT_FLOAT_EQ(lamp.opacity, 0.75f);  // Tr 0.25
  EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
  // The lid face -8/-4/-1/-5 is x = 0 after resolving negative indices.
  for (size_t k = 0; k < 6; ++k) EXPECT_EQ(lid.positions[lid.triangles[k / 3][k % 3]].x, 0.0f);

  ImportOptions noTex;
  noTex.loadTextures = false;
  Scene s2 = importScene(data("cube.obj"), noTex);
  ASSERT_EQ(s2.textures.size(), 1u);
  EXPECT_TRUE(s2.textures[0].encoded.empty());
  EXPECT_FALSE(s2.textures[0].uri.empty());
}

TEST(IoObj, ConcavePolygonAndGroups) {
  Scene s = importScene(data("concave.obj"));
  expectConsistent(s);
  ASSERT_EQ(s.objects.size(), 2u);  // no `o`: one object per `g`
  const Object& comb = objectNamed(s, "comb");
  EXPECT_EQ(comb.triangles.size(), 14u);  // 16 corners
  for (uint32_t f : comb.triangleFace) EXPECT_EQ(f, 0u);
  // Area of the comb in its own plane: 6x3 minus slots (2x 1x2) minus the triangular notch (0.75).
  EXPECT_NEAR(totalArea(comb), 18.0 - 4.0 - 0.75, 1e-4);
  // Consistent orientation: every triangle faces the polygon's normal (1,1,1)/sqrt3 or its opposite.
  glm::vec3 ref(0);
  for (size_t t = 0; t < comb.triangles.size(); ++t) {
    glm::uvec3 T = comb.triangles[t];
    glm::vec3 n = glm::cross(comb.positions[T.y] - comb.positions[T.x], comb.positions[T.z] - comb.positions[T.x]);
    if (glm::length(n) < 1e-6f) continue;  // the zero-area triangle of the collinear corner
    n = glm::normalize(n);
    if (ref == glm::vec3(0)) ref = n;
    EXPECT_GT(glm::dot(n, ref), 0.999f);
  }
  EXPECT_NEAR(std::fabs(ref.x), 1 / std::sqrt(3.0f), 1e-4f);
  const Object& other = objectNamed(s, "other");
  EXPECT_EQ(other.triangles.size(), 1u);
  EXPECT_EQ(other.cornerNormals.size(), 3u);
  EXPECT_TRUE(other.cornerUVs.empty());
  // No MTL: one default material.
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "default");
}

TEST(IoObj, FormsEdgeCasesAndErrors) {
  // No final newline, CR-only line ends, tabs, '+' signs, exponents, w coordinates, v/vt corners.
  Scene s = fromString("a.obj", "v 0 0 0 1\rv +1e0 0 0\rv\t0 1.\t0\rvt 0 0\rvt 1 0\rvt 0 1\rf 1/1 2/2 3/3");
  ASSERT_EQ(s.triangleCount(), 1u);
  EXPECT_EQ(s.objects[0].cornerUVs.size(), 3u);
  EXPECT_EQ(s.objects[0].name, "a");
  // Mixed corners (some with vt, some without) drop the UVs with a warning.
  s = fromString("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf 1 3 2\n");
  EXPECT_TRUE(s.objects[0].cornerUVs.empty());
  EXPECT_FALSE(s.warnings.empty());
  // A very long face line (10k corners) is one polygon of n-2 triangles.
  std::string longLine = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf";
  for (int i = 0; i < 2500; ++i) longLine += " 1 2 3 4";
  s = fromString("long.obj", longLine);
  EXPECT_EQ(s.triangleCount(), 9998u);
  // Errors name the file and the line.
  EXPECT_EQ(errorOf([] { fromString("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"); }),
            "bad.obj: line 4: vertex index 4 out of range (3 vertices)");
  EXPECT_EQ(errorOf([] { fromString("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n"); }),
            "bad.obj: line 4: vertex index 0 out of range (3 vertices)");
  EXPECT_EQ(errorOf([] { fromString("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 2 3\n"); }),
            "bad.obj: line 4: vertex index -4 out of range (3 vertices)");
  EXPECT_EQ(errorOf([] { fromString("bad.obj", "v 0 nan 0\n"); }),
            "bad.obj: line 1: bad or non-finite vertex coordinate 'nan'");
  EXPECT_EQ(errorOf([] { fromString("bad.obj", "v 0 1e39 0\n"); }),
            "bad.obj: line 1: bad or non-finite vertex coordinate '1e39'");
  EXPECT_EQ(errorOf([] { fromString("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/x 2 3\n"); }),
            "bad.obj: line 4: bad face corner '1/x'");
  EXPECT_EQ(errorOf([] { fromString("lines.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n"); }),
            "lines.obj: no triangles (skipped 1 line elements (l))");
  EXPECT_EQ(errorOf([] { fromString("empty.obj", ""); }), "empty.obj: empty file");
  const std::string utf16("\xFE\xFF\0v\0 \0001", 8);
  EXPECT_EQ(errorOf([&] { fromString("u.obj", utf16); }), "u.obj: UTF-16 text is not supported (convert to UTF-8)");
  // A missing material is a warning and the default material.
  s = fromString("mm.obj", "usemtl nothere\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.objects[0].triangleMaterial[0], 0u);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("nothere"), std::string::npos);
}

TEST(IoObj, CommentsEndStatementLines) {
  Scene s = fromString("c.obj", "v 0 0 0 # origin\nv 1 0 0\t#x\nv 0 1 0\nf 1 2 3 #c\n  # indented\n");
  EXPECT_EQ(s.triangleCount(), 1u);
  EXPECT_TRUE(s.warnings.empty());
  // '#' inside a word is part of it: material names keep theirs, in the MTL and the OBJ alike.
  const std::string dir = test::tempDir();
  writeBytes(dir + "/m.mtl", "newmtl red#2 # the red one\nKd 1 0 0 # pure\n");
  writeBytes(dir + "/m.obj", "mtllib m.mtl # library\nusemtl red#2 # comment\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  s = importScene(dir + "/m.obj");
  EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
  const Material& m = s.materials[s.objects[0].triangleMaterial[0]];
  EXPECT_EQ(m.name, "red#2");
  EXPECT_EQ(m.albedo, glm::vec3(1, 0, 0));
}

TEST(IoObj, MapScaleAndOffsetPlaceTheTexture) {
  // map_Kd -s 2 4 1 -o 0.5 0.25 0: the texture reads u * 2 + 0.5, v * 4 + 0.25. The corner UVs were
  // stored as written, so the preview and the exported files showed the map unscaled.
  const std::string dir = test::tempDir();
  writeBytes(dir + "/t.png", slurp(data("checker.png")));
  writeBytes(dir + "/m.mtl", "newmtl tiled\nmap_Kd -s 2 4 1 -o 0.5 0.25 0 t.png\nnewmtl plain\nKd 1 1 1\n"
                             "newmtl one\nmap_Kd -s 3 t.png\n");
  writeBytes(dir + "/m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                             "usemtl tiled\nf 1/1 2/2 3/3\nusemtl plain\nf 1/1 2/2 3/3\nusemtl one\nf 1/1 2/2 3/3\n");
  const Scene s = importScene(dir + "/m.obj");
  EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
  ASSERT_EQ(s.objects.size(), 1u);
  const auto& uv = s.objects[0].cornerUVs;
  ASSERT_EQ(uv.size(), 9u);
  // In the file's upward v, then turned to Object::cornerUVs' downward v (1 - v): render and the
  // glTF export showed OBJ textures upside down before.
  const glm::vec2 want[9] = {{0.5f, 0.25f}, {2.5f, 0.25f}, {0.5f, 4.25f},  // -s 2 4 -o 0.5 0.25
                             {0, 0},        {1, 0},        {0, 1},         // no map
                             {0, 0},        {3, 0},        {0, 3}};        // -s 3: v scaled as u
  for (int k = 0; k < 9; ++k) EXPECT_EQ(uv[k], glm::vec2(want[k].x, 1.0f - want[k].y)) << k;
}

TEST(IoOff, QuadCommentsAndVariants) {
  Scene s = importScene(data("quad.off"));
  expectConsistent(s);
  ASSERT_EQ(s.objects.size(), 1u);
  const Object& o = s.objects[0];
  EXPECT_EQ(o.positions.size(), 5u);
  ASSERT_EQ(o.triangles.size(), 3u);
  EXPECT_EQ(o.triangleFace, (std::vector<uint32_t>{0, 0, 1}));
  EXPECT_NEAR(area(o, 0) + area(o, 1), 1.0, 1e-6);
  EXPECT_TRUE(o.cornerNormals.empty());
  Scene st = importScene(data("quad_st.off"));
  ASSERT_EQ(st.objects[0].cornerUVs.size(), 3u);
  ASSERT_EQ(st.objects[0].cornerNormals.size(), 3u);
  EXPECT_EQ(st.objects[0].cornerUVs[1], glm::vec2(1, 0));
  EXPECT_EQ(st.objects[0].cornerNormals[2], glm::vec3(0, 0, 1));
  EXPECT_EQ(errorOf([] { fromString("big.off", "OFF\n1000000000000 6 0\n0 0 0\n"); }),
            "big.off: header declares 1000000000000 vertices but the file has 28 bytes");
  EXPECT_EQ(errorOf([] { fromString("i.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"); }),
            "i.off: line 6: vertex index 3 out of range (3 vertices)");
  EXPECT_EQ(errorOf([] { fromString("t.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"); }),
            "t.off: file ends after 2 of 3 vertices");
  // Counts on the keyword line.
  EXPECT_EQ(fromString("k.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2").triangleCount(), 1u);
}

TEST(IoOff, LinesPastTheCountsAreAWarning) {
  const std::string quad = "OFF 4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n";
  Scene s = fromString("f.off", quad + "3 0 2 3\n");
  EXPECT_EQ(s.triangleCount(), 1u);
  EXPECT_EQ(s.warnings, std::vector<std::string>{"f.off: 1 line after the declared vertices and faces ignored"});
  // Blank lines, spaces and comments at the end are not data.
  EXPECT_TRUE(fromString("e.off", quad + "\n  \n# end\n\t\n").warnings.empty());
}

namespace {

// The ascii cube PLY's data written in a binary flavour, with mixed scalar types.
std::string binaryCubePly(bool big) {
  std::string h = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 8\nproperty double x\nproperty float y\nproperty int16 z\n"
                  "property uchar red\nproperty float texture_u\nproperty float texture_v\n"
                  "element face 6\nproperty list uint16 uint32 vertex_index\nproperty uchar flags\nend_header\n";
  auto put = [&](const void* p, size_t n) {
    std::string b(static_cast<const char*>(p), n);
    if (big == (std::endian::native == std::endian::little)) std::reverse(b.begin(), b.end());
    h += b;
  };
  const int cv[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (auto& v : cv) {
    double x = v[0];
    float y = float(v[1]), u = float(v[0]), t = float(v[1]);
    int16_t z = int16_t(v[2]);
    uint8_t r = 7;
    put(&x, 8), put(&y, 4), put(&z, 2), put(&r, 1), put(&u, 4), put(&t, 4);
  }
  const uint32_t f[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 4, 7, 3}, {1, 2, 6, 5}};
  for (auto& q : f) {
    uint16_t n = 4;
    put(&n, 2);
    for (uint32_t i : q) put(&i, 4);
    uint8_t flags = 0;
    put(&flags, 1);
  }
  return h;
}

}  // namespace

TEST(IoPly, AsciiAndBinaryGiveTheSameCube) {
  Scene a = importScene(data("cube_ascii.ply"));
  expectConsistent(a);
  ASSERT_EQ(a.triangleCount(), 12u);
  EXPECT_EQ(a.objects[0].positions.size(), 8u);
  EXPECT_EQ(a.objects[0].cornerNormals.size(), 36u);
  EXPECT_EQ(a.objects[0].cornerUVs.size(), 36u);
  EXPECT_NEAR(totalArea(a.objects[0]), 6.0, 1e-6);
  for (bool big : {false, true}) {
    const std::string dir = test::tempDir();
    const std::string path = dir + (big ? "/be.PLY" : "/le.ply");
    writeBytes(path, binaryCubePly(big));
    Scene b = importScene(path);
    expectConsistent(b);
    ASSERT_EQ(b.triangleCount(), 12u);
    EXPECT_EQ(b.objects[0].positions, a.objects[0].positions);
    EXPECT_EQ(b.objects[0].triangles, a.objects[0].triangles);
    EXPECT_EQ(b.objects[0].cornerUVs, a.objects[0].cornerUVs);
    EXPECT_TRUE(b.objects[0].cornerNormals.empty());
    // Truncated binary data is an error naming the element.
    std::string cut = binaryCubePly(big);
    cut.resize(cut.size() - 5);
    EXPECT_EQ(errorOf([&] { fromString("cut.ply", cut); }), "cut.ply: file ends inside face element (truncated)");
  }
  // The committed big-endian fixture (double/float/short coordinates, uint indices).
  Scene c = importScene(data("cube_binary.ply"));
  EXPECT_EQ(c.objects[0].positions, a.objects[0].positions);
  EXPECT_EQ(c.objects[0].triangles, a.objects[0].triangles);
  EXPECT_EQ(errorOf([] { fromString("h.ply", "ply\nformat ascii 1.0\nelement vertex 99999999\nproperty float x\nend_header\n1\n"); }),
            "h.ply: header declares 99999999 vertex elements but the file has only 2 bytes of data");
  EXPECT_EQ(errorOf([] {
              fromString("r.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                  "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                  "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n");
            }),
            "r.ply: face 0: vertex index 5 out of range (3 vertices)");
}

namespace {


}  // namespace

TEST(IoPly, DataPastTheLastElementIsAWarning) {
  Scene s = fromString("a.ply", quadPly(false, 1));
  EXPECT_EQ(s.triangleCount(), 1u);
  EXPECT_EQ(s.warnings, std::vector<std::string>{"a.ply: 1 line after the last declared element ignored"});
  s = fromString("b.ply", quadPly(true, 1));
  EXPECT_EQ(s.triangleCount(), 1u);
  EXPECT_EQ(s.warnings, std::vector<std::string>{"b.ply: 13 bytes after the last declared element ignored"});
  s = fromString("j.ply", quadPly(true, 2) + "junkjunk");
  EXPECT_EQ(s.triangleCount(), 2u);
  EXPECT_EQ(s.warnings, std::vector<std::string>{"j.ply: 8 bytes after the last declared element ignored"});
  // Blank lines and spaces after ascii data are not data.
  EXPECT_TRUE(fromString("e.ply", quadPly(false, 2) + "\n  \r\n\t\n").warnings.empty());
  EXPECT_TRUE(fromString("ok.ply", quadPly(true, 2)).warnings.empty());
}

TEST(IoPly, AsciiErrorsNameTheLine) {
  std::string bad = quadPly(false, 2);
  bad.replace(bad.find("1 0 0\n"), 5, "1 abc 0");
  EXPECT_EQ(errorOf([&] { fromString("v.ply", bad); }), "v.ply: line 11: bad number 'abc' in vertex element");
  bad = quadPly(false, 2);
  bad.replace(bad.rfind("3 0 2 3"), 7, "3 0 2\r\n\r\n-3");
  EXPECT_EQ(errorOf([&] { fromString("n.ply", bad); }), "n.ply: line 17: face 1: vertex index -3 out of range");
}

TEST(IoStl, AsciiAndBinaryIncludingSolidHeader) {
  Scene a = importScene(data("tetra.stl"));
  expectConsistent(a);
  ASSERT_EQ(a.objects.size(), 2u);
  EXPECT_EQ(a.objects[0].name, "tetra");
  EXPECT_EQ(a.objects[0].triangles.size(), 4u);
  EXPECT_EQ(a.objects[1].triangles.size(), 2u);  // a 4-vertex loop
  EXPECT_NEAR(totalArea(a.objects[1]), 1.0, 1e-6);
  EXPECT_TRUE(a.objects[0].cornerNormals.empty());
  // The committed binary fixture starts with "solid" and is recognised by its size.
  Scene tb = importScene(data("tetra_binary.stl"));
  ASSERT_EQ(tb.triangleCount(), 4u);
  std::vector<glm::vec3> ca, cb;
  for (size_t t = 0; t < 4; ++t)
    for (int k = 0; k < 3; ++k) {
      ca.push_back(a.objects[0].positions[a.objects[0].triangles[t][k]]);
      cb.push_back(tb.objects[0].positions[tb.objects[0].triangles[t][k]]);
    }
  EXPECT_EQ(ca, cb);
  for (bool solidHeader : {false, true}) {
    std::string b(80, ' ');
    if (solidHeader) std::memcpy(b.data(), "solid but binary", 16);
    uint32_t n = 2;
    b.append(reinterpret_cast<const char*>(&n), 4);
    const float tris[2][12] = {{0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 0}};
    for (auto& t : tris) {
      b.append(reinterpret_cast<const char*>(t), 48);
      b.append(2, '\0');
    }
    const std::string path = test::tempDir() + "/bin.stl";
    writeBytes(path, b);
    Scene s = importScene(path);
    expectConsistent(s);
    ASSERT_EQ(s.triangleCount(), 2u);
    EXPECT_EQ(s.objects[0].positions.size(), 6u);
    EXPECT_EQ(s.objects[0].positions[4], glm::vec3(1, 1, 0));
    EXPECT_NEAR(totalArea(s.objects[0]), 1.0, 1e-6);
    b.resize(b.size() - 10);
    std::string e = errorOf([&] { fromString("cut.stl", b); });
    if (solidHeader)
      EXPECT_NE(e.find("cut.stl: "), std::string::npos) << e;
    else
      EXPECT_EQ(e, "cut.stl: binary STL declares 2 triangles (184 bytes) but the file has 174 bytes");
  }
}

namespace {

void checkGltfScene(const Scene& s, bool textures) {
  expectConsistent(s);
  // Two instances of mesh "thing" (quad 2 + strip 2 triangles; lines skipped).
  ASSERT_EQ(s.objects.size(), 2u);
  const Object& spun = objectNamed(s, "spun");
  const Object& mir = objectNamed(s, "mirrored");
  ASSERT_EQ(spun.triangles.size(), 4u);
  ASSERT_EQ(mir.triangles.size(), 4u);
  // world = T(10,0,0) S(2) R_y(90): local (1,0,0) -> (10,0,-2); local (0,1,0) -> (10,2,0).
  EXPECT_TRUE(near(spun.positions[1], {10, 0, -2}));
  EXPECT_TRUE(near(spun.positions[3], {10, 2, 0}));
  // Mirrored instance: x negated then scaled: local (1,0,0) -> (8,0,0).
  EXPECT_TRUE(near(mir.positions[1], {8, 0, 0}));
  // Normals by the inverse transpose, unit length: local +Z -> +X after R_y(90).
  ASSERT_EQ(spun.cornerNormals.size(), 12u);
  EXPECT_TRUE(near(spun.cornerNormals[0], {1, 0, 0}));
  // The strip primitive has no NORMAL: its corners get the face normal, local +Z -> +X too.
  EXPECT_TRUE(near(spun.cornerNormals[6], {1, 0, 0}));
  // The mirror flips winding so the geometric normal still agrees with the shading normal.
  for (const Object* o : {&spun, &mir}) {
    for (size_t t = 0; t < 2; ++t) {
      glm::uvec3 T = o->triangles[t];
      glm::vec3 g = glm::cross(o->positions[T.y] - o->positions[T.x], o->positions[T.z] - o->positions[T.x]);
      EXPECT_GT(glm::dot(g, o->cornerNormals[3 * t]), 0.0f) << o->name;
    }
  }
  EXPECT_NEAR(totalArea(spun), 4 * 2.0, 1e-5);  // 2 unit quads scaled by 2
  ASSERT_EQ(spun.cornerUVs.size(), 12u);
  EXPECT_EQ(spun.cornerUVs[1], glm::vec2(1, 0));
  // Materials.
  ASSERT_EQ(s.materials.size(), 2u);
  const Material& painted = s.materials[spun.triangleMaterial[0]];
  EXPECT_EQ(painted.name, "painted");
  EXPECT_TRUE(near(painted.albedo, {0.5f, 0.6f, 0.7f}));
  EXPECT_FLOAT_EQ(painted.opacity, 1.0f);  // its alpha 0.8 under the default alphaMode OPAQUE is ignored
  const Material& glow = s.materials[spun.triangleMaterial[2]];
  EXPECT_TRUE(near(glow.emission, {4, 2, 1}));
  ASSERT_GE(painted.albedoTexture, 0);
  const Texture& t = s.textures[painted.albedoTexture];
  EXPECT_EQ(t.mimeType, "image/png");
  if (textures) EXPECT_EQ(std::string(t.encoded.begin(), t.encoded.end()), slurp(data("checker.png")));
  else EXPECT_TRUE(t.encoded.empty());
  // Light and camera with node transforms.
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].type, Light::Type::Point);
  EXPECT_EQ(s.lights[0].name, "bulb");
  EXPECT_TRUE(near(s.lights[0].position, {10, 6, 0}));
  EXPECT_FLOAT_EQ(s.lights[0].intensity, 50.0f);
  EXPECT_TRUE(near(s.lights[0].color, {1, 0.9f, 0.8f}));
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_TRUE(near(s.camera->eye, {10, 0, 10}));
  EXPECT_NEAR(s.camera->verticalFovDegrees, 0.8 * 180 / M_PI, 1e-3);
  // The skipped line primitives are reported, not silent.
  bool reported = false;
  for (const std::string& w : s.warnings) reported |= w.find("2 line primitives") != std::string::npos;
  EXPECT_TRUE(reported);
}

}  // namespace

TEST(IoGltf, GltfAndGlbHierarchyPrimitivesMaterialsLights) {
  checkGltfScene(importScene(data("scene.gltf")), true);
  checkGltfScene(importScene(data("scene.glb")), true);
  ImportOptions o;
  o.loadTextures = false;
  checkGltfScene(importScene(data("scene.glb"), o), false);
  // From memory without external files: the data URIs are enough.
  std::string g = slurp(data("scene.gltf"));
  checkGltfScene(fromString("x.gltf", g), true);
  EXPECT_NE(errorOf([] { fromString("bad.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": 3}"); }).find("bad.gltf: "),
            std::string::npos);
}

namespace {

// One triangle as a glTF; `asset` and `extra` are spliced into the top-level object.
std::string triangleGltf(const std::string& version, const std::string& extra = "") {
  return R"({"asset":{"version":")" + version + R"("},)" + extra +
         R"("buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],)"
         R"("bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}]})";
}

}  // namespace

TEST(IoGltf, VersionAndRequiredExtensions) {
  EXPECT_EQ(fromString("t.gltf", triangleGltf("2.0")).triangleCount(), 1u);
  EXPECT_EQ(fromString("t.gltf", triangleGltf("2.1")).triangleCount(), 1u);
  EXPECT_EQ(errorOf([] { fromString("v1.gltf", triangleGltf("1.0")); }),
            "v1.gltf: glTF version '1.0' is not supported (only 2.x)");
  // Required extensions the importer reads are accepted; any other refuses the file.
  const std::string known = R"("extensionsRequired":["KHR_materials_emissive_strength","KHR_mesh_quantization"],)";
  EXPECT_EQ(fromString("k.gltf", triangleGltf("2.0", known)).triangleCount(), 1u);
  const std::string draco = R"("extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"],)";
  EXPECT_EQ(errorOf([&] { fromString("d.gltf", triangleGltf("2.0", draco)); }),
            "d.gltf: requires glTF extension 'KHR_draco_mesh_compression', which is not supported (supported: "
            "KHR_lights_punctual, KHR_materials_emissive_strength, KHR_mesh_quantization, KHR_texture_transform, EXT_mesh_gpu_instancing, KHR_materials_transmission)");
  // Draco listed as used only, with no uncompressed positions: refused rather than read as zeros.
  const std::string dracoOnly =
      R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_draco_mesh_compression"],)"
      R"("buffers":[{"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="}],"bufferViews":[{"buffer":0,"byteLength":4}],)"
      R"("accessors":[{"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"extensions":{"KHR_draco_mesh_compression":)"
      R"({"bufferView":0,"attributes":{"POSITION":0}}}}]}],"nodes":[{"mesh":0}]})";
  EXPECT_EQ(errorOf([&] { fromString("dd.gltf", dracoOnly); }),
            "dd.gltf: mesh 0 primitive 0 is Draco-compressed (KHR_draco_mesh_compression) without uncompressed data, "
            "which is not supported; decompress the file first (e.g. gltf-transform copy)");
  // Only required ones refuse: a used, optional extension is ignored as before.
  const std::string used = R"("extensionsUsed":["KHR_materials_clearcoat"],)";
  EXPECT_EQ(fromString("u.gltf", triangleGltf("2.0", used)).triangleCount(), 1u);
}

TEST(IoGltf, MissingTexturesAreSaidOnce) {
  // A texture index past the file's textures: ignored without a word before.
  const std::string badTex =
      R"("materials":[{"name":"m","pbrMetallicRoughness":{"baseColorTexture":{"index":3}}}],)";
  std::string g = triangleGltf("2.0", badTex);
  const std::string attrs = R"("attributes":{"POSITION":0})";
  g.replace(g.find(attrs), attrs.size(), attrs + R"(,"material":0)");
  const Scene s = fromString("t.gltf", g);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0], "t.gltf: material 'm' baseColorTexture refers to texture 3 of 0; ignored");
  EXPECT_LT(s.materials[0].albedoTexture, 0);
  // An image file that is not there: one warning of ours, not tinygltf's as well.
  const std::string img = R"("images":[{"uri":"nope.png"}],"textures":[{"source":0}],)";
  const Scene t = fromString("i.gltf", triangleGltf("2.0", img));
  ASSERT_EQ(t.warnings.size(), 1u) << t.warnings[0];
  EXPECT_EQ(t.warnings[0], "i.gltf: image 0 ('nope.png') could not be read");
}

TEST(IoGltf, JsonNamedGlbIsSaidToBeJson) {
  EXPECT_EQ(errorOf([] { fromString("j.glb", triangleGltf("2.0")); }),
            "j.glb: not a GLB file (no 'glTF' magic); it starts with '{', so it may be a JSON glTF (name it .gltf)");
  EXPECT_EQ(errorOf([] { fromString("x.glb", std::string(40, 'x')); }), "x.glb: not a GLB file (no 'glTF' magic)");
}


TEST(IoGltf, TextureCoordinatesAreTheOnesTheTextureReads) {
  // One triangle drawn three times: material 0's base colour texture has KHR_texture_transform
  // (scale 2 x 3, rotation pi/2, offset 0.5 x 0.25), material 1's reads texCoord 1, material 2
  // none. Corner UVs were TEXCOORD_0 as stored for all three.
  const std::string g =
      R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_texture_transform"],"extensionsRequired":["KHR_texture_transform"],)"
      R"("buffers":[{"byteLength":84,"uri":"data:application/octet-stream;base64,)"
      R"(AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAIA/AAAAAAAAAAAAAIA/AAAAPwAAAD8AAEA/AAAAPwAAAD8AAEA/"}],)"
      R"("bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":24},{"buffer":0,"byteOffset":60,"byteLength":24}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
      R"({"bufferView":1,"componentType":5126,"count":3,"type":"VEC2"},{"bufferView":2,"componentType":5126,"count":3,"type":"VEC2"}],)"
      R"("images":[{"uri":"data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP43+AAAARBAcAM0e2RAAAAAElFTkSuQmCC"}],)"
      R"("textures":[{"source":0}],)"
      R"("materials":[{"name":"moved","pbrMetallicRoughness":{"baseColorTexture":{"index":0,"extensions":{"KHR_texture_transform":)"
      R"({"scale":[2,3],"rotation":1.5707963267948966,"offset":[0.5,0.25]}}}}},)"
      R"({"name":"second","pbrMetallicRoughness":{"baseColorTexture":{"index":0,"texCoord":1}}},{"name":"plain"}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1,"TEXCOORD_1":2},"material":0},)"
      R"({"attributes":{"POSITION":0,"TEXCOORD_0":1,"TEXCOORD_1":2},"material":1},)"
      R"({"attributes":{"POSITION":0,"TEXCOORD_0":1,"TEXCOORD_1":2},"material":2}]}],"nodes":[{"mesh":0}]})";
  const Scene s = fromString("tt.gltf", g);
  ASSERT_EQ(s.objects.size(), 1u);
  const auto& uv = s.objects[0].cornerUVs;
  ASSERT_EQ(uv.size(), 9u);
  // (u, v) -> (2u, 3v), turned: (cos x + sin y, cos y - sin x) = (3v, -2u), then + (0.5, 0.25).
  const glm::vec2 want[9] = {{0.5f, 0.25f}, {0.5f, -1.75f}, {3.5f, 0.25f},   // TEXCOORD_0 (0,0) (1,0) (0,1)
                             {0.5f, 0.5f},  {0.75f, 0.5f},  {0.5f, 0.75f},   // TEXCOORD_1 as stored
                             {0.0f, 0.0f},  {1.0f, 0.0f},   {0.0f, 1.0f}};   // TEXCOORD_0 as stored
  for (int k = 0; k < 9; ++k) {
    EXPECT_NEAR(uv[k].x, want[k].x, 1e-6f) << k;
    EXPECT_NEAR(uv[k].y, want[k].y, 1e-6f) << k;
  }
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
}

TEST(IoGltf, GpuInstancesAreEachAnObject) {
  // EXT_mesh_gpu_instancing: one triangle, three instances (at 0; at x = 10 scaled by 2; at y = 10
  // turned by 90 degrees about z), under a node moved by z = 5. Only the node's own mesh was read.
  const std::string g =
      R"({"asset":{"version":"2.0"},"extensionsUsed":["EXT_mesh_gpu_instancing"],)"
      R"("buffers":[{"byteLength":156,"uri":"data:application/octet-stream;base64,)"
      R"(AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAAAAAAAgQQAAAAAAAAAAAAAAAAAAIEEAAAAAAAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAPMENT/zBDU/AACAPwAAgD8AAIA/AAAAQAAAAEAAAABAAACAPwAAgD8AAIA/"}],)"
      R"("bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":36},)"
      R"({"buffer":0,"byteOffset":72,"byteLength":48},{"buffer":0,"byteOffset":120,"byteLength":36}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
      R"({"bufferView":1,"componentType":5126,"count":3,"type":"VEC3"},{"bufferView":2,"componentType":5126,"count":3,"type":"VEC4"},)"
      R"({"bufferView":3,"componentType":5126,"count":3,"type":"VEC3"}],)"
      R"("meshes":[{"name":"leaf","primitives":[{"attributes":{"POSITION":0}}]}],)"
      R"("nodes":[{"mesh":0,"translation":[0,0,5],"extensions":{"EXT_mesh_gpu_instancing":)"
      R"({"attributes":{"TRANSLATION":1,"ROTATION":2,"SCALE":3}}}}]})";
  const Scene s = fromString("inst.gltf", g);
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.triangleCount(), 3u);
  EXPECT_EQ(s.objects[1].name, "leaf#1");
  const glm::vec3 want[3][3] = {{{0, 0, 5}, {1, 0, 5}, {0, 1, 5}},
                                {{10, 0, 5}, {12, 0, 5}, {10, 2, 5}},
                                {{0, 10, 5}, {0, 11, 5}, {-1, 10, 5}}};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 p = s.objects[size_t(i)].positions[s.objects[size_t(i)].triangles[0][k]];
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], want[i][k][c], 1e-5f) << i << " " << k;
    }
  // Attributes of different counts name the node.
  std::string bad = g;
  const std::string scale = R"({"bufferView":3,"componentType":5126,"count":3,)";
  bad.replace(bad.find(scale), scale.size(), R"({"bufferView":3,"componentType":5126,"count":2,)");
  EXPECT_EQ(errorOf([&] { fromString("bad.gltf", bad); }),
            "bad.gltf: node 0 EXT_mesh_gpu_instancing: its attributes have different counts");
}

TEST(IoGltf, SparseAccessorsAndAccessorsWithoutBufferView) {
  // Mesh 0: a quad whose fourth position (9, 9, 9) in its bufferView is replaced by a sparse value
  // (1, 1, 0). Mesh 1: a triangle whose positions have no bufferView (zeros) and two sparse values.
  // Both were refused ("sparse accessors are not supported").
  const std::string g =
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":104,"uri":"data:application/octet-stream;base64,)"
      R"(AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAQQQAAEEEAABBBAAABAAIAAgABAAMAAwAAAAAAgD8AAIA/AAAAAAEAAgAAAIA/AAAAAAAAAAAAAAAAAACAPwAAAAA="}],)"
      R"("bufferViews":[{"buffer":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12},)"
      R"({"buffer":0,"byteOffset":60,"byteLength":1},{"buffer":0,"byteOffset":64,"byteLength":12},)"
      R"({"buffer":0,"byteOffset":76,"byteLength":4},{"buffer":0,"byteOffset":80,"byteLength":24}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0],)"
      R"("sparse":{"count":1,"indices":{"bufferView":2,"componentType":5121},"values":{"bufferView":3}}},)"
      R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"},)"
      R"({"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0],)"
      R"("sparse":{"count":2,"indices":{"bufferView":4,"componentType":5123},"values":{"bufferView":5}}}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]},{"primitives":[{"attributes":{"POSITION":2}}]}],)"
      R"("nodes":[{"mesh":0},{"mesh":1}]})";
  const Scene s = fromString("sparse.gltf", g);
  ASSERT_EQ(s.objects.size(), 2u);
  ASSERT_EQ(s.objects[0].positions.size(), 4u);
  EXPECT_EQ(s.objects[0].positions[2], glm::vec3(0, 1, 0));
  EXPECT_EQ(s.objects[0].positions[3], glm::vec3(1, 1, 0));  // the sparse value, not the view's (9, 9, 9)
  ASSERT_EQ(s.objects[1].positions.size(), 3u);
  EXPECT_EQ(s.objects[1].positions[0], glm::vec3(0, 0, 0));
  EXPECT_EQ(s.objects[1].positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(s.objects[1].positions[2], glm::vec3(0, 1, 0));
  EXPECT_EQ(s.triangleCount(), 3u);
  // A sparse index past the accessor's elements names the accessor.
  std::string bad = g;
  bad.replace(bad.find(R"("count":4)"), 9, R"("count":3)");
  EXPECT_EQ(errorOf([&] { fromString("bad.gltf", bad); }),
            "bad.gltf: POSITION accessor 0 sparse index 3 out of range (3 elements)");
}
TEST(IoDetect, ByExtensionAndContent) {
  auto det = [](const std::string& name, const std::string& bytes) {
    return detectSceneFormat(name, bytes.data(), bytes.size());
  };
  EXPECT_EQ(det("A.OBJ", ""), SceneFormat::Obj);
  EXPECT_EQ(det("noext", "# hi\nv 0 0 0\nv 1 0 0\n"), SceneFormat::Obj);
  EXPECT_EQ(det("x.dat", "ply\nformat ascii 1.0\n"), SceneFormat::Ply);
  EXPECT_EQ(det("x.obj", "ply\nformat ascii 1.0\n"), SceneFormat::Ply);  // magic beats a wrong extension
  EXPECT_EQ(det("x", "# c\nCOFF\n"), SceneFormat::Off);
  EXPECT_EQ(det("x", "solid a\n"), SceneFormat::Stl);
  EXPECT_EQ(det("x", "glTF\x02\0\0\0"), SceneFormat::Glb);
  EXPECT_EQ(det("x", " {\"asset\": {}}"), SceneFormat::Gltf);
  EXPECT_EQ(det("x.3ds", "MM"), SceneFormat::Unknown);
  EXPECT_EQ(errorOf([] { fromString("empty.3ds", ""); }),
            "empty.3ds: unsupported format '.3ds' (supported: obj, ply, off, stl, gltf, glb)");
  EXPECT_EQ(errorOf([] { importScene("/nonexistent/x.obj"); }), "/nonexistent/x.obj: no such file");
  // Content sniffing imports a file without a useful extension.
  std::string off = slurp(data("quad.off"));
  EXPECT_EQ(fromString("mesh.txt", off).triangleCount(), 3u);
}

TEST(IoPerf, MillionTriangleObjImportsQuickly) {
  // 1000x500 grid of quads = 1M triangles, ~27 MB of text (smaller under ASan, which only
  // checks memory safety here).
#if defined(__SANITIZE_ADDRESS__)
  const int nx = 200, ny = 100;
#else
  const int nx = 1000, ny = 500;
#endif
  std::string s;
  s.reserve(40u << 20);
  char buf[96];
  for (int y = 0; y <= ny; ++y)
    for (int x = 0; x <= nx; ++x) s.append(buf, size_t(std::snprintf(buf, sizeof buf, "v %.6f %.6f 0.5\n", x * 0.001, y * 0.002)));
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      int a = y * (nx + 1) + x + 1;
      s.append(buf, size_t(std::snprintf(buf, sizeof buf, "f %d %d %d %d\n", a, a + 1, a + nx + 2, a + nx + 1)));
    }
  auto t0 = std::chrono::steady_clock::now();
  Scene sc = fromString("grid.obj", s);
  double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(sc.triangleCount(), size_t(2 * nx * ny));
  std::printf("[ perf ] %zu-triangle OBJ (%.1f MB): %.2f s\n", sc.triangleCount(), s.size() / 1e6, sec);
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
  EXPECT_LT(sec, 6.0);  // a couple of seconds on one free core; generous for a loaded machine
#endif
}
