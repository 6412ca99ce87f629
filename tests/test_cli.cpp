// End-to-end checks of the radatlas executable: exit codes, one-line errors, JSON output.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

#include "radatlas/io.h"
#include "radatlas/mesh.h"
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

std::string write(const std::string& name, const std::string& text) {
  std::string p = radatlas::test::tempDir() + "/" + name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

size_t lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

// Does triangle t of a written unit cube (corners at 0 and 1) wind outwards?
bool windsOutOfUnitCube(const radatlas::Object& o, size_t t) {
  const glm::vec3 p0 = o.positions[o.triangles[t].x], p1 = o.positions[o.triangles[t].y], p2 = o.positions[o.triangles[t].z];
  return glm::dot(glm::cross(p1 - p0, p2 - p0), (p0 + p1 + p2) / 3.0f - glm::vec3(0.5f)) > 0.0f;
}

// A point light above a unit cube, as a lights file.
const char* kLightAboveCube = R"({"lights": [{"type": "point", "position": [0.5, 0.5, 3], "intensity": 1}]})";

TEST(Cli, VersionAndHelp) {
  CliResult vj = run("--json --version");
  ASSERT_EQ(vj.status, 0) << vj.err;
  EXPECT_EQ(nlohmann::json::parse(vj.out)["version"], radatlas::version());
  CliResult v = run("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.out.find(RADATLAS_VERSION), std::string::npos);
  for (const char* sub : {"info", "devices", "atlas", "bake", "render"}) {
    CliResult h = run(std::string(sub) + " --help");
    EXPECT_EQ(h.status, 0) << sub;
    EXPECT_NE(h.out.find("Usage"), std::string::npos) << sub;
  }
}

TEST(Cli, UnknownOptionIsOneLineExit2) {
  CliResult r = run("info --no-such-option");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  // A mistyped subcommand is named ("A subcommand is required" before).
  r = run("--quiet bkae cornell");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown subcommand 'bkae'"), std::string::npos) << r.err;
  // A number past the float range is said to be one, not "not a number"; the library's function
  // name is not shown.
  r = run("render cornell -o " + radatlas::test::tempDir() + "/c.png --camera 0,0,1e39,0,0,0,0,1,0,40");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("'1e39' is out of the float range"), std::string::npos) << r.err;
  r = run("render cornell -o " + radatlas::test::tempDir() + "/c.png --size 16x16 --camera 0,0,1,0,0,1,0,1,0,40");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.find("renderPreview"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--camera is degenerate"), std::string::npos) << r.err;
}

TEST(Cli, MissingFileIsOneLineExit2) {
  CliResult r = run("info /nonexistent/dir/mesh.obj");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("mesh.obj"), std::string::npos);
}

TEST(Cli, LibraryErrorsNameTheFlagNotTheApiField) {
  // renderPreview says "RenderOptions::weights names light group ..."; the CLI shows its flag.
  const std::string png = radatlas::test::tempDir() + "/weights.png";
  CliResult r = run("render cornell -o " + png + " --res 32 --element-texels 64 --weights nosuch=1");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("--weights names light group 'nosuch'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("RenderOptions"), std::string::npos) << r.err;
}

TEST(Cli, OptionBoundsAreSaidAsWritten) {
  // Atlas option errors come from the library by their API names and are shown as flags; number
  // ranges say their bounds as written ("[1e-09, 1]", not CLI::Range's "0.000000 to 1.000000").
  const std::string dir = radatlas::test::tempDir();
  const std::pair<std::string, std::string> cases[] = {
      {"atlas cornell -o " + dir + "/a.obj --crease-angle 400", "--crease-angle must be in [0, 180]"},
      {"atlas cornell -o " + dir + "/a.obj --long-chart-share 2", "--long-chart-share must be in [0, 1]"},
      {"bake cornell -o " + dir + "/b --tolerance 0", "--tolerance: 0 is not a number in [1e-09, 1]"},
      {"bake cornell -o " + dir + "/b --exposure -1", "--exposure: -1 is not a number in [0, 1e+06]"},
      {"info cornell --weld 5", "--weld: 5 is not a number in [0, 0.1]"},
  };
  for (const auto& [args, said] : cases) {
    CliResult r = run(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(lines(r.err), 1u) << args << ": " << r.err;
    EXPECT_NE(r.err.find(said), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(r.err.find("AtlasOptions"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/b"));
  // The bound said is the bound the library keeps: --tolerance 1 was said to be in range and then
  // refused as "radiosity: tolerance must be in (0, 1)".
  CliResult one = run("bake cornell -o " + dir + "/t --tolerance 1 --res 32 --quiet");
  EXPECT_EQ(one.status, 0) << one.err;
}

TEST(Cli, MalformedFilesAreOneLineExit2) {
  const std::pair<const char*, const char*> cases[] = {
      {"empty.obj", ""},
      {"bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"},
      {"nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"},
      {"truncated.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n"},
      {"huge.off", "OFF\n1000000000 1000000000 0\n0 0 0\n"},
      {"mesh.3ds", "MM\x10\x00"},
  };
  for (const auto& [name, text] : cases) {
    std::string p = write(name, text);
    CliResult r = run("info " + p);
    EXPECT_EQ(r.status, 2) << name << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << name << ": " << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << name << ": " << r.err;
  }
}

TEST(Cli, InfoCountsAQuadMesh) {
  // 2x1 quads sharing an edge: 4 triangles, 6 vertices, one component with one boundary loop.
  std::string p = write("quads.obj",
                        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\nf 1 2 5 4\nf 2 3 6 5\n");
  CliResult r = run("info --json " + p);
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["triangles"], 4);
  EXPECT_EQ(j["vertices"], 6);
  EXPECT_EQ(j["polygons_triangulated"], 2);
  EXPECT_EQ(j["components"], 1);
  EXPECT_EQ(j["boundary_loops"], 1);
  EXPECT_EQ(j["nonmanifold_edges"], 0);
}

TEST(Cli, InfoOfAFarModelGivesWorldBoundsAndItsOrigin) {
  // A 2 x 1 quad pair 4.2e6 units from 0 on y: in world floats (a step of 0.5 there) its 0.01
  // steps would vanish; the origin keeps them, the bounds are world coordinates.
  std::string p = write("far.obj", "v 10 -4200000.25 0\nv 10.02 -4200000.25 0\nv 10.04 -4200000.25 0\n"
                                   "v 10 -4200000.24 0\nv 10.02 -4200000.24 0\nv 10.04 -4200000.24 0\n"
                                   "f 1 2 5 4\nf 2 3 6 5\n");
  CliResult r = run("info --json " + p);
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["degenerate_triangles"], 0);
  EXPECT_EQ(j["origin"], nlohmann::json::array({0.0, -4200000.0, 0.0}));
  EXPECT_NEAR(j["bounds"]["min"][1].get<double>(), -4200000.25, 1e-6);
  EXPECT_NEAR(j["bounds"]["max"][0].get<double>(), 10.04, 1e-6);
  CliResult text = run("info " + p);
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("origin"), std::string::npos) << text.out;
}

TEST(Cli, FarModelBakesAndRendersInWorldCoordinates) {
  // A 0.2-unit tetrahedron 4.2e6 units from 0 with a point light beside it, in world coordinates.
  // The bake's scene.glb and bake.json hold world positions (node translation, camera), render's
  // --json camera is in world coordinates, and a --camera in world coordinates is taken as such.
  const std::string dir = radatlas::test::tempDir();
  std::string obj = write("far.obj", "v 10 -4200000.25 0\nv 10.2 -4200000.25 0\nv 10 -4200000.05 0\nv 10 -4200000.25 0.2\n"
                                     "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  std::string lights = write("far_lights.json", R"({"lights": [{"type": "point", "position": [10.5, -4199999.5, 0.5], "intensity": 1}]})");
  CliResult b = run("bake " + obj + " -o " + dir + "/bake --res 64 --lights " + lights + " --quiet");
  ASSERT_EQ(b.status, 0) << b.err;
  radatlas::Scene back = radatlas::importScene(dir + "/bake/scene.glb");
  EXPECT_EQ(back.origin, glm::dvec3(0.0, -4200000.0, 0.0));
  CliResult r = run("--json render " + dir + "/bake -o " + dir + "/a.png --size 32x32");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["camera"]["target"][1].get<double>(), -4199999.0) << r.out;  // looks at the model, in world coordinates
  r = run("--json render " + dir + "/bake -o " + dir + "/b.png --size 32x32 --camera 10.05,-4200000.1,2,10.05,-4200000.1,0,0,1,0,40");
  ASSERT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["camera"]["eye"][1].get<double>(), -4200000.1, 1e-6);
  EXPECT_NEAR(j["camera"]["eye"][2].get<double>(), 2.0, 1e-6);
}

TEST(Cli, ReversedFacesOfASolidAreWrittenTurnedOver) {
  // A unit cube with its top quad wound inwards. atlas and bake turn the quad over and write it
  // so: the written models have no inconsistently oriented edge, every face winds outwards, and
  // every lightmap UV triangle winds as the others (none flipped against its face).
  const std::string dir = radatlas::test::tempDir();
  // Normals per face as an exporter writes them for each winding (the top's point inwards).
  std::string obj = write("cube_reversed_top.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
                                                   "vn 0 0 -1\nvn 0 -1 0\nvn 0 1 0\nvn -1 0 0\nvn 1 0 0\n"
                                                   "f 1//1 3//1 4//1\nf 1//1 4//1 2//1\nf 1//2 2//2 6//2\nf 1//2 6//2 5//2\n"
                                                   "f 3//3 7//3 8//3\nf 3//3 8//3 4//3\nf 1//4 5//4 7//4\nf 1//4 7//4 3//4\n"
                                                   "f 2//5 4//5 8//5\nf 2//5 8//5 6//5\nf 5//1 8//1 6//1\nf 5//1 7//1 8//1\n");
  std::string lights = write("cube_lights.json", kLightAboveCube);
  CliResult a = run("atlas " + obj + " -o " + dir + "/atlas.obj --res 64");
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.err.find("2 triangles were turned over"), std::string::npos) << a.err;
  CliResult b = run("bake " + obj + " -o " + dir + "/bake --res 64 --lights " + lights + " --quiet");
  ASSERT_EQ(b.status, 0) << b.err;
  for (const std::string& f : {dir + "/atlas.obj", dir + "/bake/scene.glb"}) {
    SCOPED_TRACE(f);
    const radatlas::Scene s = radatlas::importScene(f);
    ASSERT_EQ(s.objects.size(), 1u);
    const radatlas::Object& o = s.objects[0];
    ASSERT_EQ(o.triangles.size(), 12u);
    EXPECT_EQ(radatlas::prepareMesh(s).inconsistentEdges, 0u);
    const std::vector<glm::vec2>& uv = o.cornerLightmapUVs.empty() ? o.cornerUVs : o.cornerLightmapUVs;
    ASSERT_EQ(uv.size(), 36u);
    int positive = 0;
    for (size_t t = 0; t < 12; ++t) {
      EXPECT_TRUE(windsOutOfUnitCube(o, t)) << t;
      const glm::vec2 e1 = uv[3 * t + 1] - uv[3 * t], e2 = uv[3 * t + 2] - uv[3 * t];
      positive += e1.x * e2.y - e1.y * e2.x > 0.0f;
    }
    EXPECT_TRUE(positive == 0 || positive == 12) << positive << " of 12 UV triangles wind one way";
    // scene.glb carries the normals: the top's turned with its winding, so all point outwards.
    if (!o.cornerNormals.empty()) {
      ASSERT_EQ(o.cornerNormals.size(), 36u);
      for (size_t c = 0; c < 36; ++c) {
        const glm::vec3 p0 = o.positions[o.triangles[c / 3].x], p1 = o.positions[o.triangles[c / 3].y],
                        p2 = o.positions[o.triangles[c / 3].z];
        EXPECT_GT(glm::dot(o.cornerNormals[c], (p0 + p1 + p2) / 3.0f - glm::vec3(0.5f)), 0.0f) << c;
      }
    }
  }
  EXPECT_FALSE(radatlas::importScene(dir + "/bake/scene.glb").objects[0].cornerNormals.empty());
}

TEST(Cli, InsideOutPartIsWrittenTurnedOver) {
  // A unit cube wound inwards on every face, with outward normals (a mirrored part whose
  // exporter flipped the windings only): no edge is reversed, yet the bake would light its
  // inside. info counts it, atlas warns, and both outputs have every face wound outwards.
  const std::string dir = radatlas::test::tempDir();
  std::string obj = write("cube_inside_out.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
                                                 "vn 0 0 -1\nvn 0 -1 0\nvn 0 1 0\nvn -1 0 0\nvn 1 0 0\nvn 0 0 1\n"
                                                 "f 1//1 4//1 3//1\nf 1//1 2//1 4//1\nf 1//2 6//2 2//2\nf 1//2 5//2 6//2\n"
                                                 "f 3//3 8//3 7//3\nf 3//3 4//3 8//3\nf 1//4 7//4 5//4\nf 1//4 3//4 7//4\n"
                                                 "f 2//5 8//5 4//5\nf 2//5 6//5 8//5\nf 5//6 8//6 6//6\nf 5//6 7//6 8//6\n");
  CliResult i = run("--json info " + obj);
  ASSERT_EQ(i.status, 0) << i.err;
  const auto j = nlohmann::json::parse(i.out);
  EXPECT_EQ(j["inside_out_parts_turned"], 1);
  EXPECT_EQ(j["inside_out_parts"], 0);
  EXPECT_EQ(j["reoriented_triangles"], 12);
  EXPECT_EQ(j["inconsistent_edges"], 0);
  CliResult a = run("atlas " + obj + " -o " + dir + "/atlas.obj --res 64");
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.err.find("12 triangles of 1 closed part wound inwards"), std::string::npos) << a.err;
  EXPECT_EQ(a.err.find("reversed faces"), std::string::npos) << a.err;
  std::string lights = write("inside_out_lights.json", kLightAboveCube);
  CliResult b = run("bake " + obj + " -o " + dir + "/bake --res 64 --lights " + lights + " --quiet");
  ASSERT_EQ(b.status, 0) << b.err;
  for (const std::string& f : {dir + "/atlas.obj", dir + "/bake/scene.glb"}) {
    SCOPED_TRACE(f);
    const radatlas::Scene s = radatlas::importScene(f);
    ASSERT_EQ(s.objects.size(), 1u);
    const radatlas::Object& o = s.objects[0];
    ASSERT_EQ(o.triangles.size(), 12u);
    for (size_t t = 0; t < 12; ++t) EXPECT_TRUE(windsOutOfUnitCube(o, t)) << t;
    EXPECT_EQ(radatlas::prepareMesh(s).insideOutParts, 0u);
  }
}

TEST(Cli, InfoOfBuiltinScene) {
  CliResult r = run("info --json cornell");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["file"], "builtin:cornell");
  EXPECT_GT(j["triangles"].get<int>(), 20);
  EXPECT_GE(j["emissive_materials"].get<int>(), 1);
}

TEST(Cli, DevicesListsTheChosenDevice) {
  CliResult r = run("devices --json");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_FALSE(j["devices"].empty());
  int chosen = j["chosen"];
  EXPECT_GE(chosen, 0);
  EXPECT_TRUE(j["devices"][chosen]["chosen"].get<bool>());
  // A --device that names no device is a bad option (2, as bake says it), not a machine failure (3).
  CliResult bad = run("--device no-such-gpu-name devices");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("no-such-gpu-name"), std::string::npos) << bad.err;
  EXPECT_EQ(run("--device 999 devices").status, 2);
}

