// `radatlas bake --texels-per-unit`: the flags of the density mode, its warnings, and a multi-page
// bake directory that `radatlas render` draws.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <vector>

#include <glm/glm.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

#include "support/test_support.h"

namespace {

struct CliResult {
  int status = -1;
  std::string out, err;
};

CliResult run(const std::string& args) {
  std::string dir = radatlas::test::tempDir();
  std::string cmd = std::string(RADATLAS_CLI_PATH) + " " + args + " >" + dir + "/out 2>" + dir + "/err";
  int raw = std::system(cmd.c_str());
  CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  auto slurp = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  r.out = slurp(dir + "/out");
  r.err = slurp(dir + "/err");
  return r;
}

size_t lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

// Four unit boxes 2 units apart, as OBJ text (one `o` per box).
std::string boxesObj() {
  std::string s;
  const int q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (int b = 0; b < 4; ++b) {
    s += "o box" + std::to_string(b) + "\n";
    for (int i = 0; i < 8; ++i)
      s += "v " + std::to_string(3 * b + (i & 1)) + " " + std::to_string((i >> 1) & 1) + " " + std::to_string((i >> 2) & 1) + "\n";
    for (auto& f : q)
      s += "f " + std::to_string(8 * b + f[0] + 1) + " " + std::to_string(8 * b + f[1] + 1) + " " +
           std::to_string(8 * b + f[2] + 1) + " " + std::to_string(8 * b + f[3] + 1) + "\n";
  }
  return s;
}

const char* kQuick = " --element-texels 16 --hemicube 32 --bounces 3 --gather-rays 16";

}  // namespace

TEST(CliPages, ResAndTexelsPerUnitExcludeEachOther) {
  const std::string out = radatlas::test::tempDir() + "/bake";
  CliResult r = run("bake cornell -o " + out + " --res 64 --texels-per-unit 10");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("--res"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--texels-per-unit"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  for (const char* flag : {"--max-res 64", "--max-pages 2"}) {
    r = run("bake cornell -o " + out + " " + flag);
    EXPECT_EQ(r.status, 2) << flag;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("needs --texels-per-unit"), std::string::npos) << r.err;
  }
  for (const char* bad : {"--texels-per-unit 0", "--texels-per-unit -3", "--texels-per-unit 10 --max-res 9000",
                          "--texels-per-unit 10 --max-pages 0"}) {
    r = run("bake cornell -o " + out + " " + bad);
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_EQ(lines(r.err), 1u) << bad << ": " << r.err;
  }
  // A Cornell wall is one quad, 0.55 units long: 110 texels at 200 per unit, more than a 64 page,
  // and no split makes a triangle shorter. The message names the flags to change.
  r = run("bake cornell -o " + out + " --texels-per-unit 200 --max-res 64");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  const size_t hint = r.err.find("lower --texels-per-unit or raise --max-res");
  EXPECT_NE(hint, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("lower --texels-per-unit", hint + 1), std::string::npos) << "said twice: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CliPages, DensityBakeFillsPagesAndRenderDrawsThem) {
  const std::string dir = radatlas::test::tempDir();
  const std::string obj = dir + "/boxes.obj";
  std::ofstream(obj) << boxesObj();
  const std::string lights = dir + "/lamp.json";
  std::ofstream(lights) << R"({"lights": [{"type": "point", "position": [0.5, 2.5, 1.5], "intensity": 4}]})";
  const std::string scene = obj + " --lights " + lights;
  CliResult r = run("--quiet bake " + scene + " -o " + dir + "/bake --texels-per-unit 20 --max-res 64" + kQuick);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  std::ifstream jf(dir + "/bake/bake.json");
  const nlohmann::json j = nlohmann::json::parse(jf);
  const size_t pages = j["atlas"]["pages"].get<size_t>();
  EXPECT_GE(pages, 2u);
  ASSERT_EQ(j["pages"].size(), pages);
  for (size_t p = 0; p < pages; ++p) {
    const std::string exr = j["pages"][p]["lightmaps"][0]["exr"].get<std::string>();
    EXPECT_EQ(exr, p == 0 ? "lightmap_default.exr" : "lightmap_default_p" + std::to_string(p) + ".exr");
    EXPECT_TRUE(std::filesystem::exists(dir + "/bake/" + exr)) << exr;
  }
  r = run("--json render " + dir + "/bake -o " + dir + "/bake.png --size 64x48");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/bake.png"));

  // Too few pages allowed: the density goes down, with one warning naming the flags.
  r = run("--quiet bake " + scene + " -o " + dir + "/one --texels-per-unit 20 --max-res 64 --max-pages 1" + kQuick);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("warning: --texels-per-unit 20 needs"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--max-pages 1"), std::string::npos) << r.err;
  std::ifstream jf1(dir + "/one/bake.json");
  const nlohmann::json j1 = nlohmann::json::parse(jf1);
  EXPECT_EQ(j1["atlas"]["pages"], 1);
  EXPECT_LT(j1["atlas"]["texelsPerUnit"].get<double>(), 20.0);
  EXPECT_EQ(j1["warnings"].size(), 1u);
}

