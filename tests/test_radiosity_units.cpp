// Solve units: scenes of triangles far smaller than the element size are clustered, so the
// element budget bounds hemicubes and rows, not triangles; and a scene with nothing emitting
// skips the form-factor work.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "radatlas/radiosity.h"
#include "support/test_support.h"
#include "test_radiosity_builder.h"

using namespace radatlas;
using namespace radatlas::test;

namespace {

// A planar face p0 + s*ex + t*ey (s, t in [0,1]) as an n x n grid of quads (2 n^2 triangles),
// counter-clockwise seen from the side cross(ex, ey) points to.
void gridFace(Builder& b, glm::vec3 p0, glm::vec3 ex, glm::vec3 ey, int n, uint32_t mat) {
  b.surfaceTriangles.emplace_back();
  std::vector<uint32_t> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v.push_back(b.vertex(p0 + ex * (float(i) / n) + ey * (float(j) / n)));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = v[j * (n + 1) + i], c = v[(j + 1) * (n + 1) + i + 1];
      b.tri(a, v[j * (n + 1) + i + 1], c, mat);
      b.tri(a, c, v[(j + 1) * (n + 1) + i], mat);
    }
}

// Closed unit box, inward normals, each face an n x n grid.
void gridBox(Builder& b, int n, uint32_t mat) {
  const glm::vec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1), O(0);
  gridFace(b, O, X, Y, n, mat);          // z = 0, normal +z
  gridFace(b, Z, Y, X, n, mat);          // z = 1, normal -z
  gridFace(b, O, Z, X, n, mat);          // y = 0, normal +y
  gridFace(b, Y, X, Z, n, mat);          // y = 1, normal -y
  gridFace(b, O, Y, Z, n, mat);          // x = 0, normal +x
  gridFace(b, X, Z, Y, n, mat);          // x = 1, normal -x
}

}  // namespace

TEST(RadiosityUnits, TinyTrianglesAreClusteredAndTheFurnaceHolds) {
  Builder b;
  const float Le = 1.0f, rho = 0.6f;
  gridBox(b, 40, b.material(glm::vec3(rho), glm::vec3(Le)));   // 19,200 triangles
  RadiosityOptions o;
  o.elementBudget = 2000;        // the uniform level gets 2000 / 16 = 125 units
  o.hemicubeResolution = 64;
  const RadiosityResult r = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  EXPECT_EQ(r.report.elements, b.mesh.triangles.size());   // every triangle keeps its element
  EXPECT_LE(r.report.units, 125u);
  EXPECT_GE(r.report.units, 6u);
  EXPECT_EQ(r.report.hemicubes, r.report.units);          // one hemicube per unit, not per triangle
  const double want = M_PI * Le / (1 - rho);
  for (const glm::vec3& B : r.groups[0].elementRadiosity) EXPECT_NEAR(B.x, want, 0.01 * want);
  for (const glm::vec3& H : r.groups[0].cornerIrradiance) EXPECT_NEAR(H.y, want, 0.01 * want);
  // The indirect part excludes the first gather from emitters: H - pi Le = rho/(1-rho) pi Le.
  const double indirect = want - M_PI * Le;
  for (const glm::vec3& I : r.groups[0].cornerIndirect) EXPECT_NEAR(I.z, indirect, 0.02 * want);
  test::expectNoValidationMessages();
}

TEST(RadiosityUnits, ClusteredSolveIsDeterministic) {
  Builder b;
  gridBox(b, 24, b.material(glm::vec3(0.5f), glm::vec3(0.0f)));
  b.quad({0.4f, 0.4f, 0.999f}, {0.4f, 0.6f, 0.999f}, {0.6f, 0.6f, 0.999f}, {0.6f, 0.4f, 0.999f},
         b.material(glm::vec3(0.0f), glm::vec3(5.0f)));   // a light panel under the ceiling, facing down
  RadiosityOptions o;
  o.elementBudget = 1600;
  o.hemicubeResolution = 32;
  const RadiosityResult a = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  const RadiosityResult c = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  ASSERT_EQ(a.groups[0].cornerIrradiance.size(), c.groups[0].cornerIrradiance.size());
  EXPECT_EQ(0, std::memcmp(a.groups[0].cornerIrradiance.data(), c.groups[0].cornerIrradiance.data(),
                           a.groups[0].cornerIrradiance.size() * sizeof(glm::vec3)));
  EXPECT_LT(a.report.units, a.report.elements);
  test::expectNoValidationMessages();
}

TEST(RadiosityUnits, NothingEmittingSkipsFormFactorsWithAWarning) {
  Builder b;
  b.box(1.0f, b.material(glm::vec3(0.7f)));
  RadiosityOptions o;
  o.maxElementSize = 0.25f;
  const RadiosityResult r = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  EXPECT_EQ(r.report.hemicubes, 0u);
  ASSERT_EQ(r.groups.size(), 1u);
  for (const glm::vec3& H : r.groups[0].cornerIrradiance) EXPECT_EQ(H, glm::vec3(0));
  ASSERT_EQ(r.report.warnings.size(), 1u);
  EXPECT_NE(r.report.warnings[0].find("no emitting"), std::string::npos) << r.report.warnings[0];
  test::expectNoValidationMessages();
}
