// writeBakeDirectory: lightmaps, vertex colours, scene.glb (+ OBJ), bake.json and timings.
#include <cstring>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "core/file.h"
#include "core/timer.h"
#include "radatlas/bake.h"
#include "radatlas/export.h"

namespace radatlas {

std::vector<glm::vec3> vertexValuesInGltfOrder(const Scene& scene, const std::vector<std::vector<glm::vec3>>& values,
                                               const std::vector<std::vector<uint32_t>>* pages) {
  std::vector<glm::vec3> out;
  static const std::vector<uint32_t> kNoPages;
  for (size_t o = 0; o < scene.objects.size() && o < values.size(); ++o) {
    const Object& obj = scene.objects[o];
    if (obj.triangles.empty()) continue;
    for (uint32_t t : gltfTriangleOrder(obj, pages && o < pages->size() ? (*pages)[o] : kNoPages))
      for (int k = 0; k < 3; ++k) out.push_back(3 * size_t(t) + k < values[o].size() ? values[o][3 * t + k] : glm::vec3(0));
  }
  return out;
}

namespace {

ExportLightmap glbLightmap(const Lightmap& lm, bool mix) {
  // Normalised by its maximum, so that the 8-bit image clips nothing; MOZ_lightmap viewers compute
  // albedo * png * intensity / pi, so intensity = pi * max gives back albedo * rgb.
  float scale = lightmapMaxValue(lm);
  if (!(scale > 0.0f)) scale = 1.0f;
  ExportLightmap el;
  el.group = lm.group;
  el.mix = mix;
  el.page = lm.page;
  el.png = encodeLightmapPng(lm, 1.0f / scale);
  el.intensity = float(3.14159265358979323846 * double(scale));
  return el;
}

}  // namespace

void writeBakeDirectory(const std::string& dir, const Scene& scene, const BakeResult& r, const BakeOptions& o) {
  const auto t = Clock::now();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) throw Error(dir + ": cannot create the output directory", Error::System);
  const std::filesystem::path d(dir);
  std::map<std::string, std::string> seen;
  for (const Lightmap& lm : r.lightmaps) {
    std::string stem = groupFileStem(lm.group);
    if (seen.count(stem))
      throw Error(dir + ": light groups '" + seen[stem] + "' and '" + lm.group + "' map to the same file name");
    seen[stem] = lm.group;
  }
  ExportOptions eo;
  eo.lightmapUVs = &r.lightmapUVs;
  for (size_t g = 0; g < r.lightmaps.size(); ++g) {
    const Lightmap& lm = r.lightmaps[g];
    const std::string stem = groupFileStem(lm.group);
    writeLightmapExr((d / ("lightmap_" + stem + ".exr")).string(), lm);
    const std::vector<uint8_t> png = encodeLightmapPng(lm, o.exposure);
    writeFileAtomic((d / ("lightmap_" + stem + ".png")).string(), png.data(), png.size());
    eo.lightmaps.push_back(glbLightmap(lm, false));
    // vertex_<g>.bin: "RAVX", u32 version 1, u32 vertex count, then float32 rgb per vertex of
    // scene.glb (little-endian).
    std::vector<glm::vec3> vv = g < r.vertexValues.size() ? vertexValuesInGltfOrder(scene, r.vertexValues[g])
                                                          : std::vector<glm::vec3>{};
    std::vector<uint8_t> bin(12 + vv.size() * 12);
    const uint32_t head[3] = {0x58564152u /* "RAVX" */, 1u, uint32_t(vv.size())};
    std::memcpy(bin.data(), head, 12);
    if (!vv.empty()) std::memcpy(bin.data() + 12, vv.data(), vv.size() * 12);
    writeFileAtomic((d / ("vertex_" + stem + ".bin")).string(), bin.data(), bin.size());
  }
  // With several groups MOZ_lightmap shows their mix at weight 1 (what `radatlas render` shows by
  // default); each group stays reachable through the materials' extras.radatlas.lightmaps.
  if (r.lightmaps.size() > 1) eo.lightmaps.push_back(glbLightmap(mixLightmaps(r.lightmaps), true));
  // glTF requires TEXCOORD_n to be continuous from 0: an object without material UVs would carry
  // TEXCOORD_1 alone (a glTF-Validator error), so it gets the lightmap UVs as TEXCOORD_0 too. Its
  // materials have no UVs to use, so nothing it shows changes.
  Scene exported = scene;
  for (size_t oi = 0; oi < exported.objects.size(); ++oi) {
    Object& obj = exported.objects[oi];
    if (obj.cornerUVs.empty() && !obj.triangles.empty() && oi < r.lightmapUVs.size() &&
        r.lightmapUVs[oi].size() == 3 * obj.triangles.size())
      obj.cornerUVs = r.lightmapUVs[oi];
  }
  writeGltf((d / "scene.glb").string(), exported, eo);
  if (o.writeObj) writeObj((d / "scene.obj").string(), scene, eo);
  const std::string js = bakeJson(scene, r, o);
  writeFileAtomic((d / "bake.json").string(), js.data(), js.size());

  nlohmann::ordered_json tj;
  const RadiosityReport& rr = r.radiosity.report;
  const AtlasReport& a = r.atlas.report;
  tj["seconds"] = {{"prepare", r.timings.prepare}, {"atlas", r.timings.atlas},   {"radiosity", r.timings.radiosity},
                   {"lightmap", r.timings.lightmap}, {"write", since(t)}, {"total", r.timings.total + since(t)}};
  tj["lightmap"] = {{"splat", r.lightmapReport.secondsSplat}, {"gather", r.lightmapReport.secondsGather}};
  tj["atlas"] = {{"charts", a.secondsCharts}, {"param", a.secondsParam}, {"validate", a.secondsValidate},
                 {"pack", a.secondsPack}, {"total", a.secondsTotal}};
  tj["radiosity"] = {{"elements", rr.secondsElements}, {"formFactors", rr.secondsFormFactors},
                     {"solve", rr.secondsSolve},       {"direct", rr.secondsDirect},
                     {"total", rr.secondsTotal},       {"hemicubePixelsPerSecond", rr.hemicubePixelsPerSecond}};
  const std::string ts = tj.dump(2) + "\n";
  writeFileAtomic((d / "bake-timings.json").string(), ts.data(), ts.size());
}

}  // namespace radatlas
