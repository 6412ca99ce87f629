// buildAtlas: checks the options and runs the steps of build.h in order (augment, segment, pack,
// place, measure).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "atlas/build.h"
#include "core/parallel.h"

namespace radatlas {

static_assert(AtlasOptions{}.creaseAngleDegrees == atlas::kDefaultCreaseAngle &&
                  AtlasOptions{}.maxDistortion == atlas::kDefaultMaxDistortion &&
                  AtlasOptions{}.minFill == atlas::kDefaultMinFill && AtlasOptions{}.maxStretch == atlas::kDefaultMaxStretch,
              "AtlasOptions must show the defaults of atlas/chart.h");

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

void checkOptions(const AtlasOptions& o) {
  auto bad = [](const std::string& what) { throw Error("atlas: " + what); };
  if (o.width != 0 || o.height != 0) {
    if (o.width == 0 || o.height == 0) bad("atlas size must have a non-zero width and height");
    if (o.width > 32768 || o.height > 32768) bad("atlas size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                                                 " is over 32768 a side");
    if (o.width < 8 || o.height < 8) bad("atlas size under 8 texels a side");
  } else {
    if (!(o.texelsPerUnit > 0) || !std::isfinite(o.texelsPerUnit)) bad("texels per unit must be positive and finite");
    if (o.maxResolution < 8 || o.maxResolution > 32768) bad("max resolution must be in [8, 32768]");
  }
  if (!(o.padding >= 0) || !std::isfinite(o.padding) || o.padding > 64) bad("padding must be in [0, 64] texels");
  const uint32_t side = o.width ? std::min(o.width, o.height) : o.maxResolution;
  if (2.0 * o.padding + 1 >= side) bad("padding " + fmt("%g", o.padding) + " leaves no room in a " + std::to_string(side) + "-texel atlas");
  if (o.creaseAngleDegrees >= 0 && !(o.creaseAngleDegrees <= 180)) bad("crease angle must be in [0, 180] degrees");
  if (!std::isfinite(o.creaseAngleDegrees)) bad("crease angle must be finite");
  if (o.maxDistortion >= 0 && !(o.maxDistortion >= 1)) bad("max distortion must be >= 1 (1 = no area distortion)");
  if (!std::isfinite(o.maxDistortion)) bad("max distortion must be finite");
  if (o.minFill >= 0 && !(o.minFill < 1)) bad("min fill must be in [0, 1)");
  if (o.maxStretch >= 0 && !(o.maxStretch >= 1)) bad("max stretch must be >= 1 (1 = conformal)");
  if (!std::isfinite(o.maxStretch)) bad("max stretch must be finite");
  if (!std::isfinite(o.minFill)) bad("min fill must be finite");
  if (o.minChartTexels > 65536) bad("min chart texels must be at most 65536");
  if (!(o.longChartShare >= 0 && o.longChartShare <= 1)) bad("long chart share must be in [0, 1]");
}

/// How often the per-texel fold test may split charts and pack again.
constexpr int kFoldPasses = 3;

/// Forgets what place() and measure() wrote, before a repack.
void clearPlacement(Atlas& atlas) {
  AtlasReport& r = atlas.report;
  atlas.charts.clear();
  r.zeroAreaOnEdges = r.zeroAreaPoints = 0;
  r.removedCharts = r.shiftedCharts = r.grownCharts = r.chartsUnderMinimum = r.chartsWithoutCentre = 0;
  r.overlapTexels = 0;
  r.utilization = 0;
}

Atlas buildAtlasCore(const GpuSource& gpuSource, const Scene* scene, const PreparedMesh& prepared,
                     const AtlasOptions& options, const Progress& progress) {
  checkOptions(options);
  const auto tStart = Clock::now();
  atlas::GpuSetup gpu(gpuSource);
  const atlas::Settings settings = atlas::resolve(options);

  // ---- augment: removed triangles that need texels become extra triangles nt..
  std::vector<atlas::EdgeAttachment> onEdges;
  std::vector<uint8_t> onEdge;
  if (scene) {
    onEdges = atlas::attachableZeroArea(*scene, prepared);
    onEdge.assign(prepared.removed.size(), 0);
    for (const atlas::EdgeAttachment& e : onEdges) onEdge[e.removed] = 1;
  }
  atlas::Augmented aug;
  const bool augmented = scene && atlas::augment(*scene, prepared, onEdge, aug);
  const PreparedMesh& mesh = augmented ? aug.mesh : prepared;
  const size_t ntPrepared = prepared.triangles.size();
  const size_t nt = mesh.triangles.size();  // including the extra ones

  Atlas atlas;
  AtlasReport& rep = atlas.report;
  atlas.width = settings.fixed ? options.width : 0;
  atlas.height = settings.fixed ? options.height : 0;

  // ---- segment (and validate)
  atlas::SegmentInput in;
  in.mesh = &mesh;
  for (size_t t = 0; t < nt; ++t) in.totalArea += atlas::triangleArea(mesh, uint32_t(t));
  // Validation density: the final one in fixed-density mode; in fixed-size mode an estimate of
  // the packer's result (it fills about 70% of the page with chart area).
  in.density = settings.fixed
                   ? std::sqrt(0.7 * double(options.width) * double(options.height) / std::max(in.totalArea, 1e-300))
                   : double(options.texelsPerUnit);
  if (!std::isfinite(in.density) || in.density <= 0) in.density = 1.0;
  // In fixed-density mode a chart must fit one page: bigger ones are split ("size").
  in.maxChartTexels = settings.fixed ? 1e300 : double(options.maxResolution) - 2.0 * std::ceil(options.padding) - 2.0;
  if (settings.fixed && options.longChartShare > 0)
    in.longChartTexels = double(options.longChartShare) * double(std::max(options.width, options.height));
  in.seed = options.seed;
  in.splitMaterials = options.splitMaterials;
  std::vector<atlas::Accepted> accepted = atlas::segment(in, settings, gpu, rep, progress, tStart);
  rep.charts = 0;
  for (const atlas::Accepted& a : accepted) rep.charts += a.triangles.front() < ntPrepared;

  // ---- pack, place, measure; then the exact per-texel fold test of the result: a chart with a
  // texel centre that two of its triangles cover (a fold no earlier check saw, such as a vertex
  // its triangles wind round twice) is split and everything is packed again (rarely needed:
  // poolTable at 2048^2 once, with one such texel).
  // The per-triangle outputs are made only now: segment's peak (the charts of the first round,
  // parameterised and being validated) does not need them.
  atlas.cornerUV.assign(ntPrepared * 3, glm::vec2(0.0f));
  atlas.trianglePage.assign(ntPrepared, 0);
  atlas.triangleChart.assign(ntPrepared, 0);
  std::vector<glm::vec2> allUV(nt * 3, glm::vec2(0.0f));
  if (scene) {
    atlas.removedUV.assign(prepared.removed.size() * 3, glm::vec2(0.0f));
    atlas.removedPage.assign(prepared.removed.size(), 0);
    atlas.removedHasChart.assign(prepared.removed.size(), 0);
  }
  atlas::Packed packed;
  atlas::Placed placed;
  for (int pass = 0;; ++pass) {
    const auto tPack = Clock::now();
    report(progress, "atlas: pack", 0.0);
    packed = atlas::pack(accepted, options, in.density);
    clearPlacement(atlas);
    placed = atlas::place(accepted, packed, ntPrepared, aug.removedOf, atlas, allUV);
    rep.pageChoice = atlas::pageChoice(packed.result, options);
    rep.secondsPack += since(tPack);
    const auto tMeasure = Clock::now();
    packed.charts = {};  // place() made their texel-space copies (placed.chartCorners)
    atlas::measure(mesh, allUV, placed, options.minChartTexels, atlas);
    if (std::getenv("RADATLAS_ATLAS_TRACE"))
      std::fprintf(stderr, "waited %.3f s for the GPU set-up, measuring %.3f s\n", gpu.secondsWaited(), since(tMeasure));
    if (rep.overlapTexels == 0 || pass == kFoldPasses) break;
    const std::vector<size_t> folded = atlas::foldedCharts(placed.chartCorners);
    if (folded.empty()) break;
    std::vector<atlas::Accepted> redo;
    std::vector<uint8_t> isFolded(accepted.size(), 0);
    for (size_t c : folded) isFolded[c] = 1, redo.push_back(std::move(accepted[c]));
    size_t k = 0;
    for (size_t c = 0; c < accepted.size(); ++c)
      if (!isFolded[c]) {
        if (k != c) accepted[k] = std::move(accepted[c]);  // never a self-move: it would empty the chart
        ++k;
      }
    accepted.resize(k);
    for (atlas::Accepted& a : atlas::resegment(std::move(redo), in, settings, gpu, rep, progress)) accepted.push_back(std::move(a));
    std::sort(accepted.begin(), accepted.end(), [](const atlas::Accepted& a, const atlas::Accepted& b) {
      return a.triangles.front() < b.triangles.front();
    });
    rep.charts = 0;
    for (const atlas::Accepted& a : accepted) rep.charts += a.triangles.front() < ntPrepared;
    ++rep.foldRepacks;
  }
  if (scene) atlas::attachZeroArea(onEdges, prepared, atlas);
  rep.secondsTotal = since(tStart);
  report(progress, "atlas: pack", 1.0);
  return atlas;
}

}  // namespace

namespace atlas {

Settings resolve(const AtlasOptions& o) {
  Settings s;
  s.fixed = o.width != 0;
  s.crease = o.creaseAngleDegrees >= 0 ? o.creaseAngleDegrees : kDefaultCreaseAngle;
  s.maxDistortion = o.maxDistortion >= 0 ? o.maxDistortion : kDefaultMaxDistortion;
  s.minFill = o.minFill >= 0 ? o.minFill : kDefaultMinFill;
  s.maxStretch = o.maxStretch >= 0 ? o.maxStretch : kDefaultMaxStretch;
  s.stretchShare = kStretchShare;
  s.threads = threadCount(o.threads, 4);
  return s;
}

}  // namespace atlas

Atlas buildAtlas(gpu::Context& gpu, const PreparedMesh& mesh, const AtlasOptions& options, const Progress& progress) {
  return buildAtlasCore([&gpu]() -> gpu::Context& { return gpu; }, nullptr, mesh, options, progress);
}

Atlas buildAtlas(gpu::Context& gpu, const Scene& scene, const PreparedMesh& mesh, const AtlasOptions& options,
                 const Progress& progress) {
  return buildAtlasCore([&gpu]() -> gpu::Context& { return gpu; }, &scene, mesh, options, progress);
}

Atlas buildAtlas(const GpuSource& gpu, const Scene& scene, const PreparedMesh& mesh, const AtlasOptions& options,
                 const Progress& progress) {
  return buildAtlasCore(gpu, &scene, mesh, options, progress);
}

}  // namespace radatlas
