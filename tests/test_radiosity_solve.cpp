// Radiosity solver: furnace, bounces, energy, light-group linearity, GPU/CPU agreement,
// determinism, direct light from punctual lights, hard shadows, lights file, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>

#include "radatlas/io.h"
#include "radiosity/internal.h"
#include "support/test_support.h"
#include "test_radiosity_builder.h"

using namespace radatlas;
using namespace radatlas::rad;
using radatlas::test::Builder;

namespace {

RadiosityOptions fast() {
  RadiosityOptions o;   // defaults, with elements coarse enough for a quick test
  o.maxElementSize = 0.5f;
  return o;
}

float maxAbs(const std::vector<glm::vec3>& v) {
  float m = 0;
  for (const glm::vec3& x : v) m = std::max({m, std::abs(x.x), std::abs(x.y), std::abs(x.z)});
  return m;
}

void print(const char* what, const RadiosityResult& r) {
  const RadiosityReport& p = r.report;
  std::printf("  %s: %zu elements (%zu refined), %zu hemicubes, %zu iterations, residual %.2e, F entries %zu,"
              " elements %.2fs ff %.2fs solve %.2fs direct %.2fs total %.2fs, %.3g hemicube px/s\n",
              what, p.elements, p.refinedElements, p.hemicubes, p.iterations,
              p.residuals.empty() ? 0.0 : p.residuals.back(), p.formFactorEntries, p.secondsElements,
              p.secondsFormFactors, p.secondsSolve, p.secondsDirect, p.secondsTotal, p.hemicubePixelsPerSecond);
}

// World corner k of result element e.
glm::dvec3 cornerPos(const PreparedMesh& mesh, const Element& el, int k) {
  return glm::dvec3(baryToWorld(mesh, el.triangle, el.bary[k]));
}

// Linear interpolation of element e's corner values at a point P of its plane (double precision).
double valueAt(const PreparedMesh& mesh, const RadiosityResult& r, size_t e, glm::dvec3 P) {
  const Element& el = r.elements[e];
  const glm::dvec3 a = cornerPos(mesh, el, 0), b = cornerPos(mesh, el, 1), c = cornerPos(mesh, el, 2);
  const glm::dvec3 n = glm::cross(b - a, c - a);
  const double nn = glm::dot(n, n);
  const double wb = glm::dot(glm::cross(P - a, c - a), n) / nn, wc = glm::dot(glm::cross(b - a, P - a), n) / nn;
  const auto& H = r.groups[0].cornerIrradiance;
  return (1 - wb - wc) * H[3 * e].x + wb * H[3 * e + 1].x + wc * H[3 * e + 2].x;
}

// True when P lies strictly inside (not at an end of) an edge of one of the elements `among`.
bool insideAnEdge(const PreparedMesh& mesh, const RadiosityResult& r, const std::vector<size_t>& among, glm::dvec3 P) {
  for (size_t f : among)
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 A = cornerPos(mesh, r.elements[f], k), B = cornerPos(mesh, r.elements[f], (k + 1) % 3);
      const double L = glm::length(B - A), t = glm::dot(P - A, B - A) / (L * L);
      if (t > 1e-6 && t < 1 - 1e-6 && glm::length(A + t * (B - A) - P) < 1e-6 * L) return true;
    }
  return false;
}

}  // namespace

TEST(RadiosityFurnace, ClosedBoxConvergesToEOverOneMinusRho) {
  Builder b;
  const float Le = 1.0f, rho = 0.6f;
  b.box(1.0f, b.material(glm::vec3(rho), glm::vec3(Le)));
  const RadiosityResult r = solveRadiosity(test::gpu(), b.scene, b.mesh, fast());
  ASSERT_EQ(r.groups.size(), 1u);
  const double E = M_PI * Le, want = E / (1 - rho);
  for (const glm::vec3& B : r.groups[0].elementRadiosity) EXPECT_NEAR(B.x, want, 0.005 * want);
  // Corners carry the incident irradiance: H = B = E/(1-rho) in a closed uniform box.
  for (const glm::vec3& H : r.groups[0].cornerIrradiance) EXPECT_NEAR(H.y, want, 0.005 * want);
  EXPECT_LT(r.report.residuals.back(), RadiosityOptions{}.tolerance);
  EXPECT_EQ(r.report.residuals.size(), r.report.iterations);
  for (size_t k = 1; k < r.report.residuals.size(); ++k) EXPECT_LT(r.report.residuals[k], r.report.residuals[k - 1]);
  // Energy: what is emitted is absorbed (closed box), up to the unshot residual.
  double emitted = 0, absorbed = 0;
  ElementSet set = buildElements(b.mesh, fast().maxElementSize);
  ASSERT_EQ(set.size(), r.elements.size());
  for (size_t i = 0; i < set.size(); ++i) {
    emitted += set.area[i] * E;
    const double H = (r.groups[0].elementRadiosity[i].x - E) / rho;
    absorbed += set.area[i] * (1 - rho) * H + set.area[i] * 0.0;
  }
  // Emitters absorb (1-rho) of what reaches them and emit E: balance is emitted = absorbed.
  EXPECT_NEAR(absorbed, emitted, 0.005 * emitted);
  test::expectNoValidationMessages();
}

