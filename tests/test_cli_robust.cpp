// The robustness rules of the command line (issue 11), end to end: outputs that are devices,
// FIFOs, symlinks, inputs or unwritable; references that leave the input's folder or name
// FIFOs; counts and options beyond what the input or the machine can back; messages that name
// the file or the flag. Every fixture is made here (mkfifo, symlink, crafted files); each case
// checks the exit status, the message and the files left behind.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace {

namespace fs = std::filesystem;

struct CliResult {
  int status = -1;
  std::string out, err;
};

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// `prefix` runs before the CLI in the same shell (ulimit, trap); `timeout` bounds a case that
// used to hang, so that a regression fails rather than blocks the suite.
CliResult run(const std::string& args, const std::string& prefix = "") {
  const std::string dir = radatlas::test::tempDir();
  const std::string cmd = prefix + " timeout 60 " + std::string(RADATLAS_CLI_PATH) + " " + args + " >" + dir +
                          "/out 2>" + dir + "/err";
  const int raw = std::system(("bash -c '" + cmd + "'").c_str());
  CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = slurp(dir + "/out");
  r.err = slurp(dir + "/err");
  return r;
}

void put(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// Regular files and links in `dir` whose name contains ".tmp": temporaries left behind.
size_t temporaries(const std::string& dir) {
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += has(e.path().filename().string(), ".tmp");
  return n;
}

// An n x n grid of quads in the z = 0 plane, with a material library: about 2.4 KB of OBJ per
// 10 x 10, so that its export is larger than a 1 KiB file size limit.
std::string gridObj(int n, const std::string& mtl = "") {
  std::string s = mtl.empty() ? "" : "mtllib " + mtl + "\nusemtl red\n";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s += "v " + std::to_string(i) + " " + std::to_string(j) + " 0\n";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i + 1;
      s += "f " + std::to_string(a) + " " + std::to_string(a + 1) + " " + std::to_string(a + n + 2) + " " +
           std::to_string(a + n + 1) + "\n";
    }
  return s;
}

// A glTF of one triangle whose buffer is the file `uri`, declaring `byteLength` bytes.
std::string gltfWithBuffer(const std::string& uri, size_t byteLength = 36, uint64_t count = 3) {
  return R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"scene":0,"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
"accessors":[{"bufferView":0,"componentType":5126,"count":)" +
         std::to_string(count) + R"(,"type":"VEC3"}],
"bufferViews":[{"buffer":0,"byteLength":36}],
"buffers":[{"uri":")" + uri + R"(","byteLength":)" + std::to_string(byteLength) + "}]}";
}

std::string triangleBin() {
  const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  return std::string(reinterpret_cast<const char*>(p), sizeof p);
}

// ------------------------------------------------------------------ outputs

TEST(CliRobust, OutputThatIsADeviceOrFifoOrDirectoryIsRefusedAndKept) {
  const std::string d = radatlas::test::tempDir();
  put(d + "/m.obj", gridObj(2));
  const std::string fifo = d + "/out.obj";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  fs::create_directory(d + "/dir.obj");
  for (const std::string& cmd : {"atlas " + d + "/m.obj -o " + fifo, "atlas " + d + "/m.obj -o " + d + "/dir.obj",
                                 std::string("render cornell -o /dev/null"), "render cornell -o " + fifo}) {
    const std::string out = cmd.substr(cmd.rfind(' ') + 1);
    CliResult r = run(cmd);
    EXPECT_EQ(r.status, 2) << out << ": " << r.err;
    EXPECT_TRUE(has(r.err, out) && has(r.err, "refusing to replace")) << r.err;
  }
  struct stat st;
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  ASSERT_EQ(::lstat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_TRUE(fs::is_directory(d + "/dir.obj"));
  // The same rule for --report and --debug-png, checked before the work: no output at all.
  EXPECT_EQ(run("atlas " + d + "/m.obj -o " + d + "/a.obj --report /dev/full").status, 2);
  EXPECT_EQ(run("atlas " + d + "/m.obj -o " + d + "/a.obj --debug-png " + fifo).status, 2);
  EXPECT_FALSE(fs::exists(d + "/a.obj"));
  EXPECT_EQ(temporaries(d), 0u);
}

TEST(CliRobust, SymlinkOutputIsWrittenThroughAndKeepsItsLink) {
  const std::string d = radatlas::test::tempDir();
  put(d + "/m.obj", gridObj(2));
  put(d + "/real.obj", "old");
  fs::create_symlink("real.obj", d + "/link.obj");
  CliResult r = run("atlas " + d + "/m.obj -o " + d + "/link.obj");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(d + "/link.obj"));
  EXPECT_TRUE(has(slurp(d + "/real.obj"), "radatlas"));
  EXPECT_TRUE(fs::exists(d + "/link.mtl"));  // the MTL is named after the path given
  EXPECT_EQ(temporaries(d), 0u);
}

