// buildAtlas: checks the options and runs the steps of build.h in order (augment, segment, pack,
// place, measure).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "atlas/build.h"
#include "atlas/pack_packer.h"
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
    if (o.width == 0 || o.height == 0) bad("AtlasOptions::width/height must both be non-zero");
    if (o.width > 32768 || o.height > 32768) bad("AtlasOptions::width/height " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                                                 " is over 32768 a side");
    if (o.width < 8 || o.height < 8) bad("AtlasOptions::width/height under 8 texels a side");
  } else {
    if (!(o.texelsPerUnit > 0) || !std::isfinite(o.texelsPerUnit)) bad("AtlasOptions::texelsPerUnit must be positive and finite");
    if (o.maxResolution < 8 || o.maxResolution > 32768) bad("AtlasOptions::maxResolution must be in [8, 32768]");
  }
  if (!(o.padding >= 0) || !std::isfinite(o.padding) || o.padding > 64) bad("AtlasOptions::padding must be in [0, 64] texels");
  const uint32_t side = o.width ? std::min(o.width, o.height) : o.maxResolution;
  if (2.0 * o.padding + 1 >= side) bad("AtlasOptions::padding " + fmt("%g", o.padding) + " leaves no room in a " + std::to_string(side) + "-texel atlas");
  if (o.creaseAngleDegrees >= 0 && !(o.creaseAngleDegrees <= 180)) bad("AtlasOptions::creaseAngleDegrees must be in [0, 180] degrees");
  if (!std::isfinite(o.creaseAngleDegrees)) bad("AtlasOptions::creaseAngleDegrees must be finite");
  if (o.maxDistortion >= 0 && !(o.maxDistortion >= 1)) bad("AtlasOptions::maxDistortion must be >= 1 (1 = no area distortion)");
  if (!std::isfinite(o.maxDistortion)) bad("AtlasOptions::maxDistortion must be finite");
  if (o.minFill >= 0 && !(o.minFill < 1)) bad("AtlasOptions::minFill must be in [0, 1)");
  if (o.maxStretch >= 0 && !(o.maxStretch >= 1)) bad("AtlasOptions::maxStretch must be >= 1 (1 = conformal)");
  if (!std::isfinite(o.maxStretch)) bad("AtlasOptions::maxStretch must be finite");
  if (!std::isfinite(o.minFill)) bad("AtlasOptions::minFill must be finite");
  if (o.minChartTexels > 65536) bad("AtlasOptions::minChartTexels must be at most 65536");
  if (!(o.longChartShare >= 0 && o.longChartShare <= 1)) bad("AtlasOptions::longChartShare must be in [0, 1]");
}

/// How often the per-texel fold test may split charts and pack again.
constexpr int kFoldPasses = 3;

/// A fixed page under this utilization with a chart at least kSpansPage of its longer side long
/// gets a warning (the broom of the sweethome3d library: its handle's two-triangle facets,
/// 1010 texels long, left 82% of a 1024^2 page empty).
constexpr double kLowUtilization = 0.5, kSpansPage = 0.97;

/// Pack-driven splits: tried up to this many charts and when the first packing used less than
/// kPackSplitBelow of the page (each round is a repack: bear, 76 charts at 0.721, took 44% longer
/// for two rounds that found nothing better, as did the twisted blade, rail and long box at
/// 0.74-0.81); at most kPackSplitRounds rounds, stopping after kPackSplitPatience without a better
/// utilization; each round splits the charts at least kPackSplitGroup as long as the longest (the
/// best of long side / box area and group 0.5 / 0.8 / 0.95 on double-torus, long_pipe, knot1, bear).
constexpr size_t kPackSplitCharts = 160;
constexpr double kPackSplitBelow = 0.70;
constexpr int kPackSplitRounds = 8;
constexpr int kPackSplitPatience = 3;
constexpr double kPackSplitGroup = 0.8;

// Eighth turns (AtlasOptions::eighthTurns) up to this many charts: a packing costs in proportion
// to the charts, and on the bench the second opinion gained 0.3-2 points on meshes of 61-413
// charts and at most 0.16 on those of over 1000 (fordFocus, poolTable, b9_mesh, bolts, specks),
// where it added 0.4-1.5 s.
constexpr size_t kEighthTurnCharts = 1000;
// ... and when at least this share of the chart area is in charts that would try them (area under
// kEighthTurnBoxFill of their aligned box). On the bench the packing was kept on meshes with all of
// it there (armadillo, bear, bunny00, elephant-with-holes, knot1, refined_elephant: 1.000) and not on
// those with 0.39-0.94 (renault-scenic, cheese, fandisk, bathroom3, double-torus), polygonal charts
// that interlock as they are.
constexpr double kEighthTurnAreaShare = 0.9;