TEST(RadiosityFurnace, BouncesFollowTheGeometricSeries) {
  // The option `bounces` stops after n gathering iterations: B = E (1 - rho^(n+1)) / (1 - rho).
  Builder b;
  const float Le = 1.0f, rho = 0.5f;
  b.box(1.0f, b.material(glm::vec3(rho), glm::vec3(Le)));
  RadiosityOptions o = fast();
  o.bounces = 3;
  const RadiosityResult r = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  EXPECT_EQ(r.report.iterations, 3u);
  const double E = M_PI * Le;
  for (const glm::vec3& B : r.groups[0].elementRadiosity)
    EXPECT_NEAR(B.z, E * (1 - std::pow(rho, 4)) / (1 - rho), 0.005 * E);
  // The same rows through the solver alone, GPU and CPU, for n = 1, 2, 5.
  ElementSet set = buildElements(b.mesh, o.maxElementSize);
  std::vector<uint32_t> all(set.size());
  std::iota(all.begin(), all.end(), 0u);
  HemicubeParams p;
  p.eyeOffset = 1.7e-5f;
  p.nearPlane = 3.5e-5f;
  p.farPlane = 7;
  GpuHemicubes gh(test::gpu(), set, p);
  const FormFactorRows F = gh.rows(all);
  std::vector<GroupInput> in(1);
  in[0].exitance.assign(set.size(), glm::vec3(float(E)));
  in[0].direct.assign(set.size(), glm::vec3(0));
  const std::vector<glm::vec3> rhos(set.size(), glm::vec3(rho));
  for (uint32_t n : {1u, 2u, 5u})
    for (gpu::Context* ctx : {&test::gpu(), static_cast<gpu::Context*>(nullptr)}) {
      const JacobiResult J = solveJacobi(ctx, F, rhos, set.area, in, 1e-3, n, 100);
      EXPECT_EQ(J.iterations, n);
      const double want = E * (1 - std::pow(rho, n + 1)) / (1 - rho);
      for (const glm::vec3& B : J.B[0]) EXPECT_NEAR(B.x, want, 0.005 * want) << n << " bounces";
      // Residual after n iterations: the last bounce's power over the initial, rho^n.
      EXPECT_NEAR(J.residuals.back(), std::pow(rho, n), 0.005 * std::pow(rho, n));
    }
  test::expectNoValidationMessages();
}

TEST(RadiosityFurnace, AmbientTermCompletesTruncatedBounces) {
  // Cohen's ambient term after n bounces adds the light not yet propagated: in a closed uniform
  // box, E rho^(n+1) / (1 - rho) to B, which then equals the converged E / (1 - rho). Half of it
  // (ambient = 0.5) adds half; without it B stays at the geometric series' partial sum.
  Builder b;
  const float Le = 1.0f, rho = 0.5f;
  b.box(1.0f, b.material(glm::vec3(rho), glm::vec3(Le)));
  const double E = M_PI * Le, full = E / (1 - rho);
  for (uint32_t n : {1u, 3u}) {
    const double partial = E * (1 - std::pow(rho, n + 1)) / (1 - rho);
    for (float ambient : {0.0f, 0.5f, 1.0f}) {
      RadiosityOptions o = fast();
      o.bounces = n;
      o.ambient = ambient;
      const RadiosityResult r = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
      const double want = partial + ambient * (full - partial);
      for (const glm::vec3& B : r.groups[0].elementRadiosity)
        EXPECT_NEAR(B.x, want, 0.005 * full) << n << " bounces, ambient " << ambient;
    }
  }
  test::expectNoValidationMessages();
}

