// `radatlas bake [SCENE] -o OUTDIR`: import, prepare, atlas, radiosity, lightmaps; writes the
// bake directory (docs/LIGHTMAPS.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "cli/cli.h"

namespace radatlas::cli {

namespace {

struct BakeArgs {
  std::string scene, out, lights, res = "1024", memoryLimit = "0";
  double texelsPerUnit = 0;  // density mode when given (instead of --res)
  uint32_t maxRes = AtlasOptions{}.maxResolution, maxPages = BakeOptions{}.maxPages;
  float padding = 2.0f, exposure = 1.0f;
  int64_t seed = 1;  // signed, so that "-1" is refused rather than wrapped to 2^64 - 1
  bool obj = false, noMips = false, cpuVisibility = false;
  uint32_t dilation = 0, hemicube = RadiosityOptions{}.hemicubeResolution, bounces = 0;
  uint32_t refineHemicube = RadiosityOptions{}.refineHemicubeResolution;
  float tolerance = RadiosityOptions{}.tolerance, elementTexels = RadiosityOptions{}.elementTexels;
  uint32_t elementBudget = RadiosityOptions{}.elementBudget;
  bool noGather = false;
  uint32_t gatherRays = GatherOptions{}.indirectRays;
  std::string gatherBackend = "auto";
  CLI::Option* gatherRaysFlag = nullptr;   // to tell a given --gather-rays from the default
};

// Upper bounds of the bake's options, from what a bake can use (docs/CLI.md):
// - --res 8192: a lightmap group holds 16-byte float texels, 1 GiB at 8192^2 before mips,
//   dilation and the EXR/PNG encodings (several times that at the peak); beyond it one group
//   alone exceeds the memory of the machines this runs on.
// - --bounces 10000: the light left after n bounces is at most rho^n; float radiosity cannot
//   resolve less than 2^-24 of the total, which takes 1650 bounces at rho 0.99 and 10000 at
//   rho 0.9983. More only repeats the same numbers (and a million ran for minutes).
// - --hemicube 1024: 3 * 1024^2 = 3.1 million delta form factors per element, 150 per element
//   of the default budget of 20000; finer cubes change nothing measurable, and every step up
//   multiplies the visibility time by 4 (4096 ran for minutes).
// - --element-budget 1048576: each element is one hemicube render and one row of form
//   factors; a million is already minutes of visibility and gigabytes of rows.
// - --max-pages 256: the device's guaranteed image array layers (the renderer holds every page of
//   every group in one array), and 256 pages of 4096^2 are already 64 GiB of float texels.
constexpr uint32_t kMaxBakeRes = 8192, kMaxBounces = 10000, kMaxHemicube = 1024, kMaxElementBudget = 1u << 20;
constexpr uint32_t kMaxBakePages = 256;

// Refuses an output directory that holds one of the inputs: the bake writes its files there
// (scene.glb, bake.json, lightmap_*, ...), and replaces the directory as a whole.
void refuseInputsInside(const std::string& outDir, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path out = fs::weakly_canonical(fs::absolute(outDir), ec);
  if (ec) return;
  for (const std::string& in : inputs) {
    const fs::path p = fs::weakly_canonical(fs::absolute(in), ec);
    if (ec) continue;
    auto o = out.begin(), i = p.begin();
    for (; o != out.end() && i != p.end(); ++o, ++i)
      if (*o != *i) break;
    if (o == out.end())
      throw Error("-o: " + outDir + " holds an input of this command (" + in +
                  "); the bake writes its files there, choose another output directory");
  }
}

// "--memory-limit N[K|M|G]": bytes, or binary kilo/mega/gigabytes; 0 = the machine's available memory.
uint64_t parseMemoryLimit(const std::string& text) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  double scale = 1;
  const std::string rest = text.substr(used);
  if (rest == "K" || rest == "k") scale = 1024.0;
  else if (rest == "M" || rest == "m") scale = 1024.0 * 1024.0;
  else if (rest == "G" || rest == "g") scale = 1024.0 * 1024.0 * 1024.0;
  else if (!rest.empty()) used = 0;
  const double bytes = v * scale;
  if (used == 0 || !std::isfinite(bytes) || bytes < 0 || bytes > 1e18)
    throw Error("--memory-limit " + text + ": expected bytes with an optional K, M or G suffix (0 = available memory)");
  return uint64_t(bytes);
}

}  // namespace