/// A chart's UV area (chart units). Cost: O(triangles).
double uvArea(const atlas::Accepted& a) {
  double area = 0;
  for (const glm::uvec3& f : a.tri) {
    const glm::dvec2 p = a.uv[f.x], q = a.uv[f.y], r = a.uv[f.z];
    area += std::abs((q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x)) * 0.5;
  }
  return area;
}

double uvArea(const std::vector<atlas::Accepted>& charts) {
  double all = 0;
  for (const atlas::Accepted& a : charts) all += uvArea(a);
  return all;
}

/// Share of the charts' UV area in charts whose area is under kEighthTurnBoxFill of their box
/// (Accepted charts are aligned to their minimal rectangle). Cost: O(triangles).
double irregularShare(const std::vector<atlas::Accepted>& charts) {
  double all = 0, irregular = 0;
  for (const atlas::Accepted& a : charts) {
    glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-lo);
    for (const glm::dvec2& q : a.uv) lo = glm::min(lo, q), hi = glm::max(hi, q);
    const double area = uvArea(a);
    all += area;
    if (area < atlas::packing::kEighthTurnBoxFill * (hi.x - lo.x) * (hi.y - lo.y)) irregular += area;
  }
  return all > 0 ? irregular / all : 0.0;
}

/// The accepted charts that are not made of the long charts' triangles (of the nt triangles of the
/// measured mesh): what a trial that segments the long charts again keeps as they are.
std::vector<atlas::Accepted> chartsOutside(const std::vector<atlas::Accepted>& accepted,
                                           const std::vector<std::vector<uint32_t>>& longCharts, size_t nt) {
  std::vector<uint8_t> inLong(nt, 0);
  for (const std::vector<uint32_t>& c : longCharts)
    for (uint32_t t : c) inLong[t] = 1;
  std::vector<atlas::Accepted> rest;
  for (const atlas::Accepted& a : accepted)
    if (!(a.triangles.front() < nt && inLong[a.triangles.front()])) rest.push_back(a);
  return rest;
}

/// A trial packing that could beat a kept atlas needs a utilization above the kept one's. The
/// measured utilization (texel centres covered) follows scale^2 x UV area to within about 1%
/// (0.989-1.013 on the bench: the minimum footprint's growth adds a little): the scale at which a
/// trial's charts would cover as many centres is the kept scale times sqrt(kept area / trial
/// area), and the trial's search starts this share of utilization under it (PackOptions::scaleFloor).
constexpr double kFloorMargin = 0.02;

double scaleFloorToBeat(const AtlasReport& kept, double keptArea, double trialArea) {
  if (!(kept.utilization > 0) || !(kept.texelsPerUnit > 0) || !(keptArea > 0) || !(trialArea > 0)) return 0.0;
  return double(kept.texelsPerUnit) * std::sqrt(keptArea / trialArea * (1.0 - kFloorMargin));
}

/// A trial atlas may replace the kept one only with no more fold texels and no more charts without
/// a texel centre (and then only with a higher utilization).
bool noWorseGuarantees(const AtlasReport& trial, const AtlasReport& kept) {
  return trial.overlapTexels <= kept.overlapTexels && trial.chartsWithoutCentre <= kept.chartsWithoutCentre;
}

/// Row cuts: a row is the page's longer side less this many texels (a piece of extent e touches
/// up to floor(e) + 2 texels conservatively).
constexpr double kRowMargin = 2.5;
/// Row cuts: trial densities from that of kRowCutMaxFill of the page filled with chart area down
/// to the halving's, in steps of kRowCutStep, at most kRowCutTrials of them, then half a step on
/// each side of the best (each trial re-parameterises the long charts' pieces and packs everything).
constexpr double kRowCutMaxFill = 0.98;
constexpr double kRowCutStep = 1.01;
constexpr int kRowCutTrials = 16;
constexpr double kRowCutReach = 1.025;

/// Charts of prepared triangles (extra charts of removed triangles not counted).
size_t countCharts(const std::vector<atlas::Accepted>& acc, size_t ntPrepared) {
  size_t n = 0;
  for (const atlas::Accepted& a : acc) n += a.triangles.front() < ntPrepared;
  return n;
}