TEST(RadiosityFurnace, GpuAndCpuSolversAgreeAndAreDeterministic) {
  Builder b;
  b.box(1.0f, b.material(glm::vec3(0.7f, 0.5f, 0.3f)));
  b.quad({0.3f, 0.3f, 0.999f}, {0.3f, 0.7f, 0.999f}, {0.7f, 0.7f, 0.999f}, {0.7f, 0.3f, 0.999f},
         b.material(glm::vec3(0.0f), glm::vec3(5.0f)));
  RadiosityOptions o = fast();
  o.pickVisibilityByDevice = false;   // the raster back end, even on lavapipe
  o.pickSolverByDevice = false;       // and the GPU solver
  o.refinePasses = 0;                 // the same elements for every back end
  const RadiosityResult g1 = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  EXPECT_EQ(g1.report.visibility, "gpu raster");
  EXPECT_EQ(g1.report.solver, "gpu jacobi");
  print("gpu", g1);
  const RadiosityResult g2 = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  ASSERT_EQ(g1.elements.size(), g2.elements.size());
  EXPECT_EQ(0, std::memcmp(g1.groups[0].cornerIrradiance.data(), g2.groups[0].cornerIrradiance.data(),
                           g1.groups[0].cornerIrradiance.size() * sizeof(glm::vec3)));
  EXPECT_EQ(g1.report.residuals, g2.report.residuals);
  o.useGpuSolver = false;
  const RadiosityResult c = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  print("cpu solver", c);
  ASSERT_EQ(c.elements.size(), g1.elements.size());
  const float m = maxAbs(g1.groups[0].elementRadiosity);
  for (size_t i = 0; i < c.elements.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c.groups[0].elementRadiosity[i][k], g1.groups[0].elementRadiosity[i][k], 1e-5 * m);
  // And Embree visibility instead of the raster: the same solution up to aliasing.
  o.useGpuSolver = true;
  o.useGpuVisibility = false;
  const RadiosityResult e = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  print("embree", e);
  EXPECT_EQ(e.report.visibility, "embree rays");
  ASSERT_EQ(e.elements.size(), g1.elements.size());
  ElementSet set = buildElements(b.mesh, o.maxElementSize);
  double se = 0, sg = 0, worst = 0;
  for (size_t i = 0; i < set.size(); ++i) {
    const double x = e.groups[0].elementRadiosity[i].x, y = g1.groups[0].elementRadiosity[i].x;
    se += set.area[i] * x;
    sg += set.area[i] * y;
    worst = std::max(worst, std::abs(x - y) / std::max(y, 1e-3));
  }
  EXPECT_NEAR(se, sg, 0.005 * sg);   // total reflected power
  EXPECT_LT(worst, 0.03);            // per element, up to aliasing of the two samplings
  test::expectNoValidationMessages();
}