TEST(CliRobust, OutputThatIsAnInputIsRefused) {
  const std::string d = radatlas::test::tempDir();
  const std::string mtl = "newmtl red\nKd 0.8 0.1 0.1\n";
  put(d + "/m.obj", gridObj(2, "lib.mtl"));
  put(d + "/lib.mtl", mtl);
  const std::string before = slurp(d + "/m.obj");
  fs::create_directory(d + "/sub");
  fs::create_hard_link(d + "/m.obj", d + "/hard.obj");
  const std::pair<std::string, std::string> cases[] = {
      {"-o " + d + "/m.obj", "m.obj"},            // the mesh itself
      {"-o " + d + "/sub/../m.obj", "m.obj"},     // the same, spelled otherwise
      {"-o " + d + "/hard.obj", "m.obj"},         // a hard link to it
      {"-o " + d + "/lib.obj", "lib.mtl"},        // its MTL would become lib.mtl
      {"-o " + d + "/x.obj --report " + d + "/lib.mtl", "lib.mtl"},
      {"-o " + d + "/x.obj --report " + d + "/x.obj", "x.obj"},  // two outputs on one file
  };
  for (const auto& [args, named] : cases) {
    CliResult r = run("atlas " + d + "/m.obj " + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_TRUE(has(r.err, named)) << args << ": " << r.err;
  }
  EXPECT_EQ(slurp(d + "/m.obj"), before);
  EXPECT_EQ(slurp(d + "/lib.mtl"), mtl);
  EXPECT_FALSE(fs::exists(d + "/x.obj"));
  // bake: the output directory must not hold an input (it writes scene.*, bake.json, ... there).
  CliResult r = run("bake " + d + "/m.obj -o " + d);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "-o") && has(r.err, "m.obj")) << r.err;
  EXPECT_FALSE(fs::exists(d + "/bake.json"));
}

TEST(CliRobust, WriteErrorsExit3NameThePathAndLeaveTheOldFile) {
  const std::string d = radatlas::test::tempDir();
  put(d + "/m.obj", gridObj(10));
  put(d + "/out.obj", "old");
  put(d + "/out.mtl", "old mtl");
  // A 1 KiB file size limit makes the OBJ write fail (radatlas ignores SIGXFSZ, so write() fails
  // with EFBIG instead of the shell's default action killing it).
  CliResult r = run("atlas " + d + "/m.obj -o " + d + "/out.obj", "ulimit -f 1;");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(has(r.err, d + "/out.obj") && has(r.err, "write failed")) << r.err;
  EXPECT_EQ(slurp(d + "/out.obj"), "old");
  EXPECT_EQ(slurp(d + "/out.mtl"), "old mtl");  // the MTL is written after the OBJ's last byte
  EXPECT_EQ(temporaries(d), 0u);
  // The same for a bake directory: killed before, it left its temporary folder behind.
  r = run("bake " + d + "/m.obj -o " + d + "/bk --res 64 --quiet", "ulimit -f 20;");
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(has(r.err, "write failed")) << r.err;
  EXPECT_FALSE(fs::exists(d + "/bk"));
  EXPECT_EQ(temporaries(d), 0u);
  // A folder that does not exist: the path to fix, said before the work (exit 2, one line naming
  // the flag), and no output written.
  r = run("atlas " + d + "/m.obj -o " + d + "/out2.obj --report " + d + "/missing/r.json");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--report") && has(r.err, "missing/r.json") && has(r.err, "does not exist")) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(d + "/out2.obj"));
  r = run("render " + d + "/m.obj -o " + d + "/missing/r.png --size 16x16");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "missing/r.png") && has(r.err, "does not exist")) << r.err;
  // A bake directory too: its folder is not made (it made the whole path, typos included).
  r = run("bake -o " + d + "/missing/sub/b --res 32");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "missing/sub") && has(r.err, "does not exist")) << r.err;
  EXPECT_FALSE(fs::exists(d + "/missing"));
  // An empty path names no file: refused naming the flag (it read as the built-in scene, as no
  // lights file, or failed as an internal error).
  // (run() wraps the command in bash -c '...': the empty arguments are written "".)
  for (const std::string& args : {std::string("bake -o \"\""), std::string("info \"\""), "bake \"\" -o " + d + "/e",
                                  "bake -o " + d + "/e --lights \"\"", "atlas " + d + "/m.obj -o " + d + "/e.obj --report \"\""}) {
    r = run(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_TRUE(has(r.err, "an empty path names no file")) << args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(d + "/e"));
}

