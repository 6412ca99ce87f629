// Scene::origin downstream of import: a model far from 0 prepares with every triangle and its
// lights file gives world positions.
#include <gtest/gtest.h>

#include <string>

#include "radatlas/io.h"
#include "radatlas/mesh.h"
#include "support/far_box.h"

using namespace radatlas;

namespace {

Scene farBox() {
  const std::string text = farbox::objText(farbox::Box({300000.5, -4200000.25, 12.0}));
  ImportOptions o;
  o.readExternalFiles = false;
  return importSceneFromMemory("box.obj", text.data(), text.size(), o);
}

}  // namespace

TEST(MeshOrigin, FarModelKeepsEveryTriangle) {
  // In world floats (a step of 0.5 at 4.2e6) the 0.02-unit box would be 12 degenerate triangles.
  const PreparedMesh pm = prepareMesh(farBox());
  EXPECT_EQ(pm.triangles.size(), 12u);
  EXPECT_TRUE(pm.removed.empty());
  const MeshInfo info = analyzeScene(farBox());
  EXPECT_EQ(info.degenerateTriangles, 0u);
  EXPECT_NEAR(info.boundsMax.x - info.boundsMin.x, 0.02, 1e-6);
}