TEST(RadiosityGroups, GroupsAddUpToTheAllLitSolution) {
  // An open box (no lid) with two emitters in groups "a" and "b", a point light in "lamp", a
  // sky; solved by groups, and again with everything in "default".
  auto build = [](bool grouped) {
    Builder b;
    const uint32_t wall = b.material(glm::vec3(0.6f, 0.5f, 0.4f));
    const float s = 1.0f;
    b.quad({0, 0, 0}, {s, 0, 0}, {s, s, 0}, {0, s, 0}, wall);
    b.quad({0, 0, 0}, {0, 0, s}, {s, 0, s}, {s, 0, 0}, wall);
    b.quad({0, 0, 0}, {0, s, 0}, {0, s, s}, {0, 0, s}, wall);
    b.quad({0.2f, 0.2f, 0.001f}, {0.4f, 0.2f, 0.001f}, {0.4f, 0.4f, 0.001f}, {0.2f, 0.4f, 0.001f},
           b.material(glm::vec3(0.2f), glm::vec3(3, 2, 1), grouped ? "a" : "default"));
    b.quad({0.001f, 0.6f, 0.6f}, {0.001f, 0.8f, 0.6f}, {0.001f, 0.8f, 0.8f}, {0.001f, 0.6f, 0.8f},
           b.material(glm::vec3(0.2f), glm::vec3(1, 2, 3), grouped ? "b" : "default"));
    Light l;
    l.type = Light::Type::Point;
    l.position = {0.7f, 0.7f, 0.7f};
    l.intensity = 0.5f;
    l.group = grouped ? "lamp" : "default";
    b.scene.lights.push_back(l);
    return b;
  };
  Builder g = build(true), a = build(false);
  const RadiosityOptions o = fast();
  const RadiosityResult rg = solveRadiosity(test::gpu(), g.scene, g.mesh, o);
  const RadiosityResult ra = solveRadiosity(test::gpu(), a.scene, a.mesh, o);
  ASSERT_EQ(rg.groups.size(), 3u);
  EXPECT_EQ(rg.groups[0].name, "a");
  EXPECT_EQ(rg.groups[1].name, "b");
  EXPECT_EQ(rg.groups[2].name, "lamp");
  ASSERT_EQ(ra.groups.size(), 1u);
  ASSERT_EQ(rg.elements.size(), ra.elements.size());
  EXPECT_EQ(rg.report.iterations, ra.report.iterations);
  const float mB = maxAbs(ra.groups[0].elementRadiosity), mH = maxAbs(ra.groups[0].cornerIrradiance);
  for (size_t i = 0; i < ra.groups[0].elementRadiosity.size(); ++i) {
    const glm::vec3 sum = rg.groups[0].elementRadiosity[i] + rg.groups[1].elementRadiosity[i] + rg.groups[2].elementRadiosity[i];
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(sum[k], ra.groups[0].elementRadiosity[i][k], 1e-4 * mB) << i;
  }
  for (size_t c = 0; c < ra.groups[0].cornerIrradiance.size(); ++c) {
    const glm::vec3 sum = rg.groups[0].cornerIrradiance[c] + rg.groups[1].cornerIrradiance[c] + rg.groups[2].cornerIrradiance[c];
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(sum[k], ra.groups[0].cornerIrradiance[c][k], 1e-4 * mH) << c;
  }
  EXPECT_NEAR(rg.groups[0].emittedPower + rg.groups[1].emittedPower + rg.groups[2].emittedPower,
              ra.groups[0].emittedPower, 1e-4 * ra.groups[0].emittedPower);
  test::expectNoValidationMessages();
}

TEST(RadiosityGroups, SkyIsItsOwnGroupAndLightsAnOpenPlane) {
  Builder b;
  b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, b.material(glm::vec3(0.5f)));
  b.scene.sky = glm::vec3(0.25f, 0.5f, 1.0f);
  const RadiosityResult r = solveRadiosity(test::gpu(), b.scene, b.mesh, fast());
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].name, "sky");
  // A lone plane sees the whole sky: H = pi * L_sky.
  for (const glm::vec3& H : r.groups[0].cornerIrradiance) {
    EXPECT_NEAR(H.x, M_PI * 0.25, 1e-4);
    EXPECT_NEAR(H.z, M_PI * 1.0, 4e-4);
  }
  test::expectNoValidationMessages();
}

TEST(RadiosityGroups, GlassLetsSkyAndSunThrough) {
  // A floor under a 10 x 10 pane at height 0.5, sky 1 and a sun of 2 lux from straight above.
  // An opaque pane shades the floor; a pane under kSeeThroughOpacity (glass) lets both through
  // whole, as if it were not there, on both visibility back ends. It was opaque at any opacity.
  for (const bool gpuVis : {true, false}) {
    for (const float opacity : {1.0f, 0.2f}) {
      Builder b;
      b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, b.material(glm::vec3(0.5f)));
      const uint32_t glass = b.material(glm::vec3(0.5f));
      b.scene.materials[glass].opacity = opacity;
      // Facing the sky: the floor sees its back, which blocks and reflects nothing (its front,
      // facing down, would bounce the sky below the horizon back to the floor).
      b.quad({-5, -5, 0.5f}, {5, -5, 0.5f}, {5, 5, 0.5f}, {-5, 5, 0.5f}, glass);
      b.scene.sky = glm::vec3(1.0f);
      Light sun;
      sun.type = Light::Type::Directional;
      sun.direction = {0, 0, -1};
      sun.intensity = 2.0f;
      sun.group = "sun";
      b.scene.lights = {sun};
      RadiosityOptions o = fast();
      o.useGpuVisibility = gpuVis;
      o.pickVisibilityByDevice = false;
      const RadiosityResult r = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
      ASSERT_EQ(r.groups.size(), 2u);
      const auto& skyGroup = r.groups[r.groups[0].name == "sky" ? 0 : 1];
      const auto& sunGroup = r.groups[r.groups[0].name == "sun" ? 0 : 1];
      for (size_t e = 0; e < r.elements.size(); ++e) {
        if (b.mesh.triangleMaterial[r.elements[e].triangle] != 0) continue;  // the floor's corners
        for (int k = 0; k < 3; ++k) {
          const float Hsky = skyGroup.cornerIrradiance[3 * e + k].x, Hsun = sunGroup.cornerIrradiance[3 * e + k].x;
          if (opacity < kSeeThroughOpacity) {
            EXPECT_NEAR(Hsky, M_PI, 4e-3) << gpuVis << " " << e;
            EXPECT_NEAR(Hsun, 2.0, 1e-4) << gpuVis << " " << e;
          } else {
            EXPECT_LT(Hsky, 0.1f * M_PI) << gpuVis << " " << e;  // the pane hides all but ~1% of the sky
            EXPECT_LT(Hsun, 0.01f) << gpuVis << " " << e;
          }
        }
      }
    }
  }
  test::expectNoValidationMessages();
}

