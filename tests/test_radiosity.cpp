// Radiosity: exact form factors (GPU hemicubes and the Embree estimator), reciprocity, closure,
// the furnace, bounces, light groups, lights file, direct light and hard shadows.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <numeric>

#include "radiosity/internal.h"
#include "support/test_support.h"
#include "test_radiosity_builder.h"

using namespace radatlas;
using namespace radatlas::rad;
using radatlas::test::Builder;

namespace {

HemicubeParams paramsFor(const PreparedMesh& mesh, uint32_t R = RadiosityOptions{}.hemicubeResolution) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const glm::vec3& p : mesh.positions) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
  const float diag = glm::length(hi - lo);
  HemicubeParams p;
  p.resolution = R;
  p.eyeOffset = 1e-5f * diag;
  p.nearPlane = 2e-5f * diag;
  p.farPlane = 4 * diag;
  return p;
}

// Area-weighted F from surface `from` to surface `to` out of gathering rows.
double surfaceFF(const ElementSet& set, const FormFactorRows& rows, const std::vector<uint32_t>& rowOf,
                 const std::vector<uint32_t>& from, const std::vector<uint32_t>& to) {
  std::vector<uint8_t> isTo(set.size(), 0);
  for (uint32_t j : to) isTo[j] = 1;
  double num = 0, den = 0;
  for (uint32_t i : from) {
    const uint32_t r = rowOf[i];
    double f = 0;
    for (uint64_t k = rows.rowStart[r]; k < rows.rowStart[r + 1]; ++k)
      if (isTo[rows.col[k]]) f += rows.value[k];
    num += set.area[i] * f;
    den += set.area[i];
  }
  return num / den;
}

// Every form factor test: the GPU hemicube, the Embree hemicube and the Monte Carlo estimator.
struct FFCase {
  double gpu, rays, mc;
};

FFCase formFactor(Builder& b, size_t from, size_t to, float maxEdge, bool fromRows = true) {
  ElementSet set = buildElements(b.mesh, maxEdge);
  RayScene rays(set);
  const auto fromEl = b.elementsOf(set, from), toEl = b.elementsOf(set, to);
  std::vector<uint32_t> rowOf(set.size(), ~0u);
  for (size_t k = 0; k < fromEl.size(); ++k) rowOf[fromEl[k]] = uint32_t(k);
  const HemicubeParams p = paramsFor(b.mesh);
  using C = std::chrono::steady_clock;
  const auto t0 = C::now();
  GpuHemicubes gh(test::gpu(), set, p);
  const FormFactorRows g = gh.rows(fromEl);
  const auto t1 = C::now();
  const FormFactorRows c = hemicubeRowsCpu(set, rays, fromEl, p);
  const auto t2 = C::now();
  FFCase r;
  r.gpu = surfaceFF(set, g, rowOf, fromEl, toEl);
  r.rays = surfaceFF(set, c, rowOf, fromEl, toEl);
  r.mc = fromRows ? monteCarloFormFactor(set, rays, fromEl, toEl, 1000000) : 0;
  const auto t3 = C::now();
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::printf("  %zu elements, %zu hemicubes: gpu %.4f (%.0f ms), embree %.4f (%.0f ms), monte carlo %.4f (%.0f ms)\n",
              set.size(), fromEl.size(), r.gpu, ms(t0, t1), r.rays, ms(t1, t2), r.mc, ms(t2, t3));
  test::expectNoValidationMessages();
  return r;
}

void expectRel(double got, double want, double rel, const char* what) {
  EXPECT_NEAR(got, want, rel * want) << what << ": got " << got << ", exact " << want;
}

}  // namespace

TEST(RadiosityFormFactor, ParallelCoaxialUnitSquares) {
  Builder b;
  const uint32_t m = b.material(glm::vec3(0.5f));
  const size_t lower = b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, m);
  const size_t upper = b.quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, m);
  const FFCase f = formFactor(b, lower, upper, 0.2f);
  expectRel(f.gpu, 0.199825, 0.01, "gpu hemicube");
  expectRel(f.rays, 0.199825, 0.01, "embree hemicube");
  expectRel(f.mc, 0.199825, 0.01, "monte carlo");
}

TEST(RadiosityFormFactor, PerpendicularSquaresSharingAnEdge) {
  Builder b;
  const uint32_t m = b.material(glm::vec3(0.5f));
  const size_t floor = b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, m);       // z = 0, normal +z
  const size_t wall = b.quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, m);        // x = 0, normal +x
  const FFCase f = formFactor(b, floor, wall, 0.2f);
  expectRel(f.gpu, 0.200044, 0.01, "gpu hemicube");
  expectRel(f.rays, 0.200044, 0.01, "embree hemicube");
  expectRel(f.mc, 0.200044, 0.01, "monte carlo");
}

