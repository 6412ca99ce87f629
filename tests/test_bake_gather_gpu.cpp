// The final gather's two back ends for the indirect pass (GatherOptions::backend): Embree rays on
// the CPU and raster hemicubes on the GPU (here lavapipe, validation on). They are different
// estimators of the same integral (128 stratified cosine rays per texel against a 32^2 hemicube
// of delta form factors: noise against aliasing), so they agree on chart means, not texel by texel.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>

#include "radatlas/bake.h"
#include "radatlas/io.h"
#include "lightmap/gather.h"
#include "support/test_support.h"

using namespace radatlas;

namespace {

void addQuad(Object& o, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, uint32_t mat) {
  const uint32_t base = uint32_t(o.positions.size());
  for (const glm::vec3& p : {a, b, c, d}) o.positions.push_back(p);
  o.triangles.push_back({base, base + 1, base + 2});
  o.triangles.push_back({base, base + 2, base + 3});
  for (int k = 0; k < 2; ++k) {
    o.triangleMaterial.push_back(mat);
    o.triangleFace.push_back(uint32_t(o.triangleFace.size()));
  }
}

Material material(const char* name, glm::vec3 albedo, glm::vec3 emission = glm::vec3(0), const char* group = "default") {
  Material m;
  m.name = name;
  m.albedo = albedo;
  m.emission = emission;
  m.lightGroup = group;
  return m;
}

// A 2 x 2 m floor with a closed 0.5 m cube on it, under a 0.6 m square area light facing down
// at 1.5 m (group `lightGroup`).
Scene floorCubeUnderLight(const char* lightGroup = "default") {
  Scene s;
  s.source = "test:floor-cube-area-light";
  s.materials = {material("grey", glm::vec3(0.6f)), material("red", glm::vec3(0.7f, 0.2f, 0.2f)),
                 material("panel", glm::vec3(0.5f), glm::vec3(8.0f), lightGroup)};
  Object floor, cube, light;
  floor.name = "floor";
  addQuad(floor, {-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, 0);
  cube.name = "cube";
  const float h = 0.25f;
  glm::vec3 p[8];
  for (int i = 0; i < 8; ++i) p[i] = {i & 1 ? h : -h, i & 2 ? 2 * h : 0.0f, i & 4 ? h : -h};
  const int q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (auto& f : q) addQuad(cube, p[f[0]], p[f[1]], p[f[2]], p[f[3]], 1);
  light.name = "light";
  addQuad(light, {-0.3f, 1.5f, -0.3f}, {0.3f, 1.5f, -0.3f}, {0.3f, 1.5f, 0.3f}, {-0.3f, 1.5f, 0.3f}, 2);
  s.objects = {floor, cube, light};
  return s;
}

// The back ends compared as estimators: the same lattice rule on both (the spread test; the
// GPU back end has no hit distances for Ward's) and the same work per texel at every stride.
BakeOptions gatherBake(uint32_t res, GatherBackend backend) {
  BakeOptions o;
  o.atlas.width = o.atlas.height = res;
  o.radiosity.hemicubeResolution = 32;
  o.lightmap.gather.backend = backend;
  o.lightmap.gather.interpolationError = 0;
  o.lightmap.gather.indirectRaysStride = 0;
  return o;
}

// Area-weighted mean of level 0 over every chart (rgb summed), sampled at interior points of its
// triangles: result[chart] per group.
std::vector<std::map<uint32_t, double>> chartMeans(const BakeResult& r) {
  std::vector<std::map<uint32_t, double>> out(r.lightmaps.size());
  std::map<uint32_t, double> area;
  const int N = 6;
  for (uint32_t t = 0; t < r.mesh.triangles.size(); ++t) {
    const glm::vec3* P = &r.mesh.positions[0];
    const glm::uvec3 tri = r.mesh.triangles[t];
    const double a = 0.5 * glm::length(glm::cross(P[tri[1]] - P[tri[0]], P[tri[2]] - P[tri[0]]));
    const uint32_t chart = r.atlas.triangleChart[t];
    area[chart] += a;
    const glm::vec2* uv = &r.atlas.cornerUV[3 * size_t(t)];
    int samples = 0;
    std::vector<double> sum(r.lightmaps.size(), 0.0);
    for (int i = 0; i < N; ++i)
      for (int j = 0; i + j < N; ++j) {
        const float b1 = (i + 1.0f / 3.0f) / N, b2 = (j + 1.0f / 3.0f) / N;
        const glm::vec2 q = (1 - b1 - b2) * uv[0] + b1 * uv[1] + b2 * uv[2];
        for (size_t g = 0; g < r.lightmaps.size(); ++g) {
          const LightmapLevel& l0 = r.lightmaps[g].levels[0];
          const uint32_t x = std::min(l0.width - 1, uint32_t(q.x * l0.width));
          const uint32_t y = std::min(l0.height - 1, uint32_t(q.y * l0.height));
          const glm::vec4 v = l0.texels[size_t(y) * l0.width + x];
          sum[g] += v.x + v.y + v.z;
        }
        ++samples;
      }
    for (size_t g = 0; g < r.lightmaps.size(); ++g) out[g][chart] += a * sum[g] / samples;
  }
  for (auto& m : out)
    for (auto& [c, v] : m) v /= area[c];
  return out;
}

// Largest relative difference of chart means between two bakes of the same atlas, each judged
// against max(its mean, 10% of the page's brightest chart), so that nearly black charts (the
// tops of lights) do not count their noise as an error.
double worstChartDifference(const BakeResult& a, const BakeResult& b, const char* what) {
  const auto ma = chartMeans(a), mb = chartMeans(b);
  double worst = 0;
  for (size_t g = 0; g < ma.size(); ++g) {
    double top = 0;
    for (auto& [c, v] : ma[g]) top = std::max(top, v);
    for (auto& [c, v] : ma[g]) {
      const double d = std::abs(mb[g].at(c) - v) / std::max(v, 0.1 * top);
      worst = std::max(worst, d);
      std::printf("  %s group %zu chart %u: cpu %.4f gpu %.4f (%+.2f%%)\n", what, g, c, v, mb[g].at(c),
                  100.0 * (mb[g].at(c) - v) / std::max(v, 1e-12));
    }
  }
  return worst;
}

}  // namespace

// Auto is Embree on a CPU device (lavapipe, where these tests run by default) and the GPU on a
// real one: the same bytes as the back end it names.
TEST(FinalGatherGpu, AutoPicksEmbreeOnACpuDeviceAndTheGpuElsewhereAndReportsIt) {
  const Scene scene = floorCubeUnderLight();
  const bool cpuDevice = test::gpu().info().type == "cpu";
  BakeResult autoPick = bakeScene(test::gpu(), scene, gatherBake(48, GatherBackend::Auto));
  BakeResult named = bakeScene(test::gpu(), scene, gatherBake(48, cpuDevice ? GatherBackend::Cpu : GatherBackend::Gpu));
  EXPECT_EQ(autoPick.lightmapReport.backend, cpuDevice ? "cpu" : "gpu");
  EXPECT_EQ(named.lightmapReport.backend, autoPick.lightmapReport.backend);
  EXPECT_EQ(autoPick.lightmapReport.hemicubes, cpuDevice ? 0u : autoPick.lightmapReport.gathered);
  const auto& ta = autoPick.lightmaps[0].levels[0].texels;
  const auto& tn = named.lightmaps[0].levels[0].texels;
  ASSERT_EQ(ta.size(), tn.size());
  EXPECT_EQ(0, std::memcmp(ta.data(), tn.data(), ta.size() * sizeof(glm::vec4)));
  test::expectNoValidationMessages();
}

TEST(FinalGatherGpu, AgreesWithEmbreeOnChartMeansUnderAnAreaLight) {
  const Scene scene = floorCubeUnderLight();
  BakeResult cpu = bakeScene(test::gpu(), scene, gatherBake(64, GatherBackend::Cpu));
  BakeResult gpu = bakeScene(test::gpu(), scene, gatherBake(64, GatherBackend::Gpu));
  EXPECT_EQ(cpu.lightmapReport.backend, "cpu");
  EXPECT_EQ(gpu.lightmapReport.backend, "gpu");
  EXPECT_EQ(gpu.lightmapReport.hemicubes, gpu.lightmapReport.gathered);
  EXPECT_GT(gpu.lightmapReport.gathered, 0u);
  // Pass 1 (direct, Embree in both) is the same: the rays differ by pass 2 only.
  EXPECT_EQ(cpu.lightmapReport.directEvaluated, gpu.lightmapReport.directEvaluated);
  EXPECT_LT(gpu.lightmapReport.rays, cpu.lightmapReport.rays);
  const double worst = worstChartDifference(cpu, gpu, "floor+cube");
  std::printf("floor+cube: worst chart difference %.2f%%, gathered cpu %zu gpu %zu\n", 100 * worst,
              cpu.lightmapReport.gathered, gpu.lightmapReport.gathered);
  EXPECT_LT(worst, 0.03);
  test::expectNoValidationMessages();
}

TEST(FinalGatherGpu, AgreesWithEmbreeOnTheCornellBoxChartMeans) {
  const Scene scene = cornellBox();
  BakeResult cpu = bakeScene(test::gpu(), scene, gatherBake(48, GatherBackend::Cpu));
  BakeResult gpu = bakeScene(test::gpu(), scene, gatherBake(48, GatherBackend::Gpu));
  const double worst = worstChartDifference(cpu, gpu, "cornell");
  std::printf("cornell: worst chart difference %.2f%%\n", 100 * worst);
  EXPECT_LT(worst, 0.03);
  // A finer gather hemicube is another estimate (other bytes), as close to the rays.
  BakeOptions fine = gatherBake(48, GatherBackend::Gpu);
  fine.lightmap.gather.hemicubeResolution = 64;
  BakeResult gpu64 = bakeScene(test::gpu(), scene, fine);
  const auto& t32 = gpu.lightmaps[0].levels[0].texels;
  const auto& t64 = gpu64.lightmaps[0].levels[0].texels;
  ASSERT_EQ(t32.size(), t64.size());
  EXPECT_NE(0, std::memcmp(t32.data(), t64.data(), t32.size() * sizeof(glm::vec4)));
  const double worst64 = worstChartDifference(cpu, gpu64, "cornell R=64");
  std::printf("cornell, gather hemicube 64: worst chart difference %.2f%%\n", 100 * worst64);
  EXPECT_LT(worst64, 0.03);
  test::expectNoValidationMessages();
}

// The Embree back end's defaults (Ward's rule, coarse lattice, more rays on coarse strides)
// against gathering every texel (interpolationStep 1): chart means within 5% with far fewer
// gathers, on an open scene (rays escape) and in a closed box with joints. Measured at 128^2
// (texels of 1-2 cm, where a stride-16 lattice spans a wall): worst 1.53% (floor+cube) and 4.24%
// (Cornell: the linear interpolation of a concave profile reads low); at the default 1024^2 the
// Cornell box's objects are within 1.8% of the path-traced reference (docs/BENCHMARKS.md).
TEST(FinalGather, WardInterpolationKeepsTheChartMeansOfGatheringEveryTexel) {
  for (const bool cornell : {false, true}) {
    const Scene scene = cornell ? cornellBox() : floorCubeUnderLight();
    BakeOptions every = gatherBake(128, GatherBackend::Cpu);
    every.lightmap.gather.interpolationStep = 1;
    BakeOptions ward = gatherBake(128, GatherBackend::Cpu);
    ward.lightmap.gather = GatherOptions{};
    ward.lightmap.gather.backend = GatherBackend::Cpu;
    const BakeResult a = bakeScene(test::gpu(), scene, every);
    const BakeResult b = bakeScene(test::gpu(), scene, ward);
    const double worst = worstChartDifference(a, b, cornell ? "cornell every/ward" : "floor+cube every/ward");
    std::printf("%s: worst chart difference %.2f%%, gathered %zu (every texel) vs %zu, rays %.0f vs %.0f\n",
                cornell ? "cornell" : "floor+cube", 100 * worst, a.lightmapReport.gathered, b.lightmapReport.gathered,
                a.lightmapReport.rays, b.lightmapReport.rays);
    EXPECT_LT(worst, 0.05);
    EXPECT_LT(b.lightmapReport.gathered, a.lightmapReport.gathered / 2);
  }
  test::expectNoValidationMessages();
}

// A closed box whose inside emits Le and reflects rho everywhere: the irradiance is
// pi Le / (1 - rho) at every point (direct pi Le plus the indirect rho pi Le / (1 - rho)), so the
// lightmap value (H / pi) is Le / (1 - rho) on both back ends. Pass 1's area-light samples are
// noisy near the box's edges (cos cos' / d^2 of the neighbouring wall), the same on both back
// ends; with them off (areaLightSamples 0) pass 2 alone reads the element solution's indirect,
// rho pi Le / (1 - rho), and the value is rho^2 Le / (1 - rho): that one isolates the back ends.
TEST(FinalGatherGpu, ClosedBoxReachesTheFurnaceValueOnBothBackEnds) {
  const float Le = 1.0f, rho = 0.6f, s = 1.0f;
  Scene scene;
  scene.source = "test:furnace";
  scene.materials = {material("glow", glm::vec3(rho), glm::vec3(Le))};
  Object box;
  box.name = "box";
  const glm::vec3 p[8] = {{0, 0, 0}, {s, 0, 0}, {s, s, 0}, {0, s, 0}, {0, 0, s}, {s, 0, s}, {s, s, s}, {0, s, s}};
  addQuad(box, p[0], p[1], p[2], p[3], 0);   // inward normals
  addQuad(box, p[4], p[7], p[6], p[5], 0);
  addQuad(box, p[0], p[4], p[5], p[1], 0);
  addQuad(box, p[3], p[2], p[6], p[7], 0);
  addQuad(box, p[0], p[3], p[7], p[4], 0);
  addQuad(box, p[1], p[5], p[6], p[2], 0);
  scene.objects = {box};
  for (uint32_t samples : {256u, 0u}) {
    const double want = samples ? Le / (1 - rho) : rho * rho * Le / (1 - rho);
    std::vector<std::map<uint32_t, double>> means[2];
    for (GatherBackend b : {GatherBackend::Cpu, GatherBackend::Gpu}) {
      BakeOptions o = gatherBake(64, b);
      o.lightmap.gather.areaLightSamples = samples;
      BakeResult r = bakeScene(test::gpu(), scene, o);
      const auto m = chartMeans(r);
      double mean = 0, worst = 0;
      for (auto& [c, v] : m[0]) {
        const double x = v / 3.0;   // chartMeans sums rgb
        mean += x / double(m[0].size());
        worst = std::max(worst, std::abs(x / want - 1));
      }
      std::printf("furnace %s, %u area samples: mean %.4f (exact %.4f, %+.2f%%), worst chart %.2f%%\n",
                  r.lightmapReport.backend.c_str(), samples, mean, want, 100 * (mean / want - 1), 100 * worst);
      EXPECT_NEAR(mean, want, (samples ? 0.015 : 0.01) * want) << r.lightmapReport.backend;
      EXPECT_LT(worst, samples ? 0.06 : 0.01) << r.lightmapReport.backend;
      means[b == GatherBackend::Gpu] = m;
    }
    // What the back ends add to the shared pass 1 differs far less than pass 1's noise.
    for (auto& [c, v] : means[0][0]) EXPECT_NEAR(means[1][0].at(c), v, 0.01 * v) << "chart " << c;
  }
  test::expectNoValidationMessages();
}

TEST(FinalGatherGpu, SameBytesEveryRunAndWithAnyThreadCount) {
  const Scene scene = cornellBox();
  BakeOptions o = gatherBake(48, GatherBackend::Gpu);
  o.lightmap.gather.threads = 1;
  BakeResult a = bakeScene(test::gpu(), scene, o);
  o.lightmap.gather.threads = 3;
  BakeResult b = bakeScene(test::gpu(), scene, o);
  ASSERT_EQ(a.lightmaps.size(), b.lightmaps.size());
  for (size_t g = 0; g < a.lightmaps.size(); ++g)
    for (size_t l = 0; l < a.lightmaps[g].levels.size(); ++l) {
      const auto& ta = a.lightmaps[g].levels[l].texels;
      const auto& tb = b.lightmaps[g].levels[l].texels;
      ASSERT_EQ(ta.size(), tb.size());
      EXPECT_EQ(0, std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(glm::vec4))) << "level " << l;
    }
  EXPECT_EQ(a.lightmapReport.gathered, b.lightmapReport.gathered);
  test::expectNoValidationMessages();
}