TEST(Cli, AtlasValidatesOnEitherBackEndWithTheSameBytes) {
  // Two quads at an angle and a small sphere-like fan: a few charts. --validate-on cpu, gpu and
  // auto (the CPU for a mesh this small) write the same OBJ and say where they validated.
  const std::string d = radatlas::test::tempDir();
  std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 2 0.5 0.5\n"
                    "f 1 2 3 4\nf 1 2 6 5\nf 2 7 3\nf 2 6 7\n";
  const std::string mesh = write("twoquads.obj", obj);
  std::string bytes[3];
  const char* modes[3] = {"cpu", "gpu", "auto"};
  for (int k = 0; k < 3; ++k) {
    const std::string out = d + "/a_" + modes[k] + ".obj";
    CliResult r = run("atlas " + mesh + " -o " + out + " --res 64 --quiet --report " + d + "/r.json --validate-on " +
                      modes[k]);
    ASSERT_EQ(r.status, 0) << r.err;
    std::ifstream f(out, std::ios::binary), rj(d + "/r.json");
    std::string text(std::istreambuf_iterator<char>(f), {});
    bytes[k] = text.substr(text.find("\no "));  // from the object, past the mtllib line that names the file
    const auto j = nlohmann::json::parse(rj);
    EXPECT_EQ(j["validation"], k == 1 ? "gpu" : "cpu") << modes[k];
  }
  EXPECT_EQ(bytes[0], bytes[1]);
  EXPECT_EQ(bytes[0], bytes[2]);
  CliResult bad = run("atlas " + mesh + " -o " + d + "/b.obj --validate-on tpu");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--validate-on"), std::string::npos) << bad.err;
}