TEST(RadiosityDirect, PointSpotAndDirectionalOnAPlaneAreExactAtCorners) {
  Builder b;
  b.quad({-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, b.material(glm::vec3(0.5f)));
  Light p;
  p.type = Light::Type::Point;
  p.position = {0.2f, -0.1f, 0.8f};
  p.intensity = 2.0f;
  p.color = {1, 0.5f, 0.25f};
  p.group = "point";
  Light s;
  s.type = Light::Type::Spot;
  s.position = {0, 0, 1};
  s.direction = {0, 0, -1};
  s.intensity = 3.0f;
  s.innerConeAngle = 0.3f;
  s.outerConeAngle = 0.6f;
  s.group = "spot";
  Light d;
  d.type = Light::Type::Directional;
  d.direction = glm::normalize(glm::vec3(1, 0, -2));
  d.intensity = 4.0f;
  d.group = "sun";
  b.scene.lights = {p, s, d};
  RadiosityOptions o = fast();
  const RadiosityResult r = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  ASSERT_EQ(r.groups.size(), 3u);   // point, spot, sun
  for (size_t e = 0; e < r.elements.size(); ++e)
    for (int k = 0; k < 3; ++k) {
      const Element& el = r.elements[e];
      const glm::vec3 P = baryToWorld(b.mesh, el.triangle, el.bary[k]);
      const glm::vec3 Lp = p.position - P;
      const float dp = glm::length(Lp);
      const glm::vec3 wantP = p.color * p.intensity * (Lp.z / dp) / (dp * dp);
      const glm::vec3 Ls = s.position - P;
      const float ds = glm::length(Ls);
      const float cd = glm::dot(s.direction, -Ls / ds);
      const float t = std::clamp((cd - std::cos(0.6f)) / (std::cos(0.3f) - std::cos(0.6f)), 0.0f, 1.0f);
      const float wantS = s.intensity * (Ls.z / ds) / (ds * ds) * t * t;
      const float wantD = d.intensity * glm::dot(glm::vec3(0, 0, 1), -d.direction);
      const glm::vec3 gotP = r.groups[0].cornerIrradiance[3 * e + k];
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(gotP[c], wantP[c], 1e-4f * std::max(1.0f, wantP[c]));
      EXPECT_NEAR(r.groups[1].cornerIrradiance[3 * e + k].x, wantS, 1e-4f * std::max(1.0f, wantS));
      EXPECT_NEAR(r.groups[2].cornerIrradiance[3 * e + k].x, wantD, 1e-4f * wantD);
    }
  test::expectNoValidationMessages();
}

TEST(RadiosityDirect, HardShadowIsSharpAndRefined) {
  // A floor, a black occluder square above it facing up (it reflects nothing), a point light
  // straight above: the shadow is the occluder's projection, scaled 2x. Its border (+-0.54) lies
  // off the elements' dyadic lattice: a border exactly on element edges (+-0.5, with a 0.25
  // occluder) needs no refinement once corners are lit from inside their element.
  Builder b;
  b.quad({-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}, b.material(glm::vec3(0.5f)));
  b.quad({-0.27f, -0.27f, 1}, {0.27f, -0.27f, 1}, {0.27f, 0.27f, 1}, {-0.27f, 0.27f, 1}, b.material(glm::vec3(0.0f)));
  Light p;
  p.position = {0, 0, 2};
  p.intensity = 4.0f;
  b.scene.lights = {p};
  RadiosityOptions o;
  o.maxElementSize = 1.0f;
  const RadiosityResult r = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  ASSERT_GT(r.report.refinedElements, 0u);
  size_t inside = 0, outside = 0, fine = 0;
  ElementSet base = buildElements(b.mesh, o.maxElementSize);
  std::vector<size_t> floor;
  for (size_t e = 0; e < r.elements.size(); ++e)
    if (r.elements[e].triangle < 2) floor.push_back(e);
  for (size_t e = 0; e < r.elements.size(); ++e) {
    const Element& el = r.elements[e];
    if (el.triangle >= 2) continue;
    const glm::vec3 c0 = baryToWorld(b.mesh, el.triangle, el.bary[0]), c1 = baryToWorld(b.mesh, el.triangle, el.bary[1]);
    if (glm::length(c1 - c0) < 0.3f) ++fine;
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 P = baryToWorld(b.mesh, el.triangle, el.bary[k]);
      const float H = r.groups[0].cornerIrradiance[3 * e + k].x;
      if (std::max(std::abs(P.x), std::abs(P.y)) < 0.52f) {
        EXPECT_EQ(H, 0.0f) << P.x << "," << P.y;   // umbra: no light at all (the occluder is black)
        ++inside;
      } else if (std::max(std::abs(P.x), std::abs(P.y)) > 0.56f && !insideAnEdge(b.mesh, r, floor, glm::dvec3(P))) {
        // Exact where the corner is a true vertex; a hanging vertex takes its coarse
        // neighbour's edge interpolation instead (RadiosityContinuity checks that).
        const glm::vec3 L = p.position - P;
        const float d = glm::length(L), want = p.intensity * (L.z / d) / (d * d);
        EXPECT_NEAR(H, want, 1e-4f * want);
        ++outside;
      }
    }
  }
  EXPECT_GT(inside, 0u);
  EXPECT_GT(outside, 0u);
  EXPECT_GT(fine, 0u);   // shadow-border elements were split below the base size
  EXPECT_GT(r.elements.size(), base.size());
  test::expectNoValidationMessages();
}