// Five groups (an area light, the sky, three point lights): more than one render pass of 4
// attachments; every group's charts agree with the CPU back end.
TEST(FinalGatherGpu, ManyLightGroupsTakeSeveralPassesAndAgreeWithEmbree) {
  Scene scene = floorCubeUnderLight("panel");
  scene.sky = glm::vec3(0.3f, 0.4f, 0.5f);
  const glm::vec3 at[3] = {{0.8f, 0.6f, 0.0f}, {-0.7f, 0.4f, 0.5f}, {0.0f, 1.0f, -0.8f}};
  const char* names[3] = {"a", "b", "c"};
  for (int k = 0; k < 3; ++k) {
    Light l;
    l.name = names[k];
    l.group = names[k];
    l.position = at[k];
    l.intensity = 0.5f + 0.25f * float(k);
    scene.lights.push_back(l);
  }
  BakeResult cpu = bakeScene(test::gpu(), scene, gatherBake(48, GatherBackend::Cpu));
  BakeResult gpu = bakeScene(test::gpu(), scene, gatherBake(48, GatherBackend::Gpu));
  ASSERT_EQ(gpu.lightmaps.size(), 5u);
  // Every group has light where it should: the sky group and each lamp's are not black.
  for (const Lightmap& lm : gpu.lightmaps) EXPECT_GT(lightmapMaxValue(lm), 0.0f) << lm.group;
  const double worst = worstChartDifference(cpu, gpu, "groups");
  std::printf("five groups: worst chart difference %.2f%%\n", 100 * worst);
  EXPECT_LT(worst, 0.04);
  test::expectNoValidationMessages();
}