TEST(Cli, AtlasGltfOfAMeshWithoutUvsIsValidAndReadsBack) {
  // An OBJ without vt: the glTF gets the lightmap UVs as TEXCOORD_1 and, since glTF's TEXCOORD_n
  // must start at 0, as TEXCOORD_0 too. The name holds '%', '#' and a space: the buffer's URI
  // is percent-encoded, so the file reads back (an unencoded "a%41 b#1.bin" read as "aA b").
  const std::string obj = write("plain.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n");
  const std::string dir = radatlas::test::tempDir();
  const std::string gltf = dir + "/a%41 b#1.gltf";
  CliResult a = run("atlas " + obj + " -o '" + gltf + "' --res 32 --quiet");
  ASSERT_EQ(a.status, 0) << a.err;
  std::ifstream f(gltf);
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["buffers"][0]["uri"], "a%2541%20b%231.bin");
  size_t prims = 0;
  for (const auto& m : j["meshes"])
    for (const auto& p : m["primitives"]) {
      ++prims;
      ASSERT_TRUE(p["attributes"].contains("TEXCOORD_1"));
      ASSERT_TRUE(p["attributes"].contains("TEXCOORD_0"));
      EXPECT_EQ(j["accessors"][p["attributes"]["TEXCOORD_0"].get<int>()]["count"],
                j["accessors"][p["attributes"]["TEXCOORD_1"].get<int>()]["count"]);
    }
  EXPECT_GT(prims, 0u);
  const radatlas::Scene back = radatlas::importScene(gltf);
  EXPECT_EQ(back.triangleCount(), 2u);
  CliResult g = run("atlas " + obj + " -o " + dir + "/b.glb --res 32 --quiet");
  ASSERT_EQ(g.status, 0) << g.err;
  CliResult i = run("--json info " + dir + "/b.glb");
  ASSERT_EQ(i.status, 0) << i.err;
  EXPECT_EQ(nlohmann::json::parse(i.out)["triangles"], 2);
}