// ------------------------------------------------------------------ inputs

TEST(CliRobust, GltfReferencesOutsideTheFolderAreRefused) {
  const std::string d = radatlas::test::tempDir();
  fs::create_directory(d + "/in");
  put(d + "/secret.bin", triangleBin());
  put(d + "/in/ok.bin", triangleBin());
  fs::create_symlink("../secret.bin", d + "/in/link.bin");
  const std::pair<std::string, std::string> refused[] = {
      {"../secret.bin", "outside"},
      {"%2e%2e/secret.bin", "outside"},
      {"%2E%2E%2Fsecret.bin", "outside"},
      {"sub/../../secret.bin", "outside"},
      {"link.bin", "outside"},            // a symlink out of the folder
      {d + "/secret.bin", "absolute"},
  };
  for (const auto& [uri, why] : refused) {
    put(d + "/in/s.gltf", gltfWithBuffer(uri));
    CliResult r = run("info " + d + "/in/s.gltf");
    EXPECT_EQ(r.status, 2) << uri << ": " << r.err;
    EXPECT_TRUE(has(r.err, "s.gltf") && has(r.err, why) && has(r.err, "--allow-outside-paths")) << uri << ": " << r.err;
  }
  // Allowed when asked for; inside the folder always.
  put(d + "/in/s.gltf", gltfWithBuffer("../secret.bin"));
  CliResult r = run("info --allow-outside-paths " + d + "/in/s.gltf");
  EXPECT_EQ(r.status, 0) << r.err;
  put(d + "/in/s.gltf", gltfWithBuffer("ok.bin"));
  EXPECT_EQ(run("info " + d + "/in/s.gltf").status, 0);
  // A wrong byteLength does not reveal the file's size.
  put(d + "/in/s.gltf", gltfWithBuffer("../secret.bin", 4096));
  r = run("info --allow-outside-paths " + d + "/in/s.gltf");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "4096")) << r.err;
  EXPECT_FALSE(has(r.err, " 36")) << r.err;  // the real size
}

TEST(CliRobust, GltfBufferThatIsAFifoOrDirectoryIsRefusedWithoutBlocking) {
  const std::string d = radatlas::test::tempDir();
  ASSERT_EQ(::mkfifo((d + "/pipe.bin").c_str(), 0644), 0);
  fs::create_directory(d + "/dir.bin");
  for (const char* uri : {"pipe.bin", "dir.bin"}) {
    put(d + "/s.gltf", gltfWithBuffer(uri));
    CliResult r = run("info " + d + "/s.gltf");
    EXPECT_EQ(r.status, 2) << uri << ": " << r.err;  // 124 would be the timeout: a hang
    EXPECT_TRUE(has(r.err, uri) && has(r.err, "not a regular file")) << r.err;
  }
  // The scene file itself, and a lights file, as FIFOs.
  CliResult r = run("info " + d + "/pipe.bin");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "FIFO")) << r.err;
  r = run("bake cornell -o " + d + "/bake --lights " + d + "/pipe.bin");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "FIFO")) << r.err;
}

TEST(CliRobust, HugeAccessorCountIsRefusedBeforeAllocating) {
  const std::string d = radatlas::test::tempDir();
  put(d + "/b.bin", triangleBin());
  for (uint64_t count : {uint64_t(100000000), uint64_t(1) << 31, uint64_t(1) << 40}) {
    put(d + "/s.gltf", gltfWithBuffer("b.bin", 36, count));
    CliResult r = run("info " + d + "/s.gltf", "ulimit -v 2000000;");  // 2 GB of address space at most
    EXPECT_EQ(r.status, 2) << count << ": " << r.err;
    EXPECT_TRUE(has(r.err, "s.gltf") && has(r.err, "runs past")) << r.err;
  }
}

