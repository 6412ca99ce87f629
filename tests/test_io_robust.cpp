// Robustness: every fixture truncated at many offsets and with seeded random byte changes
// imports either successfully or with a radatlas::Error, never anything else (this also runs
// under the asan preset, which turns memory errors into failures).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "radatlas/io.h"
#include "support/test_support.h"

using namespace radatlas;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

struct Outcome {
  size_t ok = 0, errors = 0;
};

// Imports one damaged copy; anything but success or Error fails the test with the case named.
void tryImport(const std::string& name, const std::string& bytes, const std::string& what, Outcome& out) {
  ImportOptions o;
  o.readExternalFiles = false;
  try {
    Scene s = importSceneFromMemory(name, bytes.data(), bytes.size(), o);
    // A successful import must be self-consistent.
    for (const Object& ob : s.objects) {
      ASSERT_EQ(ob.triangleMaterial.size(), ob.triangles.size()) << what;
      for (uint32_t m : ob.triangleMaterial) ASSERT_LT(m, s.materials.size()) << what;
      for (const glm::uvec3& t : ob.triangles)
        for (int k = 0; k < 3; ++k) ASSERT_LT(t[k], ob.positions.size()) << what;
      if (!ob.cornerUVs.empty()) {
        ASSERT_EQ(ob.cornerUVs.size(), 3 * ob.triangles.size()) << what;
        for (const glm::vec2& q : ob.cornerUVs) ASSERT_TRUE(std::isfinite(q.x + q.y)) << what;
      }
      if (!ob.cornerNormals.empty()) {
        ASSERT_EQ(ob.cornerNormals.size(), 3 * ob.triangles.size()) << what;
      }
      for (const glm::vec3& p : ob.positions) ASSERT_TRUE(std::isfinite(p.x + p.y + p.z)) << what;
    }
    ++out.ok;
  } catch (const Error& e) {
    std::string m = e.what();
    ASSERT_EQ(m.find('\n'), std::string::npos) << what << ": multi-line message: " << m;
    ASSERT_EQ(m.rfind(name + ": ", 0), 0u) << what << ": message does not name the file: " << m;
    ++out.errors;
  } catch (const std::exception& e) {
    FAIL() << what << ": unexpected exception " << typeid(e).name() << ": " << e.what();
  }
}

void damage(const std::string& file) {
  const std::string bytes = slurp(std::string(RADATLAS_TEST_DATA) + "/io/" + file);
  ASSERT_FALSE(bytes.empty()) << file;
  const std::string name = "damaged_" + file;
  Outcome out;
  // Truncations: every offset for small files, about 400 spread offsets otherwise.
  const size_t step = std::max<size_t>(1, bytes.size() / 400);
  for (size_t n = 0; n < bytes.size(); n += step) {
    tryImport(name, bytes.substr(0, n), file + " truncated at " + std::to_string(n), out);
    if (::testing::Test::HasFatalFailure()) return;
  }
  // Random byte changes (seeded by the file name, so runs repeat exactly).
  std::mt19937 rng(uint32_t(std::hash<std::string>{}(file) & 0xFFFFFFFFu));
  const char interesting[] = {'\0', '\n', ' ', '-', '9', '/', '.', 'e', '#', '\\', '\xff', '{', '"'};
  for (int k = 0; k < 600; ++k) {
    std::string b = bytes;
    const int changes = 1 + int(rng() % 6);
    for (int c = 0; c < changes; ++c) {
      size_t at = rng() % b.size();
      b[at] = rng() % 2 ? interesting[rng() % sizeof interesting] : char(rng() & 0xFF);
    }
    tryImport(name, b, file + " mutation " + std::to_string(k), out);
    if (::testing::Test::HasFatalFailure()) return;
  }
  std::printf("[ robust ] %-16s %5zu imports ok, %5zu errors\n", file.c_str(), out.ok, out.errors);
}

}  // namespace

class IoRobust : public ::testing::TestWithParam<std::string> {};

TEST_P(IoRobust, DamagedCopiesImportOrThrowError) { damage(GetParam()); }