TEST(CliPages, MultiPageAtlasSaysWhichPageEachTriangleUses) {
  // `atlas --texels-per-unit` over several pages: every page's UVs lie in [0,1] of that page, so
  // the outputs must say which page a triangle uses (OBJ: `g lightmap_page_P` runs; glTF: a
  // primitive per page with extras.radatlas.lightmapPage). Without it the pages' UVs overlap.
  const std::string dir = radatlas::test::tempDir();
  const std::string obj = dir + "/boxes.obj";
  std::ofstream(obj) << boxesObj();
  CliResult r = run("--json atlas " + obj + " -o " + dir + "/a.obj --texels-per-unit 20 --max-res 64");
  ASSERT_EQ(r.status, 0) << r.err;
  const size_t pages = nlohmann::json::parse(r.out)["pages"].get<size_t>();
  ASSERT_GE(pages, 2u);
  std::ifstream f(dir + "/a.obj");
  std::vector<glm::vec2> vt;
  std::vector<double> areaOnPage(pages, 0.0);
  long page = -1;
  size_t faces = 0;
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("vt ", 0) == 0) {
      float u, v;
      ASSERT_EQ(std::sscanf(line.c_str(), "vt %f %f", &u, &v), 2);
      vt.push_back({u, v});
    } else if (line.rfind("g lightmap_page_", 0) == 0) {
      page = std::stol(line.substr(16));
    } else if (line.rfind("f ", 0) == 0) {
      ASSERT_GE(page, 0) << "a face before any page group";
      ASSERT_LT(size_t(page), pages);
      unsigned v[3], t[3];
      ASSERT_EQ(std::sscanf(line.c_str(), "f %u/%u %u/%u %u/%u", &v[0], &t[0], &v[1], &t[1], &v[2], &t[2]), 6) << line;
      const glm::vec2 a = vt.at(t[0] - 1), b = vt.at(t[1] - 1), c = vt.at(t[2] - 1);
      areaOnPage[size_t(page)] += 0.5 * std::abs(double((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)));
      ++faces;
    }
  }
  EXPECT_EQ(faces, 48u);
  double all = 0;
  for (size_t p = 0; p < pages; ++p) {
    EXPECT_GT(areaOnPage[p], 0.0) << "page " << p << " has no face";
    EXPECT_LE(areaOnPage[p], 1.0) << "page " << p;
    all += areaOnPage[p];
  }
  EXPECT_GT(all, 1.0);  // the pages together hold more than one page of UV area: the groups matter

  r = run("--quiet atlas " + obj + " -o " + dir + "/a.glb --texels-per-unit 20 --max-res 64");
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream g(dir + "/a.glb", std::ios::binary);
  const std::string glb((std::istreambuf_iterator<char>(g)), {});
  ASSERT_GT(glb.size(), 20u);
  uint32_t jsonLength = 0;
  std::memcpy(&jsonLength, glb.data() + 12, 4);
  const nlohmann::json gj = nlohmann::json::parse(glb.substr(20, jsonLength));
  std::vector<size_t> trianglesOnPage(pages, 0);
  for (const auto& mesh : gj["meshes"])
    for (const auto& prim : mesh["primitives"]) {
      const size_t p = prim["extras"]["radatlas"]["lightmapPage"].get<size_t>();
      ASSERT_LT(p, pages);
      trianglesOnPage[p] += gj["accessors"][prim["indices"].get<size_t>()]["count"].get<size_t>() / 3;
    }
  size_t total = 0;
  for (size_t p = 0; p < pages; ++p) {
    EXPECT_GT(trianglesOnPage[p], 0u) << "page " << p;
    total += trianglesOnPage[p];
  }
  EXPECT_EQ(total, 48u);
}