TEST(CliRobust, GlbContainerIsChecked) {
  const std::string d = radatlas::test::tempDir();
  const std::string json = R"({"asset":{"version":"2.0"}})";
  auto glb = [&](uint32_t version, uint32_t binLength) {
    std::string b = "glTF";
    auto u32 = [&](uint32_t v) { b.append(reinterpret_cast<const char*>(&v), 4); };
    const std::string js = json + std::string((4 - json.size() % 4) % 4, ' ');
    u32(version);
    u32(uint32_t(12 + 8 + js.size() + 8 + 4));
    u32(uint32_t(js.size()));
    u32(0x4E4F534Au);
    b += js;
    u32(binLength);
    u32(0x004E4942u);
    b += std::string(4, '\0');
    return b;
  };
  put(d + "/v1.glb", glb(1, 4));
  CliResult r = run("info " + d + "/v1.glb");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "v1.glb") && has(r.err, "version 1")) << r.err;
  put(d + "/long.glb", glb(2, 1000));
  r = run("info " + d + "/long.glb");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(has(r.err, "long.glb") && has(r.err, "BIN chunk")) << r.err;
}

// ------------------------------------------------------------------ messages and options

TEST(CliRobust, LightsFileNumbersAndCountsAreInputErrorsNamingTheFile) {
  const std::string d = radatlas::test::tempDir();
  put(d + "/lights.json", "{\"lights\": [\n {\"type\": \"point\", \"position\": [0, 1e400, 0], \"intensity\": 1}\n]}");
  CliResult r = run("bake cornell -o " + d + "/bake --lights " + d + "/lights.json");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "lights.json: line 2") && has(r.err, "out of range")) << r.err;
  // The cap is 65536 (many lights are sampled, not one ray each: punctual.h); one more is refused
  // at import, before any work.
  std::string many = "[";
  for (int i = 0; i < 65537; ++i) many += std::string(i ? "," : "") + R"({"type":"point","position":[0,1,0],"intensity":1})";
  put(d + "/many.json", many + "]");
  r = run("bake cornell -o " + d + "/bake --lights " + d + "/many.json");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "many.json") && has(r.err, "65537 lights") && has(r.err, "65536")) << r.err;
  EXPECT_FALSE(fs::exists(d + "/bake"));
}

// A bake whose estimated peak exceeds --memory-limit is refused before the atlas (exit 2, the
// estimate, the limit and the flag to lower named), leaving nothing behind; a limit above the
// estimate bakes and reports the estimate.
TEST(CliRobust, MemoryEstimateAboveTheLimitIsRefusedBeforeTheWork) {
  const std::string d = radatlas::test::tempDir();
  CliResult r = run("bake cornell -o " + d + "/bake --res 4096 --memory-limit 64M");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "estimated peak memory") && has(r.err, "0.06 GiB available") && has(r.err, "--memory-limit") &&
              has(r.err, "--res") && has(r.err, "4096x4096"))
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(d + "/bake"));
  r = run("bake cornell -o " + d + "/bake --res 64x32 --memory-limit 1.5x");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--memory-limit 1.5x")) << r.err;
  r = run("--json bake cornell -o " + d + "/bake --res 32 --element-texels 16 --hemicube 16 --bounces 1 --memory-limit 4G");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["memory"]["availableBytes"].get<double>(), 4.0 * 1024 * 1024 * 1024);
  EXPECT_GT(j["memory"]["estimatedBytes"].get<double>(), 50e6);   // at least the process's own base
  const auto bj = nlohmann::json::parse(slurp(d + "/bake/bake.json"));
  EXPECT_EQ(bj["memory"]["estimatedBytes"], j["memory"]["estimatedBytes"]);
}

TEST(CliRobust, CoordinatesBeyondTheRangeAreRefusedAtImportWithTheLine) {
  const std::string d = radatlas::test::tempDir();
  put(d + "/big.obj", "v 0 0 0\nv 1e38 0 0\nv 0 1 0\nf 1 2 3\n");
  CliResult r = run("atlas " + d + "/big.obj -o " + d + "/o.obj");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "big.obj: line 2") && has(r.err, "1e30")) << r.err;
  put(d + "/big.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 -2e31 0\n3 0 1 2\n");
  r = run("info " + d + "/big.off");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "big.off: line 5")) << r.err;
}

