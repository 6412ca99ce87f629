// bake.json: the bake directory's description, deterministic text (same inputs, same bytes).
#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "bake/json_number.h"
#include "radatlas/bake.h"
#include "radatlas/export.h"

namespace radatlas {

std::string bakeJson(const Scene& scene, const BakeResult& r, const BakeOptions& o) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["format"] = "radatlas-bake";
  j["formatVersion"] = 1;
  j["radatlas"] = version();
  j["source"] = scene.source;
  // OBJ, PLY, OFF and STL do not say their unit: the figures are per the scene's own unit.
  const std::string u = scene.unit.empty() ? "unit" : scene.unit;
  j["units"] = {{"length", scene.unit.empty() ? "the scene's own unit (the file does not say which)" : scene.unit},
                {"lightmap", "W/(sr*" + u + "^2) per unit albedo: irradiance / pi, linear RGB"},
                {"emission", "W/(sr*" + u + "^2), radiance"}};
  j["texel"] = {{"rgb", "irradiance / pi: outgoing radiance = albedo * rgb (+ emission)"},
                {"alpha", "fraction of the texel covered by charts (0 in gutters; dilated and push-pull "
                          "filled texels have rgb but alpha 0)"},
                {"png", "rgb * exposure, clamped to [0,1], sRGB-encoded, alpha 255"},
                {"glb", "scene.glb's images: srgb(rgb / gltfMaxValue), MOZ_lightmap and extras intensity = pi * gltfMaxValue"}};
  // Groups in RadiosityResult order: page 0's lightmaps; every page has the same groups.
  std::vector<const Lightmap*> page0;
  for (const Lightmap& lm : r.lightmaps)
    if (lm.page == 0) page0.push_back(&lm);
  j["gltf"] = {{"mozLightmap", page0.size() > 1 ? "mix of all groups at weight 1" : "the only group"},
               {"groups", "materials' extras.radatlas.lightmaps: [{group, index, texCoord, intensity}]"}};
  j["exposure"] = r6(o.exposure);
  ordered_json groups = ordered_json::array();
  for (size_t g = 0; g < page0.size(); ++g) {
    const Lightmap& lm = *page0[g];
    const std::string stem = groupFileStem(lm.group);
    double power = g < r.radiosity.groups.size() ? r.radiosity.groups[g].emittedPower : 0;
    groups.push_back({{"name", lm.group},
                      {"exr", "lightmap_" + stem + ".exr"},
                      {"png", "lightmap_" + stem + ".png"},
                      {"vertex", "vertex_" + stem + ".bin"},
                      {"mipLevels", lm.levels.size()},
                      {"emittedPower", r6(power)},
                      {"gltfMaxValue", r6(lightmapMaxValue(lm))}});
  }
  j["groups"] = groups;
  const AtlasReport& a = r.atlas.report;
  j["atlas"] = {{"width", r.atlas.width},         {"height", r.atlas.height},     {"pages", r.atlas.pages},
                {"charts", a.charts},             {"initialCharts", a.initialCharts},
                {"splits", {{"overlap", a.splitsOverlap}, {"distortion", a.splitsDistortion},
                            {"fill", a.splitsFill}, {"closed", a.splitsClosed}, {"size", a.splitsSize},
                            {"pack", a.splitsPack}}},
                {"merges", a.chartMerges},        {"unmergedKept", a.unmergedKept},
                {"utilization", r6(a.utilization)}, {"l2Stretch", r6(a.l2Stretch)},
                {"linfStretch", r6(a.linfStretch)}, {"texelsPerUnit", r6(a.texelsPerUnit)},
                {"padding", r6(o.atlas.padding)},  {"seed", o.atlas.seed}};
  const RadiosityReport& rr = r.radiosity.report;
  j["radiosity"] = {{"elements", rr.elements},
                    {"units", rr.units},
                    {"elementSize", r6(rr.elementSize)},
                    {"elementSizeCoarsened", rr.elementSizeCoarsened},
                    {"iterations", rr.iterations},
                    {"finalResidual", rr.residuals.empty() ? 0.0 : r6(rr.residuals.back())},
                    {"hemicubes", rr.hemicubes},
                    {"visibility", rr.visibility},  // which form-factor path ran: "gpu raster" or "embree rays"
                    {"groups", r.radiosity.groups.size()},
                    {"warnings", rr.warnings}};
  const LightmapReport& lr = r.lightmapReport;
  j["lightmap"] = {{"method", lr.method},
                   {"backend", lr.backend},
                   {"texels", lr.texels},
                   {"directEvaluated", lr.directEvaluated},
                   {"gathered", lr.gathered},
                   {"interpolated", lr.interpolated},
                   {"invalid", lr.invalid},
                   {"unfilled", lr.unfilled},
                   {"rays", lr.rays}};
  // The estimate depends on the inputs, options and device kind only; what it was compared with
  // (MemAvailable) changes from run to run, so it is in bake-timings.json.
  j["memory"] = {{"estimatedBytes", std::llround(r.memory.estimatedBytes)},
                 {"hostBytes", std::llround(r.memory.hostBytes)},
                 {"deviceBytes", std::llround(r.memory.deviceBytes)},
                 {"availableBytes", "bake-timings.json"}};
  j["mesh"] = {{"inputTriangles", r.mesh.inputTriangles},
               {"triangles", r.mesh.triangles.size()},
               {"zeroAreaRemoved", r.mesh.zeroAreaRemoved()},
               {"duplicatesRemoved", r.mesh.duplicatesRemoved()}};
  const RadiosityOptions& ro = o.radiosity;
  j["options"] = {{"res", {o.atlas.width, o.atlas.height}},
                  {"padding", r6(o.atlas.padding)},
                  {"seed", o.atlas.seed},
                  {"dilation", o.lightmap.dilation},
                  {"mipmaps", o.lightmap.mipmaps},
                  {"exposure", r6(o.exposure)},
                  {"obj", o.writeObj},
                  {"radiosity", {{"maxElementSize", r6(ro.maxElementSize)}, {"texelSize", r6(ro.texelSize)},
                                 {"elementTexels", r6(ro.elementTexels)}, {"elementBudget", ro.elementBudget},
                                 {"hemicubeResolution", ro.hemicubeResolution},
                                 {"refineHemicubeResolution", ro.refineHemicubeResolution}, {"tolerance", r6(ro.tolerance)},
                                 {"bounces", ro.bounces}, {"gpuVisibility", ro.useGpuVisibility}}}};
  if (scene.camera) {
    const Camera& c = *scene.camera;
    // World positions: the scene's are less Scene::origin.
    const glm::dvec3 eye = scene.world(c.eye), target = scene.world(c.target);
    j["camera"] = {{"eye", {eye.x, eye.y, eye.z}},
                   {"target", {target.x, target.y, target.z}},
                   {"up", {c.up.x, c.up.y, c.up.z}},
                   {"verticalFovDegrees", c.verticalFovDegrees}};
  }
  j["files"] = {{"scene", "scene.glb"}, {"obj", o.writeObj ? "scene.obj" : ""}, {"timings", "bake-timings.json"}};
  // Density mode (docs/LIGHTMAPS.md): the pages, their files, and the page of every triangle. A
  // fixed-page bake leaves them out, so that its bake.json is the one it always was.
  if (o.atlas.width == 0 || r.atlas.pages > 1) {
    j["atlas"]["pageChoice"] = a.pageChoice;
    j["options"].erase("res");
    j["options"]["texelsPerUnit"] = r6(o.atlas.texelsPerUnit);
    j["options"]["maxRes"] = o.atlas.maxResolution;
    j["options"]["maxPages"] = o.maxPages;
    ordered_json pages = ordered_json::array();
    for (uint32_t p = 0; p < std::max(1u, r.atlas.pages); ++p) {
      ordered_json files = ordered_json::array();
      for (const Lightmap& lm : r.lightmaps)
        if (lm.page == p) {
          const std::string stem = lightmapFileStem(lm.group, p);
          files.push_back({{"group", lm.group},
                           {"exr", "lightmap_" + stem + ".exr"},
                           {"png", "lightmap_" + stem + ".png"},
                           {"gltfMaxValue", r6(lightmapMaxValue(lm))}});
        }
      pages.push_back({{"index", p}, {"width", r.atlas.width}, {"height", r.atlas.height}, {"lightmaps", files}});
    }
    j["pages"] = pages;
    // scene.glb's nodes (objects with triangles, in order) and their primitives (gltfTriangleOrder:
    // runs of one material and page), so that a reader knows the page of every triangle.
    ordered_json objects = ordered_json::array();
    static const std::vector<uint32_t> kNone;
    for (size_t oi = 0; oi < scene.objects.size(); ++oi) {
      const Object& obj = scene.objects[oi];
      if (obj.triangles.empty()) continue;
      const std::vector<uint32_t>& tp = oi < r.lightmapPages.size() ? r.lightmapPages[oi] : kNone;
      auto pageOf = [&](uint32_t t) { return t < tp.size() ? tp[t] : 0u; };
      auto materialOf = [&](uint32_t t) { return t < obj.triangleMaterial.size() ? obj.triangleMaterial[t] : 0u; };
      ordered_json prims = ordered_json::array();
      const std::vector<uint32_t> order = gltfTriangleOrder(obj, r.atlas.pages > 1 ? tp : kNone);
      for (size_t i = 0; i < order.size();) {
        size_t k = i;
        while (k < order.size() && pageOf(order[k]) == pageOf(order[i]) && materialOf(order[k]) == materialOf(order[i])) ++k;
        prims.push_back({{"material", materialOf(order[i])}, {"page", pageOf(order[i])}, {"triangles", k - i}});
        i = k;
      }
      objects.push_back({{"name", obj.name}, {"primitives", prims}});
    }
    j["objects"] = objects;
  }
  if (!r.warnings.empty()) j["warnings"] = r.warnings;
  return j.dump(2) + "\n";
}

}  // namespace radatlas
