// Scene::origin: models far from 0 (georeferenced buildings, plant coordinates) keep their shape
// through import and export in every format.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "radatlas/export.h"
#include "radatlas/io.h"
#include "support/far_box.h"
#include "support/test_support.h"

using namespace radatlas;

using farbox::Box;
using farbox::num;
using farbox::objText;

namespace {

std::string offText(const Box& b) {
  std::string s = "OFF\n8 12 0\n";
  for (const glm::dvec3& p : b.v) s += num(p.x) + " " + num(p.y) + " " + num(p.z) + "\n";
  for (const glm::uvec3& t : b.t) s += "3 " + std::to_string(t.x) + " " + std::to_string(t.y) + " " + std::to_string(t.z) + "\n";
  return s;
}

std::string plyText(const Box& b) {
  std::string s = "ply\nformat ascii 1.0\nelement vertex 8\nproperty double x\nproperty double y\nproperty double z\n"
                  "element face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (const glm::dvec3& p : b.v) s += num(p.x) + " " + num(p.y) + " " + num(p.z) + "\n";
  for (const glm::uvec3& t : b.t) s += "3 " + std::to_string(t.x) + " " + std::to_string(t.y) + " " + std::to_string(t.z) + "\n";
  return s;
}

std::string stlText(const Box& b) {
  std::string s = "solid box\n";
  for (const glm::uvec3& t : b.t) {
    s += "facet normal 0 0 0\nouter loop\n";
    for (int k = 0; k < 3; ++k) s += "vertex " + num(b.v[t[k]].x) + " " + num(b.v[t[k]].y) + " " + num(b.v[t[k]].z) + "\n";
    s += "endloop\nendfacet\n";
  }
  return s + "endsolid box\n";
}

Scene fromString(const std::string& name, const std::string& text) {
  ImportOptions o;
  o.readExternalFiles = false;
  return importSceneFromMemory(name, text.data(), text.size(), o);
}

// Every triangle of the scene, as world corners (origin + position).
std::vector<glm::dvec3> worldCorners(const Scene& s) {
  std::vector<glm::dvec3> c;
  for (const Object& o : s.objects)
    for (const glm::uvec3& t : o.triangles)
      for (int k = 0; k < 3; ++k) c.push_back(s.origin + glm::dvec3(o.positions[t[k]]));
  return c;
}

double area(const Scene& s) {
  double a = 0;
  for (const Object& o : s.objects)
    for (const glm::uvec3& t : o.triangles)
      a += 0.5 * glm::length(glm::cross(glm::dvec3(o.positions[t.y] - o.positions[t.x]), glm::dvec3(o.positions[t.z] - o.positions[t.x])));
  return a;
}

// Each world corner lies within tol of a box vertex, and the area is the box's.
void expectBox(const Scene& s, const Box& b, double tol) {
  const std::vector<glm::dvec3> c = worldCorners(s);
  ASSERT_EQ(c.size(), 36u);
  for (const glm::dvec3& p : c) {
    double best = 1e300;
    for (const glm::dvec3& q : b.v) best = std::min(best, glm::length(p - q));
    EXPECT_LE(best, tol);
  }
  EXPECT_NEAR(area(s), b.area(), 1e-4 * b.area());
}

}  // namespace

TEST(IoOrigin, FarModelsKeepTheirShapeInEveryTextFormat) {
  // x and y far (whole-unit origin from the first vertex), z near 0 (no origin on that axis).
  const Box b({300000.5, -4200000.25, 12.0});
  const struct {
    const char* name;
    std::string text;
  } files[] = {{"box.obj", objText(b)}, {"box.off", offText(b)}, {"box.ply", plyText(b)}, {"box.stl", stlText(b)}};
  for (const auto& f : files) {
    SCOPED_TRACE(f.name);
    const Scene s = fromString(f.name, f.text);
    EXPECT_EQ(s.origin, glm::dvec3(300001.0, -4200000.0, 0.0));  // round(300000.5) = 300001
    expectBox(s, b, 1e-6);
  }
  // Near 0 nothing moves: the origin stays 0 and positions are the file's floats.
  const Box nearBox({1.5, -2.25, 12.0});
  const Scene n = fromString("near.obj", objText(nearBox));
  EXPECT_EQ(n.origin, glm::dvec3(0.0));
  EXPECT_EQ(n.objects[0].positions[0], glm::vec3(1.5f, -2.25f, 12.0f));
}

TEST(IoOrigin, AnUnusedFirstVertexDoesNotMoveTheOrigin) {
  // A stray vertex far away before a model at 0 (unused by any face): the origin comes from the
  // first vertex a face uses, so the model keeps the precision it has at 0.
  const Box b({1.5, -2.25, 12.0});
  std::string obj = "v 4200000.5 0 0\n";
  for (const glm::dvec3& p : b.v) obj += "v " + num(p.x) + " " + num(p.y) + " " + num(p.z) + "\n";
  for (const glm::uvec3& t : b.t) obj += "f " + std::to_string(t.x + 2) + " " + std::to_string(t.y + 2) + " " + std::to_string(t.z + 2) + "\n";
  std::string off = "OFF\n9 12 0\n4200000.5 0 0\n";
  for (const glm::dvec3& p : b.v) off += num(p.x) + " " + num(p.y) + " " + num(p.z) + "\n";
  for (const glm::uvec3& t : b.t) off += "3 " + std::to_string(t.x + 1) + " " + std::to_string(t.y + 1) + " " + std::to_string(t.z + 1) + "\n";
  for (const auto& [name, text] : {std::pair<const char*, std::string>{"stray.obj", obj}, {"stray.off", off}}) {
    SCOPED_TRACE(name);
    const Scene s = fromString(name, text);
    EXPECT_EQ(s.origin, glm::dvec3(0.0));
    expectBox(s, b, 1e-6);
  }
}

TEST(IoOrigin, ExportsPutFarModelsBackInPlace) {
  const Box b({300000.5, -4200000.25, 12.0});
  const Scene s = fromString("box.obj", objText(b));
  const std::string dir = test::tempDir();
  ExportOptions eo;
  writeObj(dir + "/out.obj", s, eo);
  writeGltf(dir + "/out.glb", s, eo);
  writeGltf(dir + "/out.gltf", s, eo);
  for (const char* name : {"out.obj", "out.glb", "out.gltf"}) {
    SCOPED_TRACE(name);
    const Scene back = importScene(dir + "/" + name);
    expectBox(back, b, 1e-6);
  }
  // The OBJ text holds the world coordinates with the digits the model needs.
  std::ifstream f(dir + "/out.obj");
  std::string line;
  bool seen = false;
  while (std::getline(f, line))
    if (line.rfind("v ", 0) == 0) {
      double x, y, z;
      ASSERT_EQ(std::sscanf(line.c_str(), "v %lf %lf %lf", &x, &y, &z), 3) << line;
      double best = 1e300;
      for (const glm::dvec3& q : b.v) best = std::min(best, glm::length(glm::dvec3(x, y, z) - q));
      EXPECT_LE(best, 1e-6) << line;
      seen = true;
    }
  EXPECT_TRUE(seen);
}