TEST(RadiosityContinuity, RefinedPlaneIsContinuousAcrossEveryEdge) {
  // The hard-shadow scene: shadow refinement leaves elements of several levels side by side on
  // the floor, across both of its prepared triangles. Every shared stretch of edge must get the
  // same linear interpolation from both sides, or the lightmap shows saw-tooth seams.
  Builder b;
  b.quad({-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}, b.material(glm::vec3(0.5f)));
  b.quad({-0.25f, -0.25f, 1}, {0.25f, -0.25f, 1}, {0.25f, 0.25f, 1}, {-0.25f, 0.25f, 1}, b.material(glm::vec3(0.0f)));
  Light p;
  p.position = {0.1f, 0.05f, 2};
  p.intensity = 4.0f;
  b.scene.lights = {p};
  RadiosityOptions o;
  o.maxElementSize = 1.0f;
  o.shadowRefineLevels = 4;
  const RadiosityResult r = solveRadiosity(test::gpu(), b.scene, b.mesh, o);
  std::vector<size_t> floor;
  for (size_t e = 0; e < r.elements.size(); ++e)
    if (r.elements[e].triangle < 2) floor.push_back(e);
  size_t hanging = 0, shared = 0;
  uint8_t levels[64] = {};
  for (size_t e : floor) {
    const glm::dvec3 c0 = cornerPos(b.mesh, r.elements[e], 0), c1 = cornerPos(b.mesh, r.elements[e], 1);
    levels[std::min<int>(63, int(std::lround(std::log2(4.0 / glm::length(c1 - c0)))))] = 1;
    for (int k = 0; k < 3; ++k)
      if (insideAnEdge(b.mesh, r, floor, cornerPos(b.mesh, r.elements[e], k))) ++hanging;
  }
  ASSERT_GT(hanging, 10u);   // the scene does exercise T-vertices
  ASSERT_GE(std::accumulate(levels, levels + 64, 0), 3);
  const auto& H = r.groups[0].cornerIrradiance;
  for (size_t e : floor)
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 A = cornerPos(b.mesh, r.elements[e], k), B = cornerPos(b.mesh, r.elements[e], (k + 1) % 3);
      const double L = glm::length(B - A);
      const glm::dvec3 u = (B - A) / L;
      for (size_t f : floor) {
        if (f == e) continue;
        for (int j = 0; j < 3; ++j) {
          const glm::dvec3 C = cornerPos(b.mesh, r.elements[f], j), D = cornerPos(b.mesh, r.elements[f], (j + 1) % 3);
          const double tc = glm::dot(C - A, u), td = glm::dot(D - A, u);
          if (glm::length(A + tc * u - C) > 1e-6 * L || glm::length(A + td * u - D) > 1e-6 * L) continue;
          const double lo = std::max(0.0, std::min(tc, td)), hi = std::min(L, std::max(tc, td));
          if (hi - lo <= 1e-6 * L) continue;
          ++shared;
          const double scale = std::max({double(H[3 * e + k].x), double(H[3 * e + (k + 1) % 3].x),
                                         double(H[3 * f + j].x), double(H[3 * f + (j + 1) % 3].x), 1e-30});
          for (double t : {lo, hi}) {
            const glm::dvec3 P = A + t * u;
            EXPECT_NEAR(valueAt(b.mesh, r, e, P), valueAt(b.mesh, r, f, P), 1e-6 * scale)
                << "elements " << e << " and " << f << " at " << P.x << "," << P.y;
          }
        }
      }
    }
  EXPECT_GT(shared, floor.size());
  test::expectNoValidationMessages();
}