TEST(CliRobust, AtlasRefusesAMeshWithoutAreaAsBakeDoes) {
  const std::string d = radatlas::test::tempDir();
  put(d + "/flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 3 2\n");
  CliResult r = run("atlas " + d + "/flat.obj -o " + d + "/o.obj");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "flat.obj") && has(r.err, "no triangle with an area")) << r.err;
  EXPECT_FALSE(fs::exists(d + "/o.obj"));
}

TEST(CliRobust, MtlReflectanceOutsideZeroOneIsClampedWithAWarning) {
  const std::string d = radatlas::test::tempDir();
  put(d + "/m.mtl", "newmtl hot\nKd 5 -1 0.5\n");
  put(d + "/m.obj", "mtllib m.mtl\nusemtl hot\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  CliResult r = run("info " + d + "/m.obj");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.out, "m.mtl: line 2: Kd 5 -1 0.5 clamped to [0, 1]")) << r.out;
  // Radiance that would overflow the bake is refused at import, with the line.
  put(d + "/m.mtl", "newmtl hot\nKe 3e38 0 0\n");
  r = run("info " + d + "/m.obj");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "m.mtl: line 2: Ke beyond")) << r.err;
}

TEST(CliRobust, OptionsBeyondTheirRangeNameTheFlag) {
  const std::string d = radatlas::test::tempDir();
  put(d + "/m.obj", gridObj(2));
  const std::pair<std::string, std::string> cases[] = {
      {"atlas " + d + "/m.obj -o " + d + "/o.obj --seed -1", "--seed"},
      {"atlas " + d + "/m.obj -o " + d + "/o.obj --res 0", "--res"},
      {"atlas " + d + "/m.obj -o " + d + "/o.obj --res 20000", "--res"},
      {"bake cornell -o " + d + "/b --seed -1", "--seed"},
      // Past int64: CLI11 saturated it to 2^63 - 1 and went on.
      {"atlas " + d + "/m.obj -o " + d + "/o.obj --seed 99999999999999999999", "--seed"},
      {"bake cornell -o " + d + "/b --seed 99999999999999999999", "--seed"},
      {"bake cornell -o " + d + "/b --bounces 1000000", "--bounces"},
      {"bake cornell -o " + d + "/b --hemicube 4096", "--hemicube"},
      {"bake cornell -o " + d + "/b --refine-hemicube 4096", "--refine-hemicube"},
      {"bake cornell -o " + d + "/b --res 16384", "--res"},
      {"bake cornell -o " + d + "/b --element-budget 0", "--element-budget"},
      {"bake cornell -o " + d + "/b --gather-backend opengl", "--gather-backend"},
      {"render cornell -o " + d + "/r.png --res 9000", "--res"},
  };
  for (const auto& [args, flag] : cases) {
    CliResult r = run(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_TRUE(has(r.err, flag)) << args << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(d + "/b"));
}

}  // namespace

namespace {

// ------------------------------------------------------------------ bake directories

// A quick bake of the built-in Cornell box (about a second on lavapipe).
const char* kQuick = "--res 32 --element-texels 16 --hemicube 16 --bounces 1";

std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Entries of `parent` that are bake temporaries (".<name>.tmp<pid>...").
size_t bakeTemporaries(const std::string& parent) {
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(parent)) n += e.path().filename().string().rfind(".", 0) == 0;
  return n;
}

TEST(CliRobust, RebakeReplacesTheDirectoryAsAWhole) {
  const std::string d = radatlas::test::tempDir(), out = d + "/bake";
  put(d + "/lights.json", R"({"sky": [0.2, 0.2, 0.2], "lights": []})");
  CliResult r = run("--quiet bake cornell -o " + out + " " + kQuick + " --lights " + d + "/lights.json");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(out + "/lightmap_sky.exr"));
  // Fewer groups: no stale lightmap_sky.* is left beside the new bake.
  r = run("--quiet bake cornell -o " + out + " " + kQuick);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(out + "/lightmap_sky.exr"));
  EXPECT_FALSE(fs::exists(out + "/lightmap_sky.png"));
  EXPECT_FALSE(fs::exists(out + "/vertex_sky.bin"));
  EXPECT_TRUE(fs::exists(out + "/lightmap_default.exr"));
  EXPECT_EQ(bakeTemporaries(d), 0u);
  // A directory with other files in it is never replaced.
  fs::create_directory(d + "/mine");
  put(d + "/mine/notes.txt", "keep");
  r = run("--quiet bake cornell -o " + d + "/mine " + kQuick);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "notes.txt")) << r.err;
  EXPECT_EQ(slurp(d + "/mine/notes.txt"), "keep");
  // A file where the directory should be.
  put(d + "/file", "x");
  EXPECT_EQ(run("--quiet bake cornell -o " + d + "/file " + kQuick).status, 2);
  EXPECT_EQ(slurp(d + "/file"), "x");
}