void registerBake(CLI::App& app, Globals& g) {
  CLI::App* cmd = app.add_subcommand("bake", "Bake radiosity lightmaps for a scene (or the built-in Cornell box)");
  auto* a = new BakeArgs;  // lives as long as the app (CLI11 binds by reference)
  cmd->add_option("SCENE", a->scene, "OBJ, PLY, OFF, STL, glTF or GLB; omitted or 'cornell' = built-in Cornell box")->check(nonEmptyPath());
  cmd->add_option("-o,--output", a->out, "Output directory (created)")->required()->check(nonEmptyPath());
  CLI::Option* resOpt =
      cmd->add_option("--res", a->res, "Lightmap size: N or WxH texels (one page)")->capture_default_str();
  CLI::Option* tpuOpt = cmd->add_option("--texels-per-unit", a->texelsPerUnit,
                                        "Texel density instead of --res: as many pages as the charts need");
  CLI::Option* maxResOpt =
      cmd->add_option("--max-res", a->maxRes, "With --texels-per-unit: largest page side, texels")->capture_default_str();
  CLI::Option* maxPagesOpt =
      cmd->add_option("--max-pages", a->maxPages,
                      "With --texels-per-unit: most pages; more lower the density (with a warning)")
          ->capture_default_str();
  cmd->add_option("--padding", a->padding, "Gutter between charts, texels")->check(numberIn(0.0, 64.0))->capture_default_str();
  cmd->add_option("--lights", a->lights, "Lights file (JSON, docs/LIGHTS.md)")->check(nonEmptyPath());
  cmd->add_option("--seed", a->seed, "Atlas segmentation seed")->check(seedNumber())->capture_default_str();
  cmd->add_option("--exposure", a->exposure, "Exposure of the PNG previews (and the GLB's lightmap images)")
      ->check(numberIn(0.0, 1e6))->capture_default_str();
  cmd->add_flag("--obj", a->obj, "Also write scene.obj (+ scene.mtl)");
  cmd->add_option("--dilation", a->dilation, "Texels to grow charts into the gutter; 0 = ceil(padding)");
  cmd->add_flag("--no-mips", a->noMips, "Write only level 0 to the EXR");
  cmd->add_option("--hemicube", a->hemicube, "Hemicube resolution (pixels per side of the top face)")
      ->check(CLI::Range(8u, kMaxHemicube))->capture_default_str();
  cmd->add_option("--refine-hemicube", a->refineHemicube,
                  "Hemicube resolution for elements made by refinement (even; 0 = half of --hemicube)")
      ->capture_default_str();
  cmd->add_option("--tolerance", a->tolerance, "Stop when unshot power < tolerance * initial power")
      ->check(numberIn(1e-9, 1.0))->capture_default_str();
  cmd->add_option("--bounces", a->bounces, "Exactly this many bounces instead of converging (0 = converge)");
  cmd->add_option("--element-texels", a->elementTexels,
                  "Largest radiosity element, in lightmap texels (0 = from --element-budget alone)")
      ->check(numberIn(0.0, 1024.0))->capture_default_str();
  cmd->add_option("--element-budget", a->elementBudget, "Most radiosity solve units (clusters of elements)")
      ->capture_default_str();
  cmd->add_flag("--no-gather", a->noGather,
                "Lightmaps from the splat of the element solution only (no per-texel final gather)");
  a->gatherRaysFlag = cmd->add_option("--gather-rays", a->gatherRays, "Hemisphere rays per gathered texel (cpu back end)")
      ->check(CLI::Range(1u, 4096u))->capture_default_str();
  cmd->add_option("--gather-backend", a->gatherBackend,
                  "Final gather's indirect pass: cpu (Embree rays), gpu (raster hemicubes), auto (gpu on a GPU, "
                  "cpu on a CPU device such as lavapipe)")
      ->check(CLI::IsMember({"auto", "cpu", "gpu"}))->capture_default_str();
  cmd->add_option("--memory-limit", a->memoryLimit,
                  "Refuse the bake when its estimated peak memory exceeds this (bytes, or N K/M/G; 0 = available memory)")
      ->capture_default_str();
  cmd->add_flag("--cpu-visibility", a->cpuVisibility, "Form factors by Embree ray casting instead of GPU hemicubes");
  addInputFlags(cmd, g);
  cmd->callback([&g, a, resOpt, tpuOpt, maxResOpt, maxPagesOpt] {
    BakeOptions o;
    const bool density = tpuOpt->count() > 0;
    if (density && resOpt->count() > 0)
      throw Error("--res and --texels-per-unit exclude each other (a fixed page, or a density on as many pages as needed)");
    if (!density && (maxResOpt->count() > 0 || maxPagesOpt->count() > 0))
      throw Error(std::string(maxResOpt->count() ? "--max-res" : "--max-pages") + " needs --texels-per-unit");
    if (density) {
      if (!(a->texelsPerUnit > 0) || !std::isfinite(float(a->texelsPerUnit)))
        throw Error("--texels-per-unit must be a positive number");
      // The same bound as --res: a page of 8192^2 float texels is 1 GiB per light group.
      if (a->maxRes < 16 || a->maxRes > kMaxBakeRes)
        throw Error("--max-res " + std::to_string(a->maxRes) + " is outside 16.." + std::to_string(kMaxBakeRes));
      if (a->maxPages < 1 || a->maxPages > kMaxBakePages)
        throw Error("--max-pages " + std::to_string(a->maxPages) + " is outside 1.." + std::to_string(kMaxBakePages));
      o.atlas.width = o.atlas.height = 0;
      o.atlas.texelsPerUnit = float(a->texelsPerUnit);
      o.atlas.maxResolution = a->maxRes;
      o.maxPages = a->maxPages;
    } else {
      parseResolution("--res", a->res, 16, kMaxBakeRes, o.atlas.width, o.atlas.height);
    }
    o.atlas.padding = a->padding;
    if (a->seed < 0) throw Error("--seed must be >= 0");
    o.atlas.seed = uint64_t(a->seed);
    if (a->bounces > kMaxBounces)
      throw Error("--bounces " + std::to_string(a->bounces) + " is more than " + std::to_string(kMaxBounces) +
                  " (0 = converge to --tolerance)");
    if (a->hemicube % 2) throw Error("--hemicube must be even");
    if (a->refineHemicube != 0 && (a->refineHemicube < 8 || a->refineHemicube > kMaxHemicube || a->refineHemicube % 2))
      throw Error("--refine-hemicube must be 0 or even in 8.." + std::to_string(kMaxHemicube));
    if (a->elementBudget < 1 || a->elementBudget > kMaxElementBudget)
      throw Error("--element-budget must be in 1.." + std::to_string(kMaxElementBudget));
    o.exposure = a->exposure;
    o.writeObj = a->obj;
    o.lightmap.dilation = a->dilation;
    o.lightmap.mipmaps = !a->noMips;
    o.radiosity.hemicubeResolution = a->hemicube;
    o.radiosity.refineHemicubeResolution = a->refineHemicube;
    o.radiosity.tolerance = a->tolerance;
    o.radiosity.bounces = a->bounces;
    o.radiosity.elementTexels = a->elementTexels;
    o.radiosity.elementBudget = a->elementBudget;
    o.radiosity.useGpuVisibility = !a->cpuVisibility;
    o.lightmap.gather.enabled = !a->noGather;
    o.lightmap.gather.indirectRays = a->gatherRays;
    o.lightmap.gather.backend = a->gatherBackend == "gpu"   ? GatherBackend::Gpu
                                : a->gatherBackend == "cpu" ? GatherBackend::Cpu
                                                            : GatherBackend::Auto;
    o.memoryLimitBytes = parseMemoryLimit(a->memoryLimit);

    ProgressPrinter progress(g);
    auto cb = progress.callback();
    const auto t0 = std::chrono::steady_clock::now();
    report(cb, "import", 0.0);
    Scene scene = loadScene(a->scene, g);
    {
      std::vector<std::string> inputs = sceneInputs(scene);
      if (!a->lights.empty()) inputs.push_back(a->lights);
      refuseInputsInside(a->out, inputs);
    }
    if (!a->lights.empty()) loadLightsFile(a->lights, scene);
    // File names and the directory to replace, checked before the work rather than after it.
    checkBakeDirectory(a->out, lightGroups(scene), density ? 0 : 1);
    report(cb, "import", 1.0);
    const double importSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    auto gpu = makeGpu(g);
    BakeResult r = bakeScene(*gpu, scene, o, cb);
    for (const std::string& w : r.warnings) warn(g, w);
    for (const std::string& w : r.radiosity.report.warnings) warn(g, w);
    // The GPU back end has no rays: say so rather than ignore the flag.
    if (a->gatherRaysFlag->count() > 0 && r.lightmapReport.backend == "gpu")
      warn(g, "--gather-rays has no effect on the gpu back end of the final gather (one hemicube of " +
                  std::to_string(o.lightmap.gather.hemicubeResolution) +
                  "^2 per gathered texel); --gather-backend cpu uses it");
    report(cb, "write", 0.0);
    writeBakeDirectory(a->out, scene, r, o);
    report(cb, "write", 1.0);
    progress.finish();
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const AtlasReport& ar = r.atlas.report;
    const RadiosityReport& rr = r.radiosity.report;
    if (g.json) {
      nlohmann::ordered_json j;
      j["output"] = a->out;
      j["source"] = scene.source;
      j["device"] = gpu::deviceName(*gpu);
      j["triangles"] = r.mesh.triangles.size();
      j["atlas"] = {{"width", r.atlas.width}, {"height", r.atlas.height}, {"pages", r.atlas.pages},
                    {"charts", ar.charts}, {"utilization", ar.utilization}, {"texelsPerUnit", ar.texelsPerUnit},
                    {"pageChoice", ar.pageChoice}};
      j["radiosity"] = {{"elements", rr.elements}, {"units", rr.units}, {"elementSize", rr.elementSize},
                        {"iterations", rr.iterations}, {"visibility", rr.visibility},
                        {"finalResidual", rr.residuals.empty() ? 0.0 : rr.residuals.back()},
                        {"warnings", rr.warnings}};
      const LightmapReport& lr = r.lightmapReport;
      j["lightmap"] = {{"method", lr.method}, {"backend", lr.backend}, {"texels", lr.texels}, {"gathered", lr.gathered},
                       {"interpolated", lr.interpolated}, {"invalid", lr.invalid}, {"rays", lr.rays},
                       {"hemicubes", lr.hemicubes}, {"gpuSeconds", lr.secondsGpu}};
      nlohmann::ordered_json groups = nlohmann::ordered_json::array();
      for (const Lightmap& lm : r.lightmaps)
        if (lm.page == 0) groups.push_back(lm.group);
      j["groups"] = groups;
      std::vector<std::string> warnings = r.warnings;
      warnings.insert(warnings.end(), rr.warnings.begin(), rr.warnings.end());
      for (std::string& w : warnings) w = flagMessage(w);
      j["warnings"] = warnings;
      j["memory"] = {{"estimatedBytes", std::llround(r.memory.estimatedBytes)},
                     {"availableBytes", std::llround(r.memory.availableBytes)}};
      j["seconds"] = {{"import", importSeconds},    {"prepare", r.timings.prepare}, {"atlas", r.timings.atlas},
                      {"radiosity", r.timings.radiosity}, {"lightmap", r.timings.lightmap}, {"total", total}};
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    const std::string pagesText = r.atlas.pages > 1 ? std::to_string(r.atlas.pages) + " pages of " : "";
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "baked %s -> %s\n"
                  "  triangles     %zu (of %u input)\n"
                  "  atlas         %s%ux%u, %zu charts, utilization %.1f%%, %.4g texels/unit\n"
                  "  radiosity     %zu elements in %zu units of <= %.3g, %zu iterations, residual %.3g\n"
                  "  lightmap      %s%s: %zu texels, %zu gathered, %zu interpolated, %zu invalid (filled)\n"
                  "  light groups  %zu\n"
                  "  memory        estimated peak %.0f MiB of %.0f MiB available\n"
                  "  seconds       import %.2f  prepare %.2f  atlas %.2f  radiosity %.2f  lightmap %.2f  total %.2f\n",
                  scene.source.c_str(), a->out.c_str(), r.mesh.triangles.size(), r.mesh.inputTriangles,
                  pagesText.c_str(), r.atlas.width, r.atlas.height, ar.charts, 100.0 * ar.utilization, ar.texelsPerUnit, rr.elements,
                  rr.units, rr.elementSize, rr.iterations, rr.residuals.empty() ? 0.0 : rr.residuals.back(), r.lightmapReport.method.c_str(),
                  r.lightmapReport.backend.empty() ? "" : (" on " + r.lightmapReport.backend).c_str(),
                  r.lightmapReport.texels, r.lightmapReport.gathered, r.lightmapReport.interpolated,
                  r.lightmapReport.invalid, r.lightmaps.size() / std::max(1u, r.atlas.pages),
                  r.memory.estimatedBytes / 1048576.0, r.memory.availableBytes / 1048576.0, importSeconds,
                  r.timings.prepare, r.timings.atlas, r.timings.radiosity, r.timings.lightmap, total);
    print(g, buf);
  });
}

}  // namespace radatlas::cli