TEST(Cli, ImportWarningsReachAtlasAndBakeOutputs) {
  // A material library that is not there: info said so, atlas and bake did not.
  const std::string obj = write("nomtl.obj", "mtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
  CliResult a = run("atlas " + obj + " -o " + radatlas::test::tempDir() + "/a.obj --res 32 --quiet");
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.err.find("material library 'missing.mtl' not found"), std::string::npos) << a.err;
  CliResult aj = run("--json atlas " + obj + " -o " + radatlas::test::tempDir() + "/a.obj --res 32");
  ASSERT_EQ(aj.status, 0) << aj.err;
  EXPECT_NE(nlohmann::json::parse(aj.out)["warnings"].dump().find("missing.mtl"), std::string::npos) << aj.out;
  const std::string dir = radatlas::test::tempDir() + "/bake";
  CliResult b = run("--json bake " + obj + " -o " + dir + " --res 32");
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(nlohmann::json::parse(b.out)["warnings"].dump().find("missing.mtl"), std::string::npos) << b.out;
  std::ifstream bj(dir + "/bake.json");
  EXPECT_NE(nlohmann::json::parse(bj)["warnings"].dump().find("missing.mtl"), std::string::npos);
}

TEST(Cli, ValuesPastTheFloatRangeAreRefusedBeforeTheWork) {
  // A square 1e10 across: its solve ended in a non-finite light group; 1e20 crashed the hemicube.
  const std::string big = write("big.obj", "v 0 0 0\nv 1e10 0 0\nv 0 1e10 0\nv 1e10 1e10 0\nf 1 2 3\nf 2 4 3\n");
  for (const std::string cmd : {"atlas " + big + " -o " + radatlas::test::tempDir() + "/a.obj --res 32",
                                "bake " + big + " -o " + radatlas::test::tempDir() + "/b --res 32"}) {
    CliResult r = run(cmd);
    EXPECT_EQ(r.status, 2) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find(big + ": the model is 1.41e+10 units across"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
  }
  // A light past what the solver's floats hold: named with its file and index before the bake.
  const std::string lights = write("hot.json", R"({"lights": [{"type": "point", "position": [0.3, 0.4, 0.3], "intensity": 1e38}]})");
  CliResult r = run("bake -o " + radatlas::test::tempDir() + "/c --res 32 --lights " + lights);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(lights + ": lights[0]: 'intensity' is beyond 1e15"), std::string::npos) << r.err;
}

