// Many punctual lights (radiosity/punctual.h): beyond exactLights lit lights a point evaluates
// the significant ones exactly and samples the rest by their unshadowed contribution. Unbiased
// (the lightmap's mean matches the exact evaluation), deterministic, and its shadow rays per
// point are bounded by the sample count, not by the number of lights.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "radatlas/bake.h"
#include "radatlas/io.h"
#include "support/test_support.h"

using namespace radatlas;

namespace {

// The Cornell box with n point lights of total power `power` (W), in group "lamps", on a
// deterministic lattice inside the box (metres) between the blocks and the ceiling.
Scene boxWithLights(size_t n, double power) {
  Scene s = cornellBox();
  for (size_t i = 0; i < n; ++i) {
    Light l;
    l.type = Light::Type::Point;
    const double a = std::fmod(0.6180339887 * double(i), 1.0), b = std::fmod(0.4142135624 * double(i), 1.0);
    const double c = std::fmod(0.7320508076 * double(i), 1.0);
    l.position = glm::vec3(0.05 + 0.45 * a, 0.36 + 0.15 * b, 0.05 + 0.45 * c);
    l.intensity = float(power / (4.0 * M_PI) / double(n));
    l.color = glm::vec3(1.0f, 0.8f + 0.2f * float(a), 0.6f + 0.4f * float(b));
    l.group = "lamps";
    s.lights.push_back(l);
  }
  return s;
}

BakeOptions quickBake(uint32_t exactLights) {
  BakeOptions o;
  o.atlas.width = o.atlas.height = 48;
  o.radiosity.elementTexels = 16;
  o.radiosity.hemicubeResolution = 16;
  o.radiosity.bounces = 2;
  o.lightmap.gather.indirectRays = 16;
  o.radiosity.exactLights = o.lightmap.gather.exactLights = exactLights;
  return o;
}

const Lightmap& group(const BakeResult& r, const std::string& name) {
  for (const Lightmap& lm : r.lightmaps)
    if (lm.group == name) return lm;
  throw Error("no group " + name);
}

// Mean rgb over the covered texels of level 0.
glm::dvec3 coveredMean(const Lightmap& lm) {
  glm::dvec3 s(0);
  size_t n = 0;
  for (const glm::vec4& t : lm.levels[0].texels)
    if (t.w > 0) s += glm::dvec3(t), ++n;
  return n ? s / double(n) : s;
}

}  // namespace

TEST(ManyLights, SampledMeanMatchesTheExactEvaluation) {
  const Scene scene = boxWithLights(300, 60.0);
  const BakeResult exact = bakeScene(test::gpu(), scene, quickBake(1000));
  const BakeResult sampled = bakeScene(test::gpu(), scene, quickBake(64));
  const glm::dvec3 me = coveredMean(group(exact, "lamps")), ms = coveredMean(group(sampled, "lamps"));
  ASSERT_GT(me.x, 0.0);
  std::printf("sampled / exact covered mean: %.4f %.4f %.4f\n", ms.x / me.x, ms.y / me.y, ms.z / me.z);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(ms[c] / me[c], 1.0, 0.03) << "channel " << c;
  // The sampled path really ran (the texels differ, by noise only), and cast far fewer rays.
  EXPECT_NE(group(exact, "lamps").levels[0].texels, group(sampled, "lamps").levels[0].texels);
  EXPECT_LT(sampled.lightmapReport.rays, 0.6 * exact.lightmapReport.rays);
  // Same bytes every run.
  const BakeResult again = bakeScene(test::gpu(), scene, quickBake(64));
  EXPECT_EQ(group(again, "lamps").levels[0].texels, group(sampled, "lamps").levels[0].texels);
}

TEST(ManyLights, TenThousandLightsCastRaysBoundedByTheSampleCount) {
  const Scene scene = boxWithLights(10000, 60.0);
  BakeOptions o = quickBake(64);
  o.atlas.width = o.atlas.height = 32;
  const BakeResult r = bakeScene(test::gpu(), scene, o);
  const LightmapReport& lr = r.lightmapReport;
  const GatherOptions& g = o.lightmap.gather;
  // Per evaluated texel: validity rays (and the confirmation rays of a suspect), at most 2 * lightSamples shadow rays for the lights (the
  // significant ones and the picks), the area-light samples of the emitter; per gathered texel
  // the hemisphere (at most the coarsest lattice's count). One ray per light would be 10,000 per texel.
  const double bound = double(lr.directEvaluated) * (g.validityRays + g.validityConfirmRays + 2.0 * g.lightSamples + g.areaLightSamples) +
                       double(lr.gathered) * std::max(g.indirectRays, g.indirectRays * g.interpolationStep /
                                                                          std::max(1u, g.indirectRaysStride));
  EXPECT_LE(lr.rays, bound);
  EXPECT_GT(lr.directEvaluated, 0u);
  const glm::dvec3 m = coveredMean(group(r, "lamps"));
  EXPECT_TRUE(std::isfinite(m.x) && m.x > 0) << m.x;
}

TEST(BakeLights, LightFilesGiveWorldPositionsForFarModels) {
  // Scene::origin (300001, -4200000, 0) from the first vertex; the file's point light is in
  // world coordinates, the scene's less the origin.
  const std::string obj = "v 300000.5 -4200000.25 12\nv 300000.52 -4200000.25 12\nv 300000.5 -4200000.24 12\nf 1 2 3\n";
  ImportOptions io;
  io.readExternalFiles = false;
  Scene s = importSceneFromMemory("tri.obj", obj.data(), obj.size(), io);
  ASSERT_EQ(s.origin, glm::dvec3(300001.0, -4200000.0, 0.0));
  loadLightsJson("lights.json", R"({"lights": [{"type": "point", "position": [300000.75, -4199999.5, 13.0], "intensity": 1}]})", s);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].position, glm::vec3(-0.25f, 0.5f, 13.0f));
}