TEST(CliRobust, KilledRebakeLeavesTheOldBakeOrTheNewOneAndNoTemporaries) {
  const std::string d = radatlas::test::tempDir(), out = d + "/bake";
  ASSERT_EQ(run("--quiet bake cornell -o " + out + " " + kQuick).status, 0);
  const std::vector<std::string> files = listing(out);
  // SIGTERM and SIGINT at several moments of a re-bake (the bake itself, the writing, after):
  // whenever it lands, the directory is complete and nothing temporary is left.
  const std::pair<int, const char*> kills[] = {{15, "0.3"}, {2, "0.6"}, {15, "0.9"}, {15, "1.2"}, {2, "1.6"}};
  for (const auto& [sig, delay] : kills) {
    const std::string cmd = std::string(RADATLAS_CLI_PATH) + " --quiet bake cornell -o " + out + " " + kQuick +
                            " --seed 2 & p=$!; sleep " + delay + "; kill -" + std::to_string(sig) +
                            " $p 2>/dev/null; wait $p; echo $? >" + d + "/status";
    std::system(("bash -c '" + cmd + "' >/dev/null 2>&1").c_str());
    const int status = std::stoi(slurp(d + "/status"));
    EXPECT_TRUE(status == 0 || status == 128 + sig) << "signal " << sig << " after " << delay << " s: " << status;
    EXPECT_EQ(listing(out), files) << "after " << delay << " s";
    EXPECT_TRUE(has(slurp(out + "/bake.json"), "radatlas-bake"));
    EXPECT_EQ(bakeTemporaries(d), 0u) << "after " << delay << " s";
    EXPECT_EQ(temporaries(out), 0u);
  }
  // A kill while the new bake is being written: wait for its temporary directory to appear (a
  // larger lightmap makes the writing last), then SIGTERM. The old bake stays, whole.
  const std::string before = slurp(out + "/bake.json");
  const std::string cmd = std::string(RADATLAS_CLI_PATH) + " --quiet bake cornell -o " + out +
                          " --res 512 --element-texels 16 --hemicube 16 --bounces 1 --seed 3 & p=$!; "
                          "for i in $(seq 2000); do ls -A " + d + " | grep -q \"^[.]bake[.]tmp\" && break; sleep 0.005; done; "
                          "kill -TERM $p 2>/dev/null; wait $p; echo $? >" + d + "/status";
  std::system(("bash -c '" + cmd + "' >/dev/null 2>&1").c_str());
  const int status = std::stoi(slurp(d + "/status"));
  EXPECT_TRUE(status == 143 || status == 0) << status;
  if (status == 143) {
    EXPECT_EQ(slurp(out + "/bake.json"), before);
  }
  EXPECT_EQ(listing(out), files);
  EXPECT_EQ(bakeTemporaries(d), 0u);
}

TEST(CliRobust, GroupFileNamesAreCheckedBeforeTheBake) {
  const std::string d = radatlas::test::tempDir();
  const std::string longName(5000, 'g');
  put(d + "/long.json", R"({"lights": [{"type": "point", "position": [0, 0.5, 0], "intensity": 1, "group": ")" +
                            longName + "\"}]}");
  CliResult r = run("--quiet bake cornell -o " + d + "/bake " + kQuick + " --lights " + d + "/long.json");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "5000 bytes")) << r.err;
  put(d + "/same.json", R"({"lights": [{"type": "point", "position": [0, 0.5, 0], "intensity": 1, "group": "a b"},
                                       {"type": "point", "position": [0, 0.4, 0], "intensity": 1, "group": "a_b"}]})");
  r = run("--quiet bake cornell -o " + d + "/bake " + kQuick + " --lights " + d + "/same.json");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "'a b'") && has(r.err, "'a_b'")) << r.err;
  EXPECT_FALSE(fs::exists(d + "/bake"));
}

