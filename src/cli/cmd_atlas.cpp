// `radatlas atlas MESH -o OUT`: lightmap atlas of a mesh (charts, LSCM, GPU validation,
// segmentation, packing), written as OBJ (vt = lightmap UVs) or glTF (TEXCOORD_1).
#include <algorithm>
#include <cstdio>
#include <future>

#include "cli/cli.h"
#include "core/file.h"

namespace radatlas::cli {

namespace {

struct AtlasArgs {
  std::string mesh, out, res, reportPath, debugPng;
  float padding = 2.0f;
  double texelsPerUnit = 0.0;
  uint32_t maxRes = 4096;
  int64_t seed = 1;  // signed, so that "-1" is refused rather than wrapped to 2^64 - 1
  double crease = -1, maxDistortion = -1, minFill = -1, maxStretch = -1;
  bool noMaterialCuts = false;
  bool noPackSplits = false;
  bool noMerges = false;
  bool noRowCuts = false;
  bool noEighthTurns = false;
  bool noTubeTrial = false;
  std::string validateOn = "auto";
  uint32_t minChartTexels = AtlasOptions{}.minChartTexels;
  float longChartShare = AtlasOptions{}.longChartShare;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

bool endsWith(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

}  // namespace

void registerAtlas(CLI::App& app, Globals& g) {
  CLI::App* cmd = app.add_subcommand("atlas", "Build a lightmap texture atlas and write the mesh with lightmap UVs");
  auto* a = new AtlasArgs;  // lives as long as the app (CLI11 binds by reference)
  cmd->add_option("MESH", a->mesh, "OBJ, PLY, OFF, STL, glTF or GLB file ('cornell' = built-in scene)")->check(nonEmptyPath())->required();
  cmd->add_option("-o,--output", a->out, "Output mesh: .obj (vt = lightmap UVs) or .gltf/.glb (TEXCOORD_1)")->required()->check(nonEmptyPath());
  cmd->add_option("--res", a->res, "Atlas size W or WxH in texels (default 1024); one uniform density, the largest that fits");
  cmd->add_option("--padding", a->padding, "Empty texels between charts (default 2)");
  cmd->add_option("--texels-per-unit", a->texelsPerUnit, "Fixed texel density (texels per scene unit) instead of --res");
  CLI::Option* maxResOpt = cmd->add_option("--max-res", a->maxRes, "With --texels-per-unit: largest page side (default 4096)");
  cmd->add_option("--report", a->reportPath, "Write the atlas report as JSON to this file")->check(nonEmptyPath());
  cmd->add_option("--seed", a->seed, "Segmentation seed (default 1): same seed, same atlas")->check(seedNumber());
  cmd->add_option("--crease-angle", a->crease, "Cut initial charts at edges sharper than this (degrees)");
  cmd->add_option("--max-distortion", a->maxDistortion, "Area distortion bound (>= 1)");
  cmd->add_option("--max-stretch", a->maxStretch, "Per-chart L2 stretch bound (>= 1)");
  cmd->add_option("--min-fill", a->minFill, "Minimal fill ratio of a chart's minimal rectangle, in [0, 1)");
  cmd->add_option("--debug-png", a->debugPng, "Write a picture of the atlas (charts in distinct colours)")->check(nonEmptyPath());
  cmd->add_option("--min-chart-texels", a->minChartTexels,
                  "Texel centres every chart covers at least (0 = off); small charts are moved or scaled up")
      ->capture_default_str();
  CLI::Option* longShareOpt = cmd->add_option("--long-chart-share", a->longChartShare,
                  "With --res: split charts over 2:1 longer than this share of the page's longer side (0 = off)")
      ->capture_default_str();
  cmd->add_flag("--no-material-cuts", a->noMaterialCuts, "Do not cut charts at material borders");
  cmd->add_flag("--no-merges", a->noMerges,
                "Do not merge adjacent charts whose union passes every check after the splits");
  cmd->add_flag("--no-pack-splits", a->noPackSplits,
                "With --res: do not split the longest charts and pack again when few charts fill the page poorly");
  cmd->add_flag("--no-row-cuts", a->noRowCuts,
                "With --res: do not cut long charts into pieces of one page row (halve them only)");
  cmd->add_flag("--no-eighth-turns", a->noEighthTurns,
                "With --res: do not pack once more with irregular charts also turned by 45 degrees");
  cmd->add_flag("--no-tube-trial", a->noTubeTrial,
                "With --texels-per-unit: do not also try long tubes split along their length");
  cmd->add_option("--validate-on", a->validateOn,
                  "Where charts are rasterised for validation: auto (the CPU under 2M triangles, so no GPU starts), "
                  "gpu or cpu; the atlas is the same")
      ->check(CLI::IsMember({"auto", "gpu", "cpu"}))
      ->capture_default_str();
  addInputFlags(cmd, g);
  cmd->callback([&g, a, maxResOpt, longShareOpt] {
    const bool hasRes = !a->res.empty(), hasTpu = a->texelsPerUnit != 0.0;
    if (hasRes && hasTpu) throw Error("atlas: --res and --texels-per-unit exclude each other");
    // An option of the other mode would be ignored: said, as bake says it.
    if (!hasTpu && maxResOpt->count() > 0) throw Error("atlas: --max-res needs --texels-per-unit");
    if (!hasTpu && a->noTubeTrial) throw Error("atlas: --no-tube-trial needs --texels-per-unit");
    if (hasTpu) {
      const char* fixedOnly = longShareOpt->count() > 0 ? "--long-chart-share"
                              : a->noPackSplits        ? "--no-pack-splits"
                              : a->noRowCuts           ? "--no-row-cuts"
                              : a->noEighthTurns       ? "--no-eighth-turns"
                                                       : nullptr;
      if (fixedOnly) throw Error(std::string("atlas: ") + fixedOnly + " applies to a page of --res, not to --texels-per-unit");
    }
    AtlasOptions o;
    if (hasTpu) {
      o.width = o.height = 0;
      o.texelsPerUnit = float(a->texelsPerUnit);
      if (!(a->texelsPerUnit > 0) || !std::isfinite(o.texelsPerUnit)) throw Error("atlas: --texels-per-unit must be positive");
      o.maxResolution = a->maxRes;
    } else if (hasRes) {
      parseResolution("--res", a->res, 8, 16384, o.width, o.height);
    }
    if (!(a->padding >= 0 && a->padding <= 64)) throw Error("atlas: --padding must be in 0..64 texels");
    o.padding = a->padding;
    if (a->seed < 0) throw Error("atlas: --seed must be >= 0");
    o.seed = uint64_t(a->seed);
    auto optional = [](double v, const char* name, float& dst) {
      if (v == -1) return;
      if (!std::isfinite(v) || v < 0) throw Error(std::string("atlas: ") + name + " must be a non-negative number");
      dst = float(v);
    };
    optional(a->crease, "--crease-angle", o.creaseAngleDegrees);
    optional(a->maxDistortion, "--max-distortion", o.maxDistortion);
    optional(a->minFill, "--min-fill", o.minFill);
    optional(a->maxStretch, "--max-stretch", o.maxStretch);
    o.splitMaterials = !a->noMaterialCuts;
    o.packSplits = !a->noPackSplits;
    o.mergeCharts = !a->noMerges;
    o.rowCuts = !a->noRowCuts;
    o.eighthTurns = !a->noEighthTurns;
    o.tubeTrial = !a->noTubeTrial;
    o.validation = a->validateOn == "gpu" ? Validation::Gpu : a->validateOn == "cpu" ? Validation::Cpu : Validation::Auto;
    // A device named with --device is one the user wants used (and checked): auto validates there.
    if (o.validation == Validation::Auto && !g.device.empty()) o.validation = Validation::Gpu;
    if (a->minChartTexels > 65536) throw Error("atlas: --min-chart-texels must be at most 65536");
    o.minChartTexels = a->minChartTexels;
    if (!(a->longChartShare >= 0 && a->longChartShare <= 1)) throw Error("atlas: --long-chart-share must be in [0, 1]");
    o.longChartShare = a->longChartShare;
    const std::string ext = lower(a->out);
    const bool obj = endsWith(ext, ".obj"), gltf = endsWith(ext, ".gltf") || endsWith(ext, ".glb");
    if (!obj && !gltf) throw Error(a->out + ": output must end in .obj, .gltf or .glb");

    ProgressPrinter progress(g);
    auto cb = progress.callback();
    // The Vulkan driver starts (0.2 s on lavapipe) while the mesh is read and the first charts
    // are parameterised, when validation will need it: a forced --validate-on gpu starts it at
    // once, auto once the prepared mesh's size is known. A file error still comes first: import
    // runs on this thread.
    std::shared_future<std::shared_ptr<gpu::Context>> gpu;
    auto startGpu = [&] {
      if (!gpu.valid()) gpu = std::async(std::launch::async, [&g] { return makeGpu(g); });
    };
    if (o.validation == Validation::Gpu) startGpu();
    report(cb, "import", 0.0);
    Scene scene = loadScene(a->mesh, g);
    report(cb, "import", 1.0);
    ExportOptions eo;
    {
      std::vector<Output> outs;
      for (const std::string& f : exportFiles(a->out, eo)) outs.push_back({"-o", f});
      if (!a->reportPath.empty()) outs.push_back({"--report", a->reportPath});
      if (!a->debugPng.empty()) outs.push_back({"--debug-png", a->debugPng});
      refuseOutputsOverInputs(sceneInputs(scene), outs);
      // A device, FIFO or directory, or a folder that does not exist: refused before the work.
      for (const Output& o : outs) {
        try {
          outputTarget(o.path);
        } catch (const Error& e) {
          throw Error(o.flag + ": " + e.what(), e.kind());
        }
      }
    }
    report(cb, "prepare", 0.0);
    PrepareOptions po;
    po.cornerAttributes = false;  // the atlas and its outputs read neither normals nor material UVs
    PreparedMesh mesh = prepareMesh(scene, po);
    report(cb, "prepare", 1.0);
    // As bake refuses it: an atlas of no area would put every UV at (0, 0).
    if (mesh.triangles.empty())
      throw Error((scene.source.empty() ? a->mesh : scene.source) + ": no triangle with an area is left to build an atlas for");
    if (atlasNeedsGpu(o, mesh)) startGpu();
    Atlas atlas = buildAtlas([&]() -> gpu::Context& {
      startGpu();
      return *gpu.get();
    }, scene, mesh, o, cb);
    report(cb, "export", 0.0);
    std::vector<std::vector<glm::vec2>> uvs = inputLightmapUVs(scene, mesh, atlas);
    // Reversed faces that prepareMesh turned over are written turned over (their UVs wind with them).
    const std::vector<std::vector<uint32_t>> turned = turnedInputTriangles(mesh);
    turnInputTriangles(scene, turned);
    turnInputCorners(uvs, turned);
    eo.lightmapUVs = &uvs;
    // Several pages: each triangle's page goes with it (OBJ groups, glTF primitives).
    std::vector<std::vector<uint32_t>> pages;
    if (atlas.pages > 1) {
      pages = inputLightmapPages(scene, mesh, atlas);
      eo.lightmapPages = &pages;
    }
    if (obj) writeObj(a->out, scene, eo);
    else writeGltf(a->out, scene, eo);
    report(cb, "export", 1.0);
    std::vector<std::string> pngs;
    if (!a->debugPng.empty()) pngs = writeAtlasDebugPngs(a->debugPng, mesh, atlas);
    progress.finish();
    // What the import left or replaced (a material library not found, faces skipped) comes first.
    atlas.report.warnings.insert(atlas.report.warnings.begin(), scene.warnings.begin(), scene.warnings.end());
    // The report (--report, --json) names the flags, as the printed warnings do.
    for (std::string& w : atlas.report.warnings) w = flagMessage(w);
    for (const std::string& w : atlas.report.warnings) warn(g, w);

    const std::string json = atlasReportJson(atlas);
    if (!a->reportPath.empty()) {
      const std::string text = json + "\n";
      writeFileAtomic(a->reportPath, text.data(), text.size());
    }
    if (g.json) {
      std::printf("%s\n", json.c_str());
      return;
    }
    const AtlasReport& r = atlas.report;
    char line[512];
    std::string out;
    std::snprintf(line, sizeof line, "%s -> %s\n", scene.source.empty() ? a->mesh.c_str() : scene.source.c_str(),
                  a->out.c_str());
    out += line;
    auto row = [&](const char* k, const std::string& v) {
      std::snprintf(line, sizeof line, "  %-22s %s\n", k, v.c_str());
      out += line;
    };
    auto num = [](const char* f, double v) {
      char b[64];
      std::snprintf(b, sizeof b, f, v);
      return std::string(b);
    };
    row("triangles", std::to_string(mesh.triangles.size()) + " prepared, " + std::to_string(mesh.inputTriangles) + " input");
    row("atlas", std::to_string(atlas.width) + "x" + std::to_string(atlas.height) + ", " + std::to_string(atlas.pages) +
                     (atlas.pages == 1 ? " page" : " pages"));
    row("charts", std::to_string(r.charts) + " (" + std::to_string(r.initialCharts) + " initial, " +
                      std::to_string(r.removedCharts) + " of removed triangles)");
    row("splits", std::to_string(r.splitsOverlap) + " overlap, " + std::to_string(r.splitsDistortion) + " distortion, " +
                      std::to_string(r.splitsFill) + " fill, " + std::to_string(r.splitsClosed) + " closed, " +
                      std::to_string(r.splitsSize) + " size, " + std::to_string(r.splitsPack) + " pack");
    if (r.chartMerges || r.unmergedKept)
      row("merges", r.unmergedKept ? std::string("none kept (the unmerged charts packed better)")
                                   : std::to_string(r.chartMerges) + " of adjacent charts that pass together");
    row("utilization", num("%.4f", r.utilization));
    if (r.overlapTexels) row("overlap texels", std::to_string(r.overlapTexels) + " (sub-texel folds inside charts)");
    row("stretch", "L2 " + num("%.5f", r.l2Stretch) + ", Linf " + num("%.4f", r.linfStretch));
    row("texels per unit", num("%.6g", r.texelsPerUnit));
    row("page", r.pageChoice);
    row("seconds", "charts " + num("%.3f", r.secondsCharts) + ", parameterise " + num("%.3f", r.secondsParam) +
                       ", validate " + num("%.3f", r.secondsValidate) + ", pack " + num("%.3f", r.secondsPack) +
                       ", total " + num("%.3f", r.secondsTotal));
    row("validation", r.validatedOnGpu ? "gpu, " + std::to_string(r.validationSubmits) + " submits" : std::string("cpu"));
    row("min chart texels", std::to_string(o.minChartTexels) + ": " + std::to_string(r.shiftedCharts) + " charts shifted, " +
                                std::to_string(r.grownCharts) + " scaled up, " + std::to_string(r.chartsWithoutCentre) +
                                " without a texel centre");
    for (const std::string& p : pngs) row("debug picture", p);
    print(g, out);
  });
}

}  // namespace radatlas::cli