TEST(FinalGatherGpu, BadHemicubeResolutionIsAnInputErrorNamingTheOption) {
  BakeOptions o = gatherBake(32, GatherBackend::Gpu);
  o.lightmap.gather.hemicubeResolution = 33;
  try {
    bakeScene(test::gpu(), floorCubeUnderLight(), o);
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Input);
    EXPECT_NE(std::string(e.what()).find("GatherOptions::hemicubeResolution"), std::string::npos) << e.what();
  }
}

// Auto's choice without a GPU at hand: a real GPU takes the hemicubes for small scenes only (each
// hemicube draws every triangle), a CPU device never; Cpu and Gpu are obeyed.
TEST(FinalGatherGpu, AutoTakesTheGpuForSmallScenesOnARealGpuOnly) {
  GatherOptions o;
  EXPECT_TRUE(lightmap::gatherOnGpu(o, "discrete", o.gpuMaxTriangles));
  EXPECT_FALSE(lightmap::gatherOnGpu(o, "discrete", size_t(o.gpuMaxTriangles) + 1));
  EXPECT_FALSE(lightmap::gatherOnGpu(o, "cpu", 32));
  o.backend = GatherBackend::Gpu;
  EXPECT_TRUE(lightmap::gatherOnGpu(o, "cpu", 1000000));
  o.backend = GatherBackend::Cpu;
  EXPECT_FALSE(lightmap::gatherOnGpu(o, "discrete", 32));
}