TEST(CliRobust, BakeJsonPathsAreConfinedAndCountsBounded) {
  const std::string d = radatlas::test::tempDir(), good = d + "/good";
  ASSERT_EQ(run("--quiet bake cornell -o " + good + " " + kQuick).status, 0);
  const std::string json = slurp(good + "/bake.json");
  // Each case: a copy of the bake with bake.json edited (`from` replaced by `to`), and what
  // render must say.
  auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
    const std::string v = d + "/" + name;
    fs::copy(good, v, fs::copy_options::recursive);
    std::string js = json;
    const size_t at = js.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) js.replace(at, from.size(), to);
    put(v + "/bake.json", js);
    return v;
  };
  fs::copy_file(good + "/lightmap_default.exr", d + "/outside.exr");
  const std::string escape = variant("escape", "\"lightmap_default.exr\"", "\"../outside.exr\"");
  CliResult r = run("render " + escape + " -o " + d + "/a.png");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "bake.json") && has(r.err, "groups[0].exr") && has(r.err, "outside")) << r.err;
  r = run("render --allow-outside-paths " + escape + " -o " + d + "/a.png");
  EXPECT_EQ(r.status, 0) << r.err;
  const std::string absolute = variant("absolute", "\"lightmap_default.exr\"", "\"" + d + "/outside.exr\"");
  EXPECT_EQ(run("render " + absolute + " -o " + d + "/b.png").status, 2);
  // A FIFO as the vertex file: refused at once, not a hang.
  const std::string fifo = variant("fifo", "\"vertex_default.bin\"", "\"pipe.bin\"");
  ASSERT_EQ(::mkfifo((fifo + "/pipe.bin").c_str(), 0644), 0);
  r = run("render " + fifo + " -o " + d + "/c.png --mode vertex");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "not a regular file")) << r.err;
  // A 12-byte vertex file announcing 2^28 vertices.
  const std::string huge = variant("huge", "\"vertex_default.bin\"", "\"vertex_default.bin\"");
  const uint32_t head[3] = {0x58564152u, 1u, 1u << 28};
  put(huge + "/vertex_default.bin", std::string(reinterpret_cast<const char*>(head), 12));
  r = run("render " + huge + " -o " + d + "/d.png", "ulimit -v 3000000;");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "vertex_default.bin") && has(r.err, "announces 268435456 vertices")) << r.err;
  // A group listed twice.
  const size_t g0 = json.find("\"groups\": [") + 11, g1 = json.find("]", json.find("\"gltfMaxValue\"", g0));
  ASSERT_NE(g1, std::string::npos);
  const std::string group = json.substr(g0, g1 - g0);
  const std::string dup = variant("dup", group, group + "," + group);
  r = run("render " + dup + " -o " + d + "/e.png");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "groups[1]") && has(r.err, "listed twice")) << r.err;
  // -o onto a file of the bake it reads.
  r = run("render " + good + " -o " + good + "/lightmap_default.png");
  EXPECT_EQ(r.status, 2) << r.err;
  // Another bake's lightmap (64^2 in a 32^2 bake), or bake.json's atlas size edited: a wrong
  // picture before, refused now.
  const std::string other = d + "/other";
  ASSERT_EQ(run("--quiet bake cornell -o " + other + " --res 64 --element-texels 16 --hemicube 16 --bounces 1").status, 0);
  const std::string swapped = variant("swapped", "\"lightmap_default.exr\"", "\"lightmap_default.exr\"");
  fs::copy_file(other + "/lightmap_default.exr", swapped + "/lightmap_default.exr", fs::copy_options::overwrite_existing);
  r = run("render " + swapped + " -o " + d + "/f.png");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "64x64 texels, but the bake's atlas is 32x32")) << r.err;
  const std::string wide = variant("wide", "\"width\": 32", "\"width\": 4096");
  r = run("render " + wide + " -o " + d + "/g.png");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "not this bake's lightmap")) << r.err;
  // A NaN in a vertex file.
  const std::string nan = variant("nan", "\"vertex_default.bin\"", "\"vertex_default.bin\"");
  std::string vb = slurp(nan + "/vertex_default.bin");
  const float q = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(vb.data() + 12, &q, 4);
  put(nan + "/vertex_default.bin", vb);
  r = run("render " + nan + " -o " + d + "/h.png --mode vertex");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(has(r.err, "vertex 0 has a negative or non-finite value")) << r.err;
}

}  // namespace