TEST(Cli, OptionsThatWouldBeIgnoredAreRefused) {
  // Each was accepted and had no effect (no silent limits: say it, name the flag).
  const std::string dir = radatlas::test::tempDir();
  CliResult b = run("bake cornell -o " + dir + "/bake --res 32 --quiet");
  ASSERT_EQ(b.status, 0) << b.err;
  const std::pair<std::string, std::string> cases[] = {
      {"atlas cornell -o " + dir + "/a.obj --max-res 64", "--max-res needs --texels-per-unit"},
      {"atlas cornell -o " + dir + "/a.obj --no-tube-trial", "--no-tube-trial needs --texels-per-unit"},
      {"atlas cornell -o " + dir + "/a.obj --texels-per-unit 20 --no-row-cuts", "--no-row-cuts applies to a page of --res"},
      {"render " + dir + "/bake -o " + dir + "/r.png --res 64", "--res sets the quick bake of a scene"},
      {"render " + dir + "/bake -o " + dir + "/r.png --element-texels 4", "--element-texels sets the quick bake"},
      {"render " + dir + "/bake -o " + dir + "/r.png --weights default=1,default=2", "group 'default' is given twice"},
      {"render " + dir + "/bake -o " + dir + "/r.jpg", "render writes PNG images"},
  };
  for (const auto& [args, said] : cases) {
    CliResult r = run(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << args << ": " << r.err;
    EXPECT_NE(r.err.find(said), std::string::npos) << args << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/a.obj"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/r.png"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/r.jpg"));
}

}  // namespace