INSTANTIATE_TEST_SUITE_P(Fixtures, IoRobust,
                         ::testing::Values("cube.obj", "concave.obj", "quad.off", "quad_st.off",
                                           "cube_ascii.ply", "cube_binary.ply", "tetra.stl",
                                           "tetra_binary.stl", "scene.gltf", "scene.glb", "sparse.gltf",
                                           "texture-transform.gltf", "instancing.gltf"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(IoRobustBinary, DamagedBinaryPlyAndStl) {
  // Binary PLY and STL built here: truncated at every offset, then mutated.
  const std::string ply = test::quadPly(true, 2);
  std::string stl(80, 'x');
  uint32_t n = 2;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  for (int t = 0; t < 2; ++t) {
    float rec[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, float(t)};
    stl.append(reinterpret_cast<const char*>(rec), sizeof rec);
    stl.append(2, '\0');
  }
  for (auto [name, bytes] : {std::pair<std::string, std::string>{"b.ply", ply}, {"b.stl", stl}}) {
    Outcome out;
    for (size_t k = 0; k <= bytes.size(); ++k) tryImport(name, bytes.substr(0, k), name + " cut " + std::to_string(k), out);
    std::mt19937 rng(7);
    for (int k = 0; k < 1000; ++k) {
      std::string b = bytes;
      for (int c = 0; c < 1 + int(rng() % 4); ++c) b[rng() % b.size()] = char(rng() & 0xFF);
      tryImport(name, b, name + " mutation " + std::to_string(k), out);
    }
    EXPECT_GT(out.ok, 0u);
    EXPECT_GT(out.errors, 0u);
  }
}

TEST(IoRobustCorpusStyle, HostileHeaders) {
  // Counts that would need terabytes, deep or cyclic glTF graphs: errors, quickly.
  Outcome out;
  tryImport("oom.off", "OFF\n353535235358 6 0\n0 0 0\n", "oom.off", out);
  tryImport("oom.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nend_header\n", "oom.ply", out);
  tryImport("oom2.ply", "ply\nformat binary_little_endian 1.0\nelement nothing 4000000000000\nend_header\n", "oom2.ply", out);
  tryImport("oom.stl", std::string(80, ' ') + std::string("\xff\xff\xff\x7f", 4), "oom.stl", out);
  tryImport("cycle.gltf",
            R"({"asset":{"version":"2.0"},"nodes":[{"children":[1]},{"children":[0]}],"scenes":[{"nodes":[0]}],"scene":0})",
            "cycle.gltf", out);
  tryImport("acc.gltf",
            R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA"}],)"
            R"("bufferViews":[{"buffer":0,"byteLength":12}],"accessors":[{"bufferView":0,"componentType":5126,"count":1000000,"type":"VEC3"}],)"
            R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}]})",
            "acc.gltf", out);
  EXPECT_EQ(out.ok, 0u);
  EXPECT_EQ(out.errors, 6u);
}

TEST(IoRobustMtl, DamagedMaterialLibrary) {
  // The MTL is read from disk beside the OBJ: damaged copies written next to an intact cube.obj.
  const std::string src = std::string(RADATLAS_TEST_DATA) + "/io/";
  const std::string dir = test::tempDir();
  std::filesystem::copy_file(src + "cube.obj", dir + "/cube.obj");
  std::filesystem::copy_file(src + "checker.png", dir + "/checker.png");
  const std::string mtl = slurp(src + "cube.mtl");
  std::mt19937 rng(11);
  size_t ok = 0, errors = 0;
  for (int k = 0; k < 300; ++k) {
    std::string b = k < int(mtl.size()) ? mtl.substr(0, size_t(k)) : mtl;
    if (k >= int(mtl.size()))
      for (int c = 0; c < 1 + int(rng() % 4); ++c) b[rng() % b.size()] = char(rng() & 0xFF);
    {
      std::ofstream f(dir + "/cube.mtl", std::ios::binary | std::ios::trunc);
      f.write(b.data(), std::streamsize(b.size()));
    }
    try {
      Scene s = importScene(dir + "/cube.obj");
      ASSERT_EQ(s.triangleCount(), 12u);
      for (const Object& o : s.objects)
        for (uint32_t m : o.triangleMaterial) ASSERT_LT(m, s.materials.size());
      ++ok;
    } catch (const Error& e) {
      ASSERT_NE(std::string(e.what()).find("cube.mtl: "), std::string::npos) << e.what();
      ++errors;
    }
  }
  EXPECT_GT(ok, 0u);
  EXPECT_GT(errors, 0u);
}

TEST(IoRobustRegressions, FuzzerFindings) {
  // Inputs the fuzzers once crashed on (tests/data/io/regress_*): each must import or throw Error.
  size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(RADATLAS_TEST_DATA) + "/io")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("regress_", 0) != 0) continue;
    Outcome out;
    tryImport(name, slurp(e.path().string()), name, out);
    ++n;
  }
  EXPECT_GE(n, 1u);
}