TEST(RadiosityLights, FileParsesAndErrorsNameTheProblem) {
  const std::string dir = test::tempDir();
  const std::string good = dir + "/lights.json";
  std::ofstream(good) << R"({"sky": [0.1, 0.2, 0.3], "lights": [
    {"type": "point", "name": "bulb", "position": [1, 2, 3], "color": [1, 0.9, 0.8], "intensity": 10, "group": "lamps"},
    {"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0], "power": 100,
     "innerConeDegrees": 10, "outerConeDegrees": 30, "range": 20},
    {"type": "directional", "direction": [0, -1, -1], "intensity": 2.5, "group": "sun"}]})";
  Scene s;
  loadLightsFile(good, s);
  ASSERT_EQ(s.lights.size(), 3u);
  EXPECT_EQ(s.lights[0].type, Light::Type::Point);
  EXPECT_EQ(s.lights[0].name, "bulb");
  EXPECT_EQ(s.lights[0].group, "lamps");
  EXPECT_FLOAT_EQ(s.lights[0].intensity, 10.0f);
  EXPECT_EQ(s.lights[1].type, Light::Type::Spot);
  EXPECT_NEAR(s.lights[1].intensity, 100.0 / (4 * M_PI), 1e-5);
  EXPECT_NEAR(s.lights[1].outerConeAngle, 30 * M_PI / 180, 1e-6);
  EXPECT_EQ(s.lights[1].group, "default");
  EXPECT_NEAR(glm::length(s.lights[2].direction), 1.0f, 1e-6f);
  EXPECT_FLOAT_EQ(s.sky.y, 0.2f);
  EXPECT_EQ(lightGroups(s), (std::vector<std::string>{"default", "lamps", "sky", "sun"}));

  auto error = [&](const std::string& text) {
    const std::string path = dir + "/bad.json";
    std::ofstream(path) << text;
    Scene t;
    try {
      loadLightsFile(path, t);
    } catch (const Error& e) {
      EXPECT_TRUE(t.lights.empty());
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("{").find("bad.json: invalid JSON"), std::string::npos);
  EXPECT_NE(error(R"({"lights": [{"type": "area", "intensity": 1}]})").find("lights[0]: unknown type 'area'"), std::string::npos);
  EXPECT_NE(error(R"([{"type": "point", "intensity": 1}])").find("missing 'position'"), std::string::npos);
  EXPECT_NE(error(R"([{"type": "point", "position": [1, 2], "intensity": 1}])").find("'position' must be an array of 3"), std::string::npos);
  EXPECT_NE(error(R"([{"type": "spot", "position": [0,0,0], "direction": [0,0,0], "intensity": 1}])").find("'direction' must not be zero"), std::string::npos);
  EXPECT_NE(error(R"([{"type": "point", "position": [0,0,0], "intensity": -1}])").find("must not be negative"), std::string::npos);
  EXPECT_NE(error(R"([{"type": "point", "position": [0,0,0], "intensty": 1}])").find("unknown key 'intensty'"), std::string::npos);
  EXPECT_NE(error(R"([{"type": "spot", "position": [0,0,0], "direction": [0,0,1], "intensity": 1, "outerConeDegrees": 120}])").find("outerConeDegrees"), std::string::npos);
  EXPECT_NE(error("[1]").find("a light must be an object"), std::string::npos);
  try {
    Scene t;
    loadLightsFile(dir + "/missing.json", t);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.json: no such file"), std::string::npos);
  }
}

