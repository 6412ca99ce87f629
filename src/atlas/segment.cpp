// segment(): the paper's loop between parameterisation and segmentation (section 2): initial
// charts, then rounds that parameterise, check on the CPU, validate on the GPU and split.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <tuple>

#include "atlas/build.h"
#include "core/parallel.h"

namespace radatlas::atlas {

namespace {

/// Splits cut along edges of at least this share of Settings::crease (the initial charts' crease
/// angle) where such edges cut the chart apart (splitChart): the furniture library's bevelled boxes
/// (45-degree edges under the 60-degree default) split into faces and strips, not triangles.
constexpr double kSplitCreaseShare = 0.5;
/// Rounds of merge(): each merges disjoint pairs, so chains of up to 2^rounds charts can join.
/// 3 rounds: utilization sum -0.11 on the 60 meshes of docs/ATLAS.md (ceilingFan 0.769 -> 0.726,
/// bookcase 0.839 -> 0.794), for 10-20% less merge time.
constexpr int kMergeRounds = 6;

struct Pending {
  std::vector<uint32_t> triangles;
  uint32_t depth = 0;
  bool longPiece = false;  // a piece of a long chart (SegmentInput::longCharts has its ancestor)
};

enum class Verdict : uint8_t { Accept, Closed, Overlap, Distortion, Fill, Size, Pack };

/// What the CPU part of one round produced for one pending chart.
struct Work {
  ChartMesh mesh;
  std::vector<glm::dvec2> uv;
  RasterChart raster;
  Verdict verdict = Verdict::Accept;
  bool longChart = false;  // Size because of the long-chart rule (not the page size)
  double area3 = 0, l2Excess = 0;  // of the map in uv (Accepted::area3, l2Excess)
};

/// The CPU checks of one chart: chart mesh, parameterisation, flips, distortion, size. Sets
/// w.verdict; an accepted chart leaves aligned to its minimal rectangle with its raster corners.
void parameteriseAndCheck(const SegmentInput& in, const Settings& st, const Pending& p, Work& w) {
  w.mesh = extractChart(*in.mesh, p.triangles);
  if (w.mesh.tri.size() > 1 && w.mesh.boundaryEdges == 0) {
    w.verdict = Verdict::Closed;
    return;
  }
  ChartParam cp = parameterizeChart(w.mesh);
  if (!cp.solved) {
    w.verdict = Verdict::Distortion;
    return;
  }
  w.uv = std::move(cp.uv);
  if (w.mesh.tri.size() > 1) {
    const ChartMeasure m = measureChart(w.mesh, w.uv);
    auto folds = [&](std::span<const glm::dvec2> uv) {
      return boundaryMeetsItself(w.mesh, uv, boundaryMeetTolerance(w.mesh, uv, in.density));
    };
    // Folds: a flipped triangle, or the boundary meeting itself (a fold smaller than a texel at
    // the validation density would pass the GPU test and cover texel centres twice in the final
    // atlas). Closer than 1/1000 texel counts as meeting: float UVs in the page move that much
    // (boundaryMeetTolerance: less for triangles far under a texel).
    if (m.flipped > 0 || m.uvDegenerate > 0 || folds(w.uv)) {
      w.verdict = Verdict::Overlap;
      return;
    }
    // Angle distortion: a per-chart bound, and a share of the whole mesh's L2 excess
    // (L2^2 - 1 = sum over charts of A_c e_c / A_total with e_c = the chart's own L2^2 - 1),
    // so that big charts are split until each adds little. Charts of few triangles are
    // exempt: their excess comes from coarse faceting, which splitting hardly reduces.
    const double excess = std::max(0.0, m.l2Sum / std::max(m.area3, 1e-300) - 1.0);
    if (m.areaDistortion > st.maxDistortion || excess > st.maxStretch * st.maxStretch - 1.0 ||
        (w.mesh.tri.size() >= kStretchShareMinTriangles && excess * m.area3 > st.stretchShare * in.totalArea)) {
      w.verdict = Verdict::Distortion;
      return;
    }
    // The relaxed map (least L2 stretch near LSCM's, see ChartParam::relaxed) replaces LSCM's in a
    // chart that passed the checks above with it, when it has no flip or fold, stays within the
    // area-distortion bound and has a lower L2 stretch. The split decisions stay LSCM's: deciding
    // them on the relaxed map kept charts whole that LSCM splits, and the whole cost more stretch
    // than the halves (renault-scenic L2 1.000182 -> 1.000235, b9_mesh 1.000826 -> 1.000829).
    w.area3 = m.area3;
    w.l2Excess = std::max(0.0, m.l2Sum - m.area3);
    if (!cp.relaxed.empty()) {
      const ChartMeasure mr = measureChart(w.mesh, cp.relaxed);
      if (mr.flipped == 0 && mr.uvDegenerate == 0 && mr.l2Sum < m.l2Sum && mr.areaDistortion <= st.maxDistortion &&
          !folds(cp.relaxed)) {
        w.uv = std::move(cp.relaxed);
        w.l2Excess = std::max(0.0, mr.l2Sum - mr.area3);
      }
    }
  }
  const MinRect r = minimalRectangle(w.uv);
  w.raster.size = alignToRectangle(w.uv, r.angle);
  const double longSide = std::max(w.raster.size.x, w.raster.size.y) * in.density,
               shortSide = std::min(w.raster.size.x, w.raster.size.y) * in.density;
  const bool isLong = longSide > in.longChartTexels && longSide > kLongChartAspect * shortSide &&
                      (in.cutLength <= 0 || longSide > kRowCutSlack * in.cutLength * in.density);
  if (w.mesh.tri.size() > 1 && (longSide > in.maxChartTexels || isLong)) {
    w.verdict = Verdict::Size;
    w.longChart = isLong && !(longSide > in.maxChartTexels);
    return;
  }
  w.raster.corners.reserve(w.mesh.tri.size() * 3);
  for (const glm::uvec3& f : w.mesh.tri)
    for (int k = 0; k < 3; ++k) w.raster.corners.push_back(glm::vec2(w.uv[f[k]]));
}

/// GPU validation of every accepted multi-triangle chart of `work`: overlap and fill.
void validate(std::vector<Work>& work, const SegmentInput& in, const Settings& st, GpuSetup& gpu, uint32_t& counterSize,
              AtlasReport& rep) {
  // 4096 on every Vulkan device (maxImageDimension2D is at least 4096): the CPU raster uses the
  // same image, so both back ends place every chart's tile alike.
  if (!counterSize)
    counterSize = st.gpuValidation
                      ? std::min<uint32_t>(4096, std::max<uint32_t>(256, gpu.context().properties().limits.maxImageDimension2D))
                      : 4096;
  std::vector<const RasterChart*> toRaster;
  std::vector<size_t> rasterOf;
  for (size_t i = 0; i < work.size(); ++i)
    if (work[i].verdict == Verdict::Accept && work[i].mesh.tri.size() > 1)
      toRaster.push_back(&work[i].raster), rasterOf.push_back(i);
  const std::vector<RasterResult> rr = rasterizeCharts(st.gpuValidation ? &gpu.raster() : nullptr, counterSize, toRaster, in.density, rep.validationSubmits, st.threads);
  for (size_t k = 0; k < rr.size(); ++k) {
    Work& w = work[rasterOf[k]];
    if (rr[k].overlap > 0) w.verdict = Verdict::Overlap;
    else if (rr[k].rectTexels >= kFillMinRectTexels && double(rr[k].used) < st.minFill * rr[k].rectTexels)
      w.verdict = Verdict::Fill;
  }
}

/// A tube whose halves along its length would be long charts (the rule of parameteriseAndCheck,
/// on its 3D length and half its girth): the two-seed split would cut it across its loops, from
/// its two ends, into shorter tubes and then rings (long_pipe of the stress set: blobs of 150-240 x
/// 90-160 texels at 1024^2); it is split along its length into two half-tubes (splitAnnulus).
/// Annuli that are not long (round a hole, short organic tubes) keep the two-seed split; so do
/// long ones outside the row-cut trials (a knotted tube splits worse along its length: knot1
/// 0.6147 -> 0.5895 at 1024^2), which try both.
bool longAnnulus(const ChartMesh& mesh, const SegmentInput& in) {
  if (!(in.longChartTexels < 1e300 || in.fixedDensity) || !isAnnulus(mesh)) return false;
  double length = 0, girth = 0;
  annulusSize(mesh, length, girth);
  return (in.fixedDensity || length * in.density > in.longChartTexels) && length > kLongChartAspect * 0.5 * girth;
}

/// Splits an invalid chart in two (counted by reason); the halves go into `out`. A long chart in
/// row-cut mode is cut across into row-length pieces instead; an annulus is split along its length.
void split(Work& w, const Pending& p, const SegmentInput& in, const Settings& st, AtlasReport& rep, std::vector<Pending>& out) {
  const uint64_t seedOption = in.seed;
  switch (w.verdict) {
    case Verdict::Closed: ++rep.splitsClosed; break;
    case Verdict::Overlap: ++rep.splitsOverlap; break;
    case Verdict::Distortion: ++rep.splitsDistortion; break;
    case Verdict::Fill: ++rep.splitsFill; break;
    case Verdict::Size: ++rep.splitsSize; break;
    case Verdict::Pack: ++rep.splitsPack; break;
    default: break;
  }
  // The seed depends on the chart (its smallest triangle) and the option, not on the order
  // of processing.
  const uint64_t seed = mix64(seedOption ^ mix64(uint64_t(w.mesh.triangles.front()) + 1));
  // Long charts and long tubes are recorded (the row-cut trials cut them again) and, in a trial,
  // cut into row-length pieces or split along their length.
  const bool tube = (in.longCharts || in.cutLength > 0 || in.tubesAlong) && longAnnulus(w.mesh, in);
  const bool longPiece = p.longPiece || w.longChart || tube;
  if ((w.longChart || tube) && in.longCharts && !p.longPiece) in.longCharts->push_back(w.mesh.triangles);
  if (w.longChart && in.cutLength > 0) {
    std::vector<std::vector<uint32_t>> pieces = cutAcross(w.mesh, w.uv, w.raster.size, in.cutLength);
    if (pieces.size() >= 2) {
      if (in.cuts) ++*in.cuts;
      for (std::vector<uint32_t>& piece : pieces) out.push_back({std::move(piece), p.depth + 1, true});
      return;
    }
  }
  // Splits follow creases of half the initial charts' crease angle where those cut the chart apart.
  const double splitCrease = st.crease < 180.0f ? kSplitCreaseShare * double(st.crease) : 180.0;
  auto halves = tube && (in.cutLength > 0 || in.tubesAlong) ? splitAnnulus(w.mesh, seed) : splitChart(w.mesh, seed, splitCrease);
  if (halves.first.empty() || halves.second.empty()) {
    // Never expected; guarantees progress: halves of the triangle list.
    std::vector<uint32_t> all = w.mesh.triangles;
    halves.first.assign(all.begin(), all.begin() + all.size() / 2);
    halves.second.assign(all.begin() + all.size() / 2, all.end());
  }
  if (!halves.first.empty()) out.push_back({std::move(halves.first), p.depth + 1, longPiece});
  if (!halves.second.empty()) out.push_back({std::move(halves.second), p.depth + 1, longPiece});
}

/// A chart that passed validation (or is one triangle) becomes Accepted.
Accepted accept(Work& w, const Pending& p) {
  if (w.uv.empty()) {
    // A one-triangle chart whose parameterisation was refused (cannot happen for a
    // projection, kept for safety): lay it out isometrically.
    ChartParam cp = parameterizeChart(w.mesh);
    w.uv = std::move(cp.uv);
    const MinRect r = minimalRectangle(w.uv);
    alignToRectangle(w.uv, r.angle);
  }
  return {std::move(w.mesh.triangles), std::move(w.mesh.tri), std::move(w.uv), p.depth, w.area3, w.l2Excess};
}

}  // namespace

namespace {

/// The rounds of parameterisation, checks, validation and splits, until every chart of `pending`
/// (and of its splits) is accepted.
std::vector<Accepted> rounds(std::vector<Pending> pending, const SegmentInput& in, const Settings& st, GpuSetup& gpu,
                             AtlasReport& rep, const Progress& progress) {
  const size_t nt = in.mesh->triangles.size();
  uint32_t counterSize = 0;
  std::vector<Accepted> accepted;
  size_t acceptedTriangles = 0;
  // Rounds: each ends with one GPU validation of every chart that passed the CPU checks. A chart
  // that fails a CPU check (closed, flipped, distorted, too big) is split at once and its halves
  // are parameterised in the same round, so the GPU sees fewer, larger batches, and the CPU has
  // work while the GPU set-up finishes. A chart's fate depends on the chart alone, so the charts
  // made are the same in any processing order.
  while (!pending.empty()) {
    std::vector<Work> work;
    std::vector<Pending> workOf;
    std::vector<Pending> cpu = std::move(pending);
    size_t cpuSplits = 0;
    while (!cpu.empty()) {
      std::vector<Work> cw(cpu.size());
      const auto tParam = Clock::now();
      parallelFor(cpu.size(), st.threads, [&](size_t i) { parameteriseAndCheck(in, st, cpu[i], cw[i]); });
      rep.secondsParam += since(tParam);
      std::vector<Pending> again;
      for (size_t i = 0; i < cw.size(); ++i) {
        if (cw[i].verdict == Verdict::Accept || cw[i].mesh.tri.size() <= 1) {
          work.push_back(std::move(cw[i]));
          workOf.push_back(std::move(cpu[i]));
        } else {
          split(cw[i], cpu[i], in, st, rep, again);
          ++cpuSplits;
        }
      }
      cpu = std::move(again);
    }

    const auto tVal = Clock::now();
    validate(work, in, st, gpu, counterSize, rep);
    rep.secondsValidate += since(tVal);

    std::vector<Pending> next;
    size_t gpuSplits = 0;
    for (size_t i = 0; i < work.size(); ++i) {
      Work& w = work[i];
      if (w.verdict == Verdict::Accept || w.mesh.tri.size() <= 1) {
        acceptedTriangles += w.mesh.tri.size();
        accepted.push_back(accept(w, workOf[i]));
      } else {
        split(w, workOf[i], in, st, rep, next);
        ++gpuSplits;
      }
    }
    if (std::getenv("RADATLAS_ATLAS_TRACE"))
      std::fprintf(stderr, "round: %zu charts to the GPU, %zu split on the CPU first, %zu split after the GPU\n",
                   work.size(), cpuSplits, gpuSplits);
    pending = std::move(next);
    report(progress, "atlas: charts", nt ? 0.9 * double(acceptedTriangles) / double(nt) : 0.9);
  }
  gpu.wait();  // a failed GPU set-up is an error even when no chart needed validation
  return accepted;
}

}  // namespace

std::vector<Accepted> segment(const SegmentInput& in, const Settings& st, GpuSetup& gpu, AtlasReport& rep,
                              const Progress& progress, Clock::time_point start) {
  report(progress, "atlas: charts", 0.0);
  std::vector<Pending> pending;
  for (std::vector<uint32_t>& c : initialCharts(*in.mesh, st.crease, in.splitMaterials)) pending.push_back({std::move(c), 0});
  rep.initialCharts = pending.size();
  rep.secondsCharts = since(start);
  std::vector<Accepted> accepted = rounds(std::move(pending), in, st, gpu, rep, progress);
  sortCharts(accepted);
  return accepted;
}

/// Merges (after the rounds): the two-seed split halves a chart where it failed, and the halves
/// are split again where they fail, so neighbours from different halves may together pass every
/// check that their common ancestor failed (a fold near one end of a chart split it through the
/// middle). Adjacent accepted charts of one initial chart are merged when their union passes every
/// check (CPU and validation) and its box with the gutter is no larger than theirs together: a
/// merge never costs the packer area, and saves the gutter between the two. Rounds: each chart
/// takes part in at most one trial per round (its neighbour of the longest shared border relative
/// to the shorter perimeter); a pair that failed is not tried again.
std::vector<Accepted> mergeCharts(std::vector<Accepted> acc, const SegmentInput& in, const Settings& st, GpuSetup& gpu,
                                  AtlasReport& rep, size_t& merges) {
  merges = 0;
  const PreparedMesh& mesh = *in.mesh;
  const size_t nt = mesh.triangles.size();
  std::vector<uint32_t> initialOf(nt, 0);
  {
    uint32_t k = 0;
    for (const std::vector<uint32_t>& c : initialCharts(mesh, st.crease, in.splitMaterials)) {
      for (uint32_t t : c) initialOf[t] = k;
      ++k;
    }
  }
  uint32_t counterSize = 0;
  std::vector<uint8_t> frozen(nt, 0);  // triangles of long charts: the row-cut trials cut them again
  if (in.longCharts)
    for (const std::vector<uint32_t>& c : *in.longCharts)
      for (uint32_t t : c) frozen[t] = 1;
  const double g = std::ceil(std::max(0.0, in.padding)) + 1.0;
  auto boxCost = [&](const std::vector<glm::dvec2>& uv) {
    glm::dvec2 hi(0.0);
    for (const glm::dvec2& q : uv) hi = glm::max(hi, q);  // accepted charts start at (0, 0)
    return (hi.x * in.density + g) * (hi.y * in.density + g);
  };
  auto edgeLength = [&](uint32_t t, int e) {
    const glm::uvec3 f = mesh.triangles[t];
    return double(glm::length(mesh.positions[f[(e + 1) % 3]] - mesh.positions[f[e]]));
  };
  // A chart is known by its smallest triangle and its size (a merge changes one or the other).
  using Key = std::tuple<uint32_t, size_t, uint32_t, size_t>;
  auto keyOf = [&](uint32_t a, uint32_t b) {
    return Key{acc[a].triangles.front(), acc[a].triangles.size(), acc[b].triangles.front(), acc[b].triangles.size()};
  };
  std::set<Key> tried;
  std::vector<uint32_t> chartOf(nt, ~0u);
  for (int round = 0; round < kMergeRounds; ++round) {
    for (size_t c = 0; c < acc.size(); ++c)
      for (uint32_t t : acc[c].triangles) chartOf[t] = uint32_t(c);
    // Shared border length of each adjacent pair, and each chart's perimeter.
    std::vector<double> perim(acc.size(), 0.0);
    std::vector<std::tuple<uint32_t, uint32_t, double>> shared;  // (a < b, length)
    for (size_t c = 0; c < acc.size(); ++c)
      for (uint32_t t : acc[c].triangles) {
        if (t >= nt) continue;
        for (int e = 0; e < 3; ++e) {
          const int o = mesh.neighbours[t][e];
          const uint32_t oc = o >= 0 ? chartOf[size_t(o)] : ~0u;
          if (oc == uint32_t(c)) continue;
          const double l = edgeLength(t, e);
          perim[c] += l;
          if (oc != ~0u && oc > c && initialOf[t] == initialOf[size_t(o)] && !frozen[t] && !frozen[size_t(o)])
            shared.push_back({uint32_t(c), oc, l});
        }
      }
    std::sort(shared.begin(), shared.end());
    struct Pair {
      double score;
      uint32_t a, b;
    };
    // A union's L2 excess is at least the lower of the parts' excess per area times its area (the
    // union's map restricted to each part is a map of that part, and each part's own map is about
    // the least excess per area it can have): pairs over the stretch share cannot pass, and are not
    // parameterised (armadillo: 45 of the about 100 trials per round that fail on distortion).
    auto overShare = [&](uint32_t a, uint32_t b) {
      if (acc[a].triangles.size() + acc[b].triangles.size() < kStretchShareMinTriangles) return false;
      const Accepted &A = acc[a], &B = acc[b];
      const double ra = A.area3 > 0 ? A.l2Excess / A.area3 : 0.0, rb = B.area3 > 0 ? B.l2Excess / B.area3 : 0.0;
      return std::min(ra, rb) * (A.area3 + B.area3) > st.stretchShare * in.totalArea;
    };
    std::vector<Pair> pairs;
    for (size_t i = 0; i < shared.size();) {
      const uint32_t a = std::get<0>(shared[i]), b = std::get<1>(shared[i]);
      double l = 0;
      for (; i < shared.size() && std::get<0>(shared[i]) == a && std::get<1>(shared[i]) == b; ++i) l += std::get<2>(shared[i]);
      if (tried.count(keyOf(a, b)) || overShare(a, b)) continue;
      pairs.push_back({l / std::max(1e-300, std::min(perim[a], perim[b])), a, b});
    }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
      return x.score != y.score ? x.score > y.score : std::tie(x.a, x.b) < std::tie(y.a, y.b);
    });
    std::vector<uint8_t> busy(acc.size(), 0);
    std::vector<Pair> trial;
    for (const Pair& p : pairs)
      if (!busy[p.a] && !busy[p.b]) busy[p.a] = busy[p.b] = 1, trial.push_back(p);
    if (trial.empty()) break;
    std::vector<Pending> pend(trial.size());
    for (size_t i = 0; i < trial.size(); ++i) {
      const Accepted &A = acc[trial[i].a], &B = acc[trial[i].b];
      pend[i].triangles = A.triangles;
      pend[i].triangles.insert(pend[i].triangles.end(), B.triangles.begin(), B.triangles.end());
      std::sort(pend[i].triangles.begin(), pend[i].triangles.end());
      pend[i].depth = std::min(A.depth, B.depth);
      tried.insert(keyOf(trial[i].a, trial[i].b));
    }
    std::vector<Work> work(trial.size());
    const auto tParam = Clock::now();
    parallelFor(trial.size(), st.threads, [&](size_t i) { parameteriseAndCheck(in, st, pend[i], work[i]); });
    rep.secondsParam += since(tParam);
    // The box test before the validation: a union that would take the packer more box area than its
    // parts is not merged whatever the raster says (Verdict::Pack: it would pack worse).
    size_t boxed = 0;
    for (size_t i = 0; i < trial.size(); ++i)
      if (work[i].verdict == Verdict::Accept &&
          boxCost(work[i].uv) > boxCost(acc[trial[i].a].uv) + boxCost(acc[trial[i].b].uv))
        work[i].verdict = Verdict::Pack, ++boxed;
    const auto tVal = Clock::now();
    validate(work, in, st, gpu, counterSize, rep);
    rep.secondsValidate += since(tVal);
    std::vector<uint8_t> gone(acc.size(), 0);
    std::vector<Accepted> merged;
    for (size_t i = 0; i < trial.size(); ++i) {
      Work& w = work[i];
      if (w.verdict != Verdict::Accept) continue;
      gone[trial[i].a] = gone[trial[i].b] = 1;
      merged.push_back(accept(w, pend[i]));
    }
    if (std::getenv("RADATLAS_ATLAS_TRACE"))
      std::fprintf(stderr, "merge round %d: %zu pairs tried, %zu merged, %zu with a larger box\n", round, trial.size(),
                   merged.size(), boxed);
    if (merged.empty()) break;
    merges += merged.size();
    removeMoved(acc, gone);
    for (Accepted& m : merged) acc.push_back(std::move(m));
  }
  sortCharts(acc);
  return acc;
}

