// bakeScene: the whole pipeline after import, stage by stage, with its timings.
#include <cctype>
#include <cmath>

#include "bake/pages.h"
#include "core/timer.h"
#include "radatlas/bake.h"

namespace radatlas {

std::string groupFileStem(const std::string& group) {
  std::string s = group.empty() ? "default" : group;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) c = '_';
  return s;
}

BakeResult bakeScene(gpu::Context& gpu, const Scene& scene, const BakeOptions& options, const Progress& progress) {
  if (scene.triangleCount() == 0) throw Error((scene.source.empty() ? std::string("bakeScene") : scene.source) + ": the scene has no triangles to bake");
  bake::checkPageOptions(options);
  if (!(options.exposure >= 0) || !std::isfinite(options.exposure)) throw Error("bakeScene: BakeOptions::exposure must be finite and >= 0");
  BakeResult r;
  const auto start = Clock::now();
  auto t = Clock::now();
  // What the import left or replaced (a material library not found, faces skipped) comes first.
  r.warnings = scene.warnings;
  report(progress, "prepare", 0.0);
  r.mesh = prepareMesh(scene, options.prepare);
  report(progress, "prepare", 1.0);
  r.timings.prepare = since(t);
  if (r.mesh.triangles.empty()) throw Error((scene.source.empty() ? std::string("bakeScene") : scene.source) + ": no triangle with an area is left to bake");
  // The peak memory, estimated and checked before the atlas: a bake that cannot fit is refused
  // in milliseconds rather than swapping or being killed minutes later.
  r.memory = estimateBakeMemory(gpu, scene, r.mesh, options);
  checkBakeMemory(r.memory);

  t = Clock::now();
  r.atlas = bake::buildBakeAtlas(gpu, r.mesh, options, progress, r.warnings);
  for (const std::string& w : r.atlas.report.warnings) r.warnings.push_back(w);
  r.timings.atlas = since(t);

  t = Clock::now();
  RadiosityOptions ro = options.radiosity;
  if (ro.texelSize <= 0 && r.atlas.report.texelsPerUnit > 0) ro.texelSize = float(1.0 / r.atlas.report.texelsPerUnit);
  r.radiosity = solveRadiosity(gpu, scene, r.mesh, ro, progress);
  r.timings.radiosity = since(t);

  t = Clock::now();
  LightmapOptions lo = options.lightmap;
  if (lo.dilation == 0) lo.dilation = std::max(2u, uint32_t(std::ceil(std::max(0.0f, options.atlas.padding))));
  r.lightmaps = bakeLightmaps(gpu, scene, r.mesh, r.atlas, r.radiosity, lo, progress, &r.lightmapReport);
  r.lightmapUVs = inputLightmapUVs(scene, r.mesh, r.atlas);
  r.lightmapPages = inputLightmapPages(scene, r.mesh, r.atlas);
  r.vertexValues = inputVertexValues(scene, r.mesh, r.radiosity);
  r.timings.lightmap = since(t);
  // The EXRs hold half floats: a texel past their range is written as the largest one (files.cpp).
  for (const Lightmap& lm : r.lightmaps) {
    size_t over = 0;
    float top = 0;
    for (const LightmapLevel& l : lm.levels)
      for (const glm::vec4& v : l.texels) {
        const float m = std::max({v.x, v.y, v.z});
        if (m > kLightmapExrMax) ++over, top = std::max(top, m);
      }
    if (over > 0) {
      char b[320];
      std::snprintf(b, sizeof b, "lightmap group '%s' page %u: %zu texels reach %g, past the half-float EXR's largest value %g; "
                    "the EXR holds %g there (the PNG and scene.glb are normalised, unaffected): lower the lights' "
                    "intensities or express them in smaller units",
                    lm.group.c_str(), unsigned(lm.page), over, double(top), double(kLightmapExrMax), double(kLightmapExrMax));
      r.warnings.push_back(b);
    }
  }
  r.timings.total = since(start);
  return r;
}

}  // namespace radatlas