TEST(RadiosityInput, BadOptionsAndMeshesThrow) {
  Builder b;
  b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, b.material(glm::vec3(0.5f), glm::vec3(1)));
  auto throws = [&](RadiosityOptions o, const PreparedMesh& m) {
    try {
      solveRadiosity(test::gpu(), b.scene, m, o);
    } catch (const Error& e) {
      return std::string(e.what()).rfind("radiosity: ", 0) == 0;
    }
    return false;
  };
  RadiosityOptions o = fast();
  o.hemicubeResolution = 127;
  EXPECT_TRUE(throws(o, b.mesh));
  o = fast();
  o.refineHemicubeResolution = 6;
  EXPECT_TRUE(throws(o, b.mesh));
  o.refineHemicubeResolution = 65;
  EXPECT_TRUE(throws(o, b.mesh));
  o = fast();
  o.tolerance = 0;
  EXPECT_TRUE(throws(o, b.mesh));
  o = fast();
  o.elementBudget = 1;
  EXPECT_TRUE(throws(o, b.mesh));
  PreparedMesh m = b.mesh;
  m.triangleMaterial[0] = 7;
  EXPECT_TRUE(throws(fast(), m));
  m = b.mesh;
  m.triangles[1].x = 99;
  EXPECT_TRUE(throws(fast(), m));
  m = b.mesh;
  m.positions[0].x = NAN;
  EXPECT_TRUE(throws(fast(), m));
  // Nothing emits: one dark group, no crash. An empty mesh too.
  Builder dark;
  dark.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, dark.material(glm::vec3(0.5f)));
  const RadiosityResult r = solveRadiosity(test::gpu(), dark.scene, dark.mesh, fast());
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].name, "default");
  EXPECT_EQ(maxAbs(r.groups[0].cornerIrradiance), 0.0f);
  const RadiosityResult empty = solveRadiosity(test::gpu(), Scene{}, PreparedMesh{}, fast());
  EXPECT_TRUE(empty.elements.empty());
  test::expectNoValidationMessages();
}

TEST(RadiosityCornell, ConvergesWithAReport) {
  const Scene scene = cornellBox();
  const PreparedMesh mesh = prepareMesh(scene);
  RadiosityOptions o;
  o.refinePasses = 0;   // the bench runs the full default (with refinement): tools/bench-radiosity.sh
  const RadiosityResult r = solveRadiosity(test::gpu(), scene, mesh, o);
  print("cornell", r);
  const RadiosityReport& p = r.report;
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_LT(p.residuals.back(), o.tolerance);
  EXPECT_EQ(p.hemicubes, p.elements);
  EXPECT_GT(p.hemicubePixelsPerSecond, 0);
  EXPECT_GT(p.elements, 500u);
  EXPECT_EQ(r.groups[0].cornerIrradiance.size(), 3 * r.elements.size());
  // Light leaves through the open front: total absorbed + escaped = emitted, so the reflected
  // power is below what a closed box would hold, and every value is finite and non-negative.
  for (const glm::vec3& H : r.groups[0].cornerIrradiance)
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(std::isfinite(H[k]) && H[k] >= 0);
  // Colour bleeding: the red wall's elements reflect more red than green, the green wall's the reverse.
  double redR = 0, redG = 0, greenR = 0, greenG = 0;
  for (size_t i = 0; i < r.elements.size(); ++i) {
    const uint32_t m = mesh.triangleMaterial[r.elements[i].triangle];
    const glm::vec3 H = r.groups[0].elementRadiosity[i];
    if (scene.materials[m].name == "red") { redR += H.x; redG += H.y; }
    if (scene.materials[m].name == "green") { greenR += H.x; greenG += H.y; }
  }
  EXPECT_GT(redR, 2 * redG);
  EXPECT_GT(greenG, 2 * greenR);
  test::expectNoValidationMessages();
}