/// Forgets what place() and measure() wrote, before a repack.
void clearPlacement(Atlas& atlas) {
  AtlasReport& r = atlas.report;
  atlas.charts.clear();
  r.zeroAreaOnEdges = r.zeroAreaPoints = 0;
  r.removedCharts = r.shiftedCharts = r.grownCharts = r.chartsUnderMinimum = r.chartsWithoutCentre = 0;
  r.overlapTexels = 0;
  r.utilization = 0;
}

Atlas buildAtlasCore(const GpuSource& gpuSource, bool contextGiven, const Scene* scene, const PreparedMesh& prepared,
                     const AtlasOptions& options, const Progress& progress) {
  checkOptions(options);
  checkPreparedMesh(prepared, "buildAtlas", true);
  const auto tStart = Clock::now();
  const atlas::Settings settings = atlas::resolve(options, contextGiven, prepared.triangles.size());
  atlas::GpuSetup gpu(gpuSource, settings.gpuValidation);

  // ---- augment: removed triangles that need texels become extra triangles nt..
  std::vector<atlas::EdgeAttachment> onEdges;
  std::vector<uint8_t> onEdge;
  if (scene) {
    onEdges = atlas::attachableZeroArea(*scene, prepared);
    onEdge.assign(prepared.removed.size(), 0);
    for (const atlas::EdgeAttachment& e : onEdges) onEdge[e.removed] = 1;
  }
  atlas::Augmented aug;
  const bool augmented = scene && atlas::augment(*scene, prepared, onEdge, options.minChartTexels > 0, aug);
  const PreparedMesh& mesh = augmented ? aug.mesh : prepared;
  const size_t ntPrepared = prepared.triangles.size();
  const size_t nt = mesh.triangles.size();  // including the extra ones

  Atlas atlas;
  AtlasReport& rep = atlas.report;
  atlas.width = settings.fixed ? options.width : 0;
  atlas.height = settings.fixed ? options.height : 0;

  // Footprint charts (degenerate zero-area triangles, no kept edge) are triangles nt.. of allUV
  // only: they have no 3D area, so the mesh that is parameterised and measured has no need of them.
  const size_t nFootprints = aug.footprints.size();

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
  in.padding = options.padding;
  std::vector<std::vector<uint32_t>> longCharts;
  in.fixedDensity = !settings.fixed;
  if ((settings.fixed && options.rowCuts) || (!settings.fixed && options.tubeTrial)) in.longCharts = &longCharts;
  std::vector<atlas::Accepted> accepted = atlas::segment(in, settings, gpu, rep, progress, tStart);
  // ---- merge: the merged charts are packed first; the unmerged ones are a second opinion below.
  std::vector<atlas::Accepted> unmerged;
  if (options.mergeCharts) {
    unmerged = accepted;
    accepted = atlas::mergeCharts(std::move(accepted), in, settings, gpu, rep, rep.chartMerges);
    if (rep.chartMerges == 0) unmerged.clear();
  }
  in.longCharts = nullptr;
  // After every segmented chart (they are ordered by smallest triangle, and these come last).
  for (size_t i = 0; i < nFootprints; ++i) {
    accepted.push_back(atlas::footprintChart(uint32_t(nt + i), in.density));
    if (!unmerged.empty()) unmerged.push_back(accepted.back());
  }
  rep.charts = 0;
  for (const atlas::Accepted& a : accepted) rep.charts += a.triangles.front() < ntPrepared;

  // ---- pack, place, measure; then the exact per-texel fold test of the result: a chart with a
  // texel centre that two of its triangles cover (a fold no earlier check saw, such as a vertex
  // its triangles wind round twice) is split and everything is packed again (rarely needed:
  // poolTable at 2048^2 once, with one such texel). The first packing and every pack-driven split
  // round below go through packAll: the footprint charts (removedOf covers triangles nt.. too) and
  // the packer's minimum footprint (shift, growth, thickening) apply to each, and each is measured
  // (centre counts included) before it is compared.
  // The per-triangle outputs are made only now: segment's peak (the charts of the first round,
  // parameterised and being validated) does not need them.
  atlas.cornerUV.assign(ntPrepared * 3, glm::vec2(0.0f));
  atlas.trianglePage.assign(ntPrepared, 0);
  atlas.triangleChart.assign(ntPrepared, 0);
  std::vector<uint32_t> removedOf = aug.removedOf;
  removedOf.insert(removedOf.end(), aug.footprints.begin(), aug.footprints.end());
  std::vector<glm::vec2> allUV((nt + nFootprints) * 3, glm::vec2(0.0f));
  if (scene) {
    atlas.removedUV.assign(prepared.removed.size() * 3, glm::vec2(0.0f));
    atlas.removedPage.assign(prepared.removed.size(), 0);
    atlas.removedHasChart.assign(prepared.removed.size(), 0);
  }
  // scaleHint: the scale a packing of the same charts reached (PackOptions::scaleHint). Only the
  // eighth-turn packing takes one: a hinted search ends finer near the top, and in the pack-split
  // and row-cut rounds that alone would make more charts look better (a quad split in two on a
  // 1000 x 1537 page: 0.6480 -> 0.6493, the same layout at a 0.1% larger scale).
  // A trial packing (beat = true) is of use only when it may beat the kept atlas: its search
  // starts at scaleFloorToBeat, and returns false, leaving `at` as it was but for its
  // utilization (0) and times, when nothing packs there.
  auto packAll = [&](std::vector<atlas::Accepted>& acc, Atlas& at, std::vector<glm::vec2>& uvs, bool eighthTurns = false,
                     double scaleHint = 0, bool beat = false) {
    AtlasReport& r = at.report;
    const double floor = beat ? scaleFloorToBeat(atlas.report, uvArea(accepted), uvArea(acc)) : 0.0;
    for (int pass = 0;; ++pass) {
      const auto tPack = Clock::now();
      report(progress, "atlas: pack", 0.0);
      atlas::Packed packed = atlas::pack(acc, options, in.density, eighthTurns, scaleHint, pass == 0 ? floor : 0.0);
      if (packed.result.belowFloor) {
        r.secondsPack += since(tPack);
        r.utilization = 0;
        return false;
      }
      clearPlacement(at);
      const atlas::Placed placed = atlas::place(acc, packed, ntPrepared, removedOf, at, uvs);
      r.pageChoice = atlas::pageChoice(packed.result, options);
      r.secondsPack += since(tPack);
      const auto tMeasure = Clock::now();
      packed.charts = {};  // place() made their texel-space copies (placed.chartCorners)
      atlas::measure(mesh, uvs, placed, options.minChartTexels, at);
      if (std::getenv("RADATLAS_ATLAS_TRACE"))
        std::fprintf(stderr, "waited %.3f s for the GPU set-up, measuring %.3f s\n", gpu.secondsWaited(), since(tMeasure));
      if (r.overlapTexels == 0 || pass == kFoldPasses) break;
      const std::vector<size_t> folded = atlas::foldedCharts(placed.chartCorners);
      if (folded.empty()) break;
      std::vector<atlas::Accepted> redo;
      std::vector<uint8_t> isFolded(acc.size(), 0);
      for (size_t c : folded) isFolded[c] = 1, redo.push_back(std::move(acc[c]));
      atlas::removeMoved(acc, isFolded);
      for (atlas::Accepted& a : atlas::resegment(std::move(redo), in, settings, gpu, r, progress)) acc.push_back(std::move(a));
      atlas::sortCharts(acc);
      r.charts = countCharts(acc, ntPrepared);
      ++r.foldRepacks;
    }
    return true;
  };
  packAll(accepted, atlas, allUV);
  // A second opinion (its charts, atlas and UVs) replaces the kept atlas when its utilization is
  // higher and its guarantees no worse; the time it took counts either way. Returns whether it did.
  auto keepIfBetter = [&](std::vector<atlas::Accepted>& cur, Atlas& curAtlas, std::vector<glm::vec2>& curUV) {
    const AtlasReport& cr = curAtlas.report;
    const double seconds[3] = {cr.secondsParam, cr.secondsValidate, cr.secondsPack};
    const bool better = cr.utilization > atlas.report.utilization && noWorseGuarantees(cr, atlas.report);
    if (better) {
      accepted = std::move(cur);
      atlas = std::move(curAtlas);
      allUV = std::move(curUV);
    }
    AtlasReport& r = atlas.report;
    r.secondsParam = seconds[0], r.secondsValidate = seconds[1], r.secondsPack = seconds[2];
    return better;
  };

  // ---- unmerged charts (some merged): merges save gutters and join pieces of rectangles, but take
  // away the small charts that fill the gaps between organic ones (refined_elephant at 2048^2:
  // 0.7715 unmerged, 0.7466 merged), so the unmerged charts are packed too. A full search, not one
  // from the scale to beat: a floored search ends elsewhere (bunny00 0.7381 -> 0.7324; on the 60
  // meshes of docs/ATLAS.md sum -0.015 for 0.4 s saved on b9_mesh, nothing measurable elsewhere).
  if (!unmerged.empty()) {
    Atlas curAtlas = atlas;
    std::vector<glm::vec2> curUV = allUV;
    curAtlas.report.chartMerges = 0;
    curAtlas.report.unmergedKept = true;
    curAtlas.report.charts = countCharts(unmerged, ntPrepared);
    packAll(unmerged, curAtlas, curUV);
    if (std::getenv("RADATLAS_ATLAS_TRACE"))
      std::fprintf(stderr, "unmerged: %zu charts, utilization %.4f (merged %.4f)\n", unmerged.size(), curAtlas.report.utilization,
                   atlas.report.utilization);
    keepIfBetter(unmerged, curAtlas, curUV);
    unmerged = {};
  }

  // ---- row cuts (fixed page, some long chart split): halving a strip gives pieces whose lengths
  // do not add up to the page side. Cut the long charts again across their length into pieces of
  // one page row (cutAcross) at a trial density d: at d every piece but the last of each strip
  // fills a row. Pieces are parameterised and validated like any chart; the rest of the charts
  // stay as they are. The best utilization over the trial densities is kept (the halving too).
  if (settings.fixed && !longCharts.empty()) {
    const std::vector<atlas::Accepted> rest = chartsOutside(accepted, longCharts, nt);
    const double rowTexels = double(std::max(options.width, options.height)) - kRowMargin;
    const double pageTexels = double(options.width) * double(options.height);
    double best = atlas.report.utilization;
    Atlas curAtlas = atlas;
    size_t cuts = 0;  // charts the last trial cut into row-length pieces
    std::vector<std::pair<std::vector<uint32_t>, double>> packedTrials;  // chart triangles, density reached
    auto tryDensity = [&](double d) {
      atlas::SegmentInput cut = in;
      cut.cutLength = rowTexels / d;
      cut.cuts = &cuts;
      cuts = 0;
      std::vector<atlas::Accepted> cur = rest;
      AtlasReport& cr = curAtlas.report;
      for (atlas::Accepted& a : atlas::segmentCharts(longCharts, cut, settings, gpu, cr, progress)) cur.push_back(std::move(a));
      atlas::sortCharts(cur);
      // Cuts snap to mesh edges, so nearby densities often give the same pieces: the same charts
      // pack the same, and such a trial is not packed again.
      std::vector<uint32_t> signature;
      for (const atlas::Accepted& a : cur) {
        signature.insert(signature.end(), a.triangles.begin(), a.triangles.end());
        signature.push_back(~0u);
      }
      for (const auto& [sig, reached] : packedTrials)
        if (sig == signature) return reached;
      cr.charts = countCharts(cur, ntPrepared);
      std::vector<glm::vec2> curUV = allUV;
      packAll(cur, curAtlas, curUV, false, 0.0, true);
      if (std::getenv("RADATLAS_ATLAS_TRACE"))
        std::fprintf(stderr, "row cuts at %.2f texels/unit (%.4f of the page): %zu charts, utilization %.4f, %.2f texels/unit (best %.4f)\n",
                     d, d * d * in.totalArea / pageTexels, cur.size(), cr.utilization, cr.texelsPerUnit, best);
      const bool better = cr.utilization > best && noWorseGuarantees(cr, atlas.report);
      if (better) {
        best = cr.utilization;
        accepted = std::move(cur);
        atlas = curAtlas;
        allUV = std::move(curUV);
      }
      packedTrials.push_back({std::move(signature), cr.texelsPerUnit});
      return cr.texelsPerUnit;
    };
    // Trial densities: a scan down from that of kRowCutMaxFill of the page filled with chart area
    // to the halving's, in steps of kRowCutStep (success is not monotone in the density: which
    // last pieces share a row changes), then one step of half the size on each side of the best.
    const double hi = std::sqrt(kRowCutMaxFill * pageTexels / in.totalArea);
    double lo = atlas.report.texelsPerUnit;
    if (!(lo > 0) || !(lo < hi)) lo = hi / std::pow(kRowCutStep, kRowCutTrials);
    double bestD = 0;
    int trials = 0;
    // A trial reached up to 1.4% over its density (pieces end at triangle edges, short of the
    // row): the scan stops where even kRowCutReach over the density could not beat the best.
    auto fillAt = [&](double d) { return d * d * in.totalArea / pageTexels; };
    for (double d = hi; d >= lo && trials < kRowCutTrials && fillAt(d * kRowCutReach) > best; d /= kRowCutStep, ++trials) {
      const double was = best;
      tryDensity(d);
      if (best > was) bestD = d;
      // No cut at d: none at any lower density either (the row is longer), and nothing else in a
      // trial depends on d (a long tube's split along its length does not).
      if (!cuts) break;
    }
    if (bestD > 0) {
      const double around = bestD;
      tryDensity(around * std::sqrt(kRowCutStep));
      tryDensity(around / std::sqrt(kRowCutStep));
    }
    // Every trial's time, splits and validation submissions count, kept or not.
    AtlasReport& r = atlas.report;
    const AtlasReport& t = curAtlas.report;
    r.secondsParam = t.secondsParam, r.secondsValidate = t.secondsValidate, r.secondsPack = t.secondsPack;
    r.splitsOverlap = t.splitsOverlap, r.splitsDistortion = t.splitsDistortion, r.splitsFill = t.splitsFill;
    r.splitsClosed = t.splitsClosed, r.splitsSize = t.splitsSize, r.splitsPack = t.splitsPack;
    r.validationSubmits = t.validationSubmits;
  }

  // ---- tube trial (fixed density, some long tube split): the two-seed split cuts a tube across,
  // into shorter tubes and then rings; split along its length, its halves lay out as strips
  // (long_pipe). A knotted tube's halves are far from developable and split worse (knot1), so both
  // are packed and the better utilization kept (at a fixed density: the smaller pages).
  if (!settings.fixed && !longCharts.empty()) {
    std::vector<atlas::Accepted> cur = chartsOutside(accepted, longCharts, nt);
    Atlas curAtlas = atlas;
    std::vector<glm::vec2> curUV = allUV;
    atlas::SegmentInput along = in;
    along.tubesAlong = true;
    AtlasReport& cr = curAtlas.report;
    for (atlas::Accepted& a : atlas::segmentCharts(longCharts, along, settings, gpu, cr, progress)) cur.push_back(std::move(a));
    atlas::sortCharts(cur);
    cr.charts = countCharts(cur, ntPrepared);
    packAll(cur, curAtlas, curUV);
    if (std::getenv("RADATLAS_ATLAS_TRACE"))
      std::fprintf(stderr, "tubes split along: %zu charts, utilization %.4f (across %.4f)\n", cur.size(), cr.utilization,
                   atlas.report.utilization);
    if (keepIfBetter(cur, curAtlas, curUV)) atlas.report.tubesAlong = true;
  }

  // ---- pack-driven splits (fixed page, few charts, page under kPackSplitBelow used). With a few
  // large charts, one page and one uniform scale, the chart that does not fit decides the scale
  // and leaves much of the page empty. Split the longest charts (those at least kPackSplitGroup
  // as long as the longest) in two with the paper's two-seed split (their halves are
  // parameterised and validated like any chart), pack again, and keep the best utilization;
  // stop after kPackSplitPatience rounds without a better one. Each round starts from the last
  // one, better or not (packing success is not monotone; double-torus at 1024^2, with probes up to
  // 128 charts: 0.581 -> 0.605 -> 0.620 -> 0.627 -> 0.637 -> 0.650 -> 0.658 -> 0.662).
  // The charts of removed triangles (duplicates, zero-area footprints) do not count towards
  // kPackSplitCharts: they are single triangles that pack in the gaps, and they are never split.
  if (settings.fixed && options.packSplits && countCharts(accepted, ntPrepared) <= kPackSplitCharts &&
      atlas.report.utilization < kPackSplitBelow) {
    std::vector<atlas::Accepted> cur = accepted;
    Atlas curAtlas = atlas;
    std::vector<glm::vec2> curUV = allUV;
    double best = atlas.report.utilization;
    for (int round = 0, stale = 0; round < kPackSplitRounds && stale < kPackSplitPatience; ++round) {
      std::vector<double> len(cur.size(), 0.0);
      double maxLen = 0;
      for (size_t c = 0; c < cur.size(); ++c) {
        if (cur[c].triangles.size() <= 1) continue;
        glm::dvec2 lo(1e300), hi(-1e300);
        for (const glm::dvec2& q : cur[c].uv) lo = glm::min(lo, q), hi = glm::max(hi, q);
        len[c] = std::max(hi.x - lo.x, hi.y - lo.y);
        maxLen = std::max(maxLen, len[c]);
      }
      if (!(maxLen > 0)) break;
      std::vector<atlas::Accepted> redo;
      std::vector<uint8_t> chosen(cur.size(), 0);
      for (size_t c = 0; c < cur.size(); ++c)
        if (len[c] > 0 && len[c] >= kPackSplitGroup * maxLen) chosen[c] = 1, redo.push_back(std::move(cur[c]));
      atlas::removeMoved(cur, chosen);
      AtlasReport& cr = curAtlas.report;
      for (atlas::Accepted& a : atlas::resegment(std::move(redo), in, settings, gpu, cr, progress, /*forPacking=*/true))
        cur.push_back(std::move(a));
      atlas::sortCharts(cur);
      cr.charts = countCharts(cur, ntPrepared);
      packAll(cur, curAtlas, curUV, false, 0.0, true);
      if (std::getenv("RADATLAS_ATLAS_TRACE"))
        std::fprintf(stderr, "pack split round %d: %zu charts, utilization %.4f (best %.4f)\n", round, cur.size(),
                     cr.utilization, best);
      // A round is kept only when it adds no fold texels and no chart without a texel centre.
      if (cr.utilization > best && noWorseGuarantees(cr, atlas.report)) {
        best = cr.utilization;
        accepted = cur;
        atlas = curAtlas;
        allUV = curUV;
        stale = 0;
      } else {
        ++stale;
      }
    }
    // Time spent in rounds that were not kept still counts.
    atlas.report.secondsParam = curAtlas.report.secondsParam;
    atlas.report.secondsValidate = curAtlas.report.secondsValidate;
    atlas.report.secondsPack = curAtlas.report.secondsPack;
  }
  // ---- eighth turns (fixed page): the final charts packed once more, irregular ones also trying
  // 45-degree turns (PackOptions::eighthTurns). Greedy first-fit gains from more orientations on
  // organic charts and loses on some polygonal sets (measured in docs/ATLAS.md), so it is a second
  // opinion, kept only when its utilization is higher with no more fold texels and no more
  // charts without a texel centre.
  if (settings.fixed && options.eighthTurns && accepted.size() <= kEighthTurnCharts &&
      irregularShare(accepted) >= kEighthTurnAreaShare) {
    std::vector<atlas::Accepted> cur = accepted;
    Atlas curAtlas = atlas;
    std::vector<glm::vec2> curUV = allUV;
    packAll(cur, curAtlas, curUV, true, atlas.report.texelsPerUnit, true);
    const AtlasReport& cr = curAtlas.report;
    if (std::getenv("RADATLAS_ATLAS_TRACE"))
      std::fprintf(stderr, "eighth turns: utilization %.4f (best %.4f)\n", cr.utilization, atlas.report.utilization);
    if (keepIfBetter(cur, curAtlas, curUV)) atlas.report.eighthTurns = true;
  }
  if (scene) atlas::attachZeroArea(onEdges, prepared, atlas);
  rep.zeroAreaFootprints = nFootprints;
  rep.validatedOnGpu = settings.gpuValidation;
  if (options.minChartTexels > 0 && rep.chartsUnderMinimum > 0) {
    char b[600];
    const int n = std::snprintf(b, sizeof b, "atlas: %zu of %zu charts cover fewer than AtlasOptions::minChartTexels %u texel centres (%zu none): ",
                                rep.chartsUnderMinimum, rep.charts + rep.removedCharts, options.minChartTexels,
                                rep.chartsWithoutCentre);
    if (settings.fixed)
      std::snprintf(b + n, sizeof b - size_t(n),
                    "the page is too small to give every chart that many with AtlasOptions::padding %g (raise "
                    "AtlasOptions::width/height or lower AtlasOptions::padding)",
                    double(options.padding));
    else
      std::snprintf(b + n, sizeof b - size_t(n),
                    "their triangles are degenerate, or they would outgrow half a page at AtlasOptions::texelsPerUnit "
                    "%g (raise AtlasOptions::texelsPerUnit so that they cover texels, or AtlasOptions::maxResolution "
                    "so that they fit)",
                    double(options.texelsPerUnit));
    rep.warnings.push_back(b);
  }
  if (prepared.insideOutTurned > 0) {
    const size_t t = prepared.insideOutTurned, k = prepared.insideOutTurnedParts;
    rep.warnings.push_back("atlas: " + std::to_string(t) + (t == 1 ? " triangle" : " triangles") + " of " + std::to_string(k) +
                           (k == 1 ? " closed part" : " closed parts") +
                           " wound inwards (enclosing a negative volume) with normals facing outwards were turned over to "
                           "face outwards (in the outputs too); make the source model's winding match its normals");
  }
  if (prepared.backwardSheetsTurned > 0) {
    const size_t t = prepared.backwardSheetsTurned, k = prepared.backwardSheetsTurnedParts;
    rep.warnings.push_back("atlas: " + std::to_string(t) + (t == 1 ? " triangle" : " triangles") + " of " + std::to_string(k) +
                           (k == 1 ? " open sheet" : " open sheets") +
                           " wound against their normals all over were turned over to face as the normals say (in "
                           "the outputs too; a sheet is lit on the side it faces); make the source model's winding "
                           "match its normals");
  }
  if (prepared.inconsistentEdges > 0) {
    const size_t e = prepared.inconsistentEdges,
                 t = prepared.reorientedTriangles - prepared.insideOutTurned - prepared.backwardSheetsTurned,
                 b = prepared.inconsistentBorders;
    std::string w = "atlas: " + std::to_string(e) + (e == 1 ? " mesh edge joins" : " mesh edges join") +
                    " two triangles wound in opposite directions (reversed faces)";
    if (t > 0)
      w += ": " + std::to_string(t) + (t == 1 ? " triangle" : " triangles") +
           " were turned over to face as their neighbours (in the outputs too), so charts join across " +
           std::to_string(e - b) + " of these edges";
    if (b > 0)
      w += std::string(t > 0 ? "; " : ": ") + std::to_string(b) + (b == 1 ? " edge is" : " edges are") +
           " left on open sheets, where charts are cut and triangles are lit on the side their winding faces; "
           "make the source model's winding consistent (`radatlas info` counts these edges)";
    rep.warnings.push_back(w);
  }
  if (settings.fixed && rep.utilization < kLowUtilization && !atlas.charts.empty()) {
    // No silent limit: a page mostly empty because one chart spans it (the density is bound by
    // that chart's length, not by the charts' area) says so, and what would use the page better.
    // A chart's length: the diagonal of its placed box (a thin chart turned by 45 degrees spans
    // the page along the diagonal).
    size_t longest = 0;
    double span = 0;
    for (size_t c = 0; c < atlas.charts.size(); ++c) {
      const AtlasChart& ch = atlas.charts[c];
      const double sp = std::hypot(double(ch.size.x), double(ch.size.y)) / std::max(atlas.width, atlas.height);
      if (sp > span) span = sp, longest = c;
    }
    if (span >= kSpansPage) {
      const AtlasChart& ch = atlas.charts[longest];
      char b[700];
      std::snprintf(b, sizeof b,
                    "atlas: %.0f%% of the %ux%u page is used: a chart of %zu %s spans the page (%u x %u texels at %.4g "
                    "texels per unit), so its length bounds the density and splits along mesh edges did not "
                    "shorten it; a page of the charts' shape (AtlasOptions::width/height) or one chosen for a "
                    "density (AtlasOptions::texelsPerUnit) uses more of it",
                    100.0 * rep.utilization, atlas.width, atlas.height, ch.triangles.size(),
                    ch.triangles.size() == 1 ? "triangle" : "triangles", ch.size.x, ch.size.y, rep.texelsPerUnit);
      rep.warnings.push_back(b);
    }
  }
  rep.secondsTotal = since(tStart);
  report(progress, "atlas: pack", 1.0);
  return atlas;
}

}  // namespace

namespace atlas {

Settings resolve(const AtlasOptions& o, bool contextGiven, size_t triangles) {
  Settings s;
  s.gpuValidation = o.validation == Validation::Gpu ||
                    (o.validation == Validation::Auto && (contextGiven || triangles >= kGpuValidationTriangles));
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
  return buildAtlasCore([&gpu]() -> gpu::Context& { return gpu; }, true, nullptr, mesh, options, progress);
}

Atlas buildAtlas(gpu::Context& gpu, const Scene& scene, const PreparedMesh& mesh, const AtlasOptions& options,
                 const Progress& progress) {
  return buildAtlasCore([&gpu]() -> gpu::Context& { return gpu; }, true, &scene, mesh, options, progress);
}

bool atlasNeedsGpu(const AtlasOptions& options, const PreparedMesh& mesh) {
  return atlas::resolve(options, false, mesh.triangles.size()).gpuValidation;
}

Atlas buildAtlas(const GpuSource& gpu, const Scene& scene, const PreparedMesh& mesh, const AtlasOptions& options,
                 const Progress& progress) {
  return buildAtlasCore(gpu, false, &scene, mesh, options, progress);
}

}  // namespace radatlas