TEST(RadiosityFormFactor, DifferentialAreaToCoaxialDisk) {
  // A tiny square at the origin facing +z and a disk of R = h = 1 above it facing down.
  Builder b;
  const uint32_t m = b.material(glm::vec3(0.5f));
  const float e = 1e-3f;
  const size_t dA = b.quad({-e, -e, 0}, {e, -e, 0}, {e, e, 0}, {-e, e, 0}, m);
  const size_t disk = b.disk({0, 0, 1}, 1.0f, false, 256, m);
  const FFCase f = formFactor(b, dA, disk, 1.0f);
  // The 256-gon's form factor is below the disk's by the ratio of their solid-angle terms.
  expectRel(f.gpu, 0.5, 0.01, "gpu hemicube");
  expectRel(f.rays, 0.5, 0.01, "embree hemicube");
  expectRel(f.mc, 0.5, 0.01, "monte carlo");
}

TEST(RadiosityFormFactor, CoaxialDisks) {
  Builder b;
  const uint32_t m = b.material(glm::vec3(0.5f));
  const size_t d1 = b.disk({0, 0, 0}, 0.5f, true, 64, m);
  const size_t d2 = b.disk({0, 0, 2}, 1.0f, false, 64, m);
  const FFCase f = formFactor(b, d1, d2, 0.3f);
  expectRel(f.gpu, 0.192236, 0.01, "gpu hemicube");
  expectRel(f.rays, 0.192236, 0.01, "embree hemicube");
  expectRel(f.mc, 0.192236, 0.01, "monte carlo");
  // Reciprocity: A1 F12 = A2 F21.
  const FFCase back = formFactor(b, d2, d1, 0.6f, false);
  // The polygons' own areas (64-gons), not the circles'.
  const double a1 = 0.5 * 64 * 0.25 * std::sin(2 * M_PI / 64), a2 = 0.5 * 64 * 1.0 * std::sin(2 * M_PI / 64);
  EXPECT_NEAR(a1 * f.gpu, a2 * back.gpu, 0.01 * a1 * f.gpu);
  EXPECT_NEAR(a1 * f.rays, a2 * back.rays, 0.01 * a1 * f.rays);
}

TEST(RadiosityFormFactor, GpuAndEmbreeItemBuffersAgree) {
  // The two visibility back ends share pixel semantics: rows agree closely element by element.
  Builder b;
  const uint32_t m = b.material(glm::vec3(0.5f));
  b.box(1.0f, m);
  ElementSet set = buildElements(b.mesh, 0.5f);
  RayScene rays(set);
  std::vector<uint32_t> all(set.size());
  std::iota(all.begin(), all.end(), 0u);
  // At 128 pixels a side (at 64 the two differ by 1.03%: more pixels straddle element edges).
  const HemicubeParams p = paramsFor(b.mesh, 128);
  GpuHemicubes gh(test::gpu(), set, p);
  const FormFactorRows g = gh.rows(all), c = hemicubeRowsCpu(set, rays, all, p);
  ASSERT_EQ(g.rows(), c.rows());
  double diff = 0, total = 0;
  for (size_t i = 0; i < set.size(); ++i) {
    std::vector<double> a(set.size(), 0), d(set.size(), 0);
    for (uint64_t k = g.rowStart[i]; k < g.rowStart[i + 1]; ++k) a[g.col[k]] += g.value[k];
    for (uint64_t k = c.rowStart[i]; k < c.rowStart[i + 1]; ++k) d[c.col[k]] += c.value[k];
    for (size_t j = 0; j < set.size(); ++j) {
      diff += std::abs(a[j] - d[j]);
      total += d[j];
    }
  }
  EXPECT_LT(diff / total, 0.01);
  test::expectNoValidationMessages();
}

TEST(RadiosityFormFactor, ClosureInAClosedBox) {
  Builder b;
  const uint32_t m = b.material(glm::vec3(0.5f));
  b.box(1.0f, m);
  ElementSet set = buildElements(b.mesh, 0.5f);
  std::vector<uint32_t> all(set.size());
  std::iota(all.begin(), all.end(), 0u);
  GpuHemicubes gh(test::gpu(), set, paramsFor(b.mesh));
  RayScene rays(set);
  for (const FormFactorRows& g : {gh.rows(all), hemicubeRowsCpu(set, rays, all, paramsFor(b.mesh))})
    for (size_t i = 0; i < set.size(); ++i) {
      double s = 0;
      for (uint64_t k = g.rowStart[i]; k < g.rowStart[i + 1]; ++k) s += g.value[k];
      EXPECT_NEAR(s, 1.0, 0.005) << "element " << i;
      EXPECT_LT(g.sky[i], 0.005);
    }
  test::expectNoValidationMessages();
}