std::vector<Accepted> segmentCharts(std::vector<std::vector<uint32_t>> charts, const SegmentInput& in,
                                    const Settings& st, GpuSetup& gpu, AtlasReport& rep, const Progress& progress) {
  std::vector<Pending> pending;
  for (std::vector<uint32_t>& c : charts) pending.push_back({std::move(c), 0});
  return rounds(std::move(pending), in, st, gpu, rep, progress);
}

std::vector<Accepted> resegment(std::vector<Accepted> folded, const SegmentInput& in, const Settings& st, GpuSetup& gpu,
                                AtlasReport& rep, const Progress& progress, bool forPacking) {
  std::vector<Pending> halves;
  for (Accepted& a : folded) {
    if (a.triangles.size() <= 1) continue;  // cannot fold
    Work w;
    w.mesh = extractChart(*in.mesh, a.triangles);
    w.verdict = forPacking ? Verdict::Pack : Verdict::Overlap;
    split(w, {a.triangles, a.depth}, in, st, rep, halves);
  }
  std::vector<Accepted> out = rounds(std::move(halves), in, st, gpu, rep, progress);
  for (Accepted& a : folded)
    if (a.triangles.size() <= 1) out.push_back(std::move(a));
  return out;
}

}  // namespace radatlas::atlas
