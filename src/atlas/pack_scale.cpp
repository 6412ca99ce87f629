// packFixed: the search on the uniform scale, in rounds of two trial packings (see pack.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "atlas/pack.h"
#include "atlas/pack_packer.h"
#include "core/parallel.h"
#include "radatlas/common.h"

namespace radatlas::atlas {

using namespace packing;

namespace {

// Up to this many charts, packFixed gives failures a second opinion (the other chart order) and
// probes a few scales inside and above its bracket. 192 rather than 128: the atlas stage's
// pack-driven splits take few-chart meshes past 128 (double-torus: 157 charts, 0.662 -> 0.670;
// elephant-with-holes, 178 charts: 0.6072 -> 0.6075, 1.3 -> 1.6 s wall). A finer bracket (1.002)
// was worse as often as better (knot1 0.615 -> 0.603, twisted blade 0.744 -> 0.731).
constexpr size_t kProbeCharts = 192;
// packFixed's scale search stops when its bracket [lo, hi) is this narrow: up to kProbeCharts
// charts, up to kManyCharts, and more. 1% of scale is up to 2% of utilization: the corpus's
// scenes of a few hundred to a few thousand charts (poolTable, elephant-with-holes) are worth the
// round or two more; at assembly sizes (7,586 charts at 1M triangles) each trial is a full packing.
constexpr double kBracketFew = 1.005, kBracketMany = 1.004, kBracketHuge = 1.012;
constexpr size_t kManyCharts = 4000;

}  // namespace

PackResult packFixed(const std::vector<PackChart>& charts, const PackOptions& options) {
  Packer pk(charts, options);
  PackResult res;
  res.width = options.width;
  res.height = options.height;
  res.pages = 1;
  const int W = int(options.width), H = int(options.height);
  res.placements.assign(charts.size(), Placement{});
  if (pk.order.empty()) {
    res.scale = 1.0f;
    return res;
  }
  // Upper bounds on the scale: total area, and each chart's box in its better quarter turn.
  double totalArea = 0, sMax = std::numeric_limits<double>::infinity(), maxBox = 0;
  for (uint32_t i : pk.order) {
    const Prepared& p = pk.prep[i];
    totalArea += p.area;
    maxBox = std::max(maxBox, std::max(p.box.x, p.box.y));
    auto capFor = [&](double bw, double bh) {
      double c = std::numeric_limits<double>::infinity();
      if (bw > 0) c = std::min(c, W / bw);
      if (bh > 0) c = std::min(c, H / bh);
      return c;
    };
    double cap = capFor(p.box.x, p.box.y);
    if (options.rotate90) cap = std::max(cap, capFor(p.box.y, p.box.x));
    sMax = std::min(sMax, cap);
  }
  const double sFull = totalArea > 0 ? std::sqrt(double(W) * H / totalArea) : sMax;  // 100% fill
  sMax = std::min(sMax, sFull);
  if (!std::isfinite(sMax)) {
    // Every chart is a point: the scale changes nothing.
    sMax = 1.0;
  }
  // PackOptions::scaleFloor: once nothing at or above it can pack, the caller keeps what it has.
  const double floor = options.scaleFloor;
  auto belowFloor = [&res] {
    res.belowFloor = true;
    res.scale = 0.0f;
    return res;
  };
  if (floor > 0 && floor > sMax) return belowFloor();  // over every scale that can pack

  // Trials run in rounds of up to two, on two threads when the machine has them. The scales of a
  // round depend only on earlier rounds, so the result does not depend on the thread count.
  struct Job {
    double s = 0;
    bool alt = false, ok = false;
    double placed = 0;  // share of the chart area placed
    int usedH = 0;
    std::vector<Placement> pl;
    Page page;
  };
  Packer pk2(pk);  // the second worker: same prepared charts, its own scratch
  Job jobs[2];
  const unsigned threads = threadCount(options.threads, 2);
  auto runJob = [&](Job& j, Packer& p) {
    const float fs = float(j.s);
    j.ok = fs > 0.0f && p.packOne(W, H, fs, j.pl, j.page, j.alt);
    j.placed = totalArea > 0 ? p.placedArea / totalArea : 1.0;
    j.usedH = j.page.usedH;
  };
  auto runRound = [&](int n) {
    res.trials += uint32_t(n);
    // Job k always uses packer k (its own scratch), on whichever thread takes it.
    parallelFor(size_t(n), threads, [&](size_t k) { runJob(jobs[k], k ? pk2 : pk); });
    if (std::getenv("RADATLAS_PACK_TRACE"))
      for (int k = 0; k < n; ++k)
        std::fprintf(stderr, "trial s %.5f alt %d ok %d placed %.3f usedH %d\n", jobs[k].s, int(jobs[k].alt), int(jobs[k].ok), jobs[k].placed, jobs[k].usedH);
    for (int k = 0; k < n; ++k)
      if (jobs[k].ok && float(jobs[k].s) > res.scale) {
        res.scale = float(jobs[k].s);
        res.placements = jobs[k].pl;
      }
  };

  // Search on the scale. What a trial leaves tells where to go next: a success that used only the
  // lower usedH rows can grow by about sqrt(H / usedH); a failure that placed a share f of the
  // area must shrink by about sqrt(f). Each round tries two scales: before a bracket exists, the
  // estimate and a step beyond it; inside a bracket [lo, hi), points near the estimate or the
  // thirds (log scale), or for few charts a second opinion on hi. Stops when hi / lo is under
  // kBracketFew (few charts: cheap trials), kBracketMany or kBracketHuge (each trial is a full packing of many
  // charts, and the last 1% of scale is worth at most 2% of utilization). Success is not monotone
  // in the scale (a slightly larger scale can pack where a smaller one did not): hi is the
  // lowest failure above the best success.
  double lo = 0, predLo = 0, loPlacedFail = 1.0;
  struct Failure {
    double s;
    bool altTried;  // failed with both chart orders
  };
  std::vector<Failure> failures;
  auto lowestFailureAbove = [&]() -> const Failure* {
    const Failure* h = nullptr;
    for (const Failure& f : failures)
      if (f.s > lo && (!h || f.s < h->s)) h = &f;
    return h;
  };
  auto hiAbove = [&] {
    const Failure* f = lowestFailureAbove();
    return f ? f->s : std::numeric_limits<double>::infinity();
  };
  // Few charts: success is least monotone (one big chart decides) and trials are cheap, so a
  // failure in the bracket gets a second opinion from the other chart order.
  const bool secondOpinions = pk.order.size() <= kProbeCharts;
  for (int round = 0;; ++round) {
    const Failure* hf = lowestFailureAbove();
    const double hi = hf ? hf->s : std::numeric_limits<double>::infinity();
    double c0, c1;
    bool alt0 = false;
    if (lo == 0 && !std::isfinite(hi) && round == 0 && options.scaleHint > 0) {
      c0 = std::min(sMax, options.scaleHint);
      c1 = std::min(sMax, options.scaleHint * 1.01);
    } else if (lo == 0 && !std::isfinite(hi)) {
      c0 = std::min(sMax, sFull * std::sqrt(0.70));
      c1 = std::min(sMax, sFull * std::sqrt(0.78));
    } else if (lo == 0) {
      // Below this every chart is a sub-texel speck: smaller scales pack the same footprints.
      if (hi * maxBox < 0.05 || !(float(hi) > 0.0f)) {
        if (floor > 0) return belowFloor();
        throw Error("atlas packing: " + std::to_string(pk.order.size()) + " charts do not fit in one " +
                    std::to_string(W) + "x" + std::to_string(H) + " page with padding " + std::to_string(pk.pad) +
                    " at any scale");
      }
      c1 = hi * std::clamp(std::sqrt(loPlacedFail) * 0.99, 0.85, 0.97);
      c0 = c1 * 0.92;
    } else if (!std::isfinite(hi)) {
      c0 = std::min(sMax, lo * std::clamp(predLo / lo * 0.995, 1.004, 1.3));
      c1 = std::min(sMax, c0 * 1.01);
    } else if (!hf->altTried && secondOpinions) {
      // The lowest failure gets a second opinion from the other chart order (one big chart that
      // did not fit often fits when placed earlier), beside a point under it.
      c0 = hi;
      alt0 = true;
      c1 = std::sqrt(lo * hi);
      if (predLo > lo * 1.002 && predLo < hi) c1 = std::max(lo * 1.002, std::min(predLo * 0.997, hi / 1.002));
    } else {
      const double r = std::cbrt(hi / lo);
      c0 = lo * r;
      c1 = lo * r * r;
      // A wide bracket with an estimate inside: try just under and just over the estimate.
      if (hi > lo * 1.012 && predLo > lo * 1.002 && predLo < hi) {
        const double a = std::max(lo * 1.002, predLo * 0.997), b = std::min(hi / 1.002, a * 1.007);
        if (b > a) c0 = a, c1 = b;
      }
    }
    bool alt1 = false;
    int n = alt0 || c1 > c0 * (1.0 + 1e-7) ? 2 : 1;
    if (floor > 0 && lo == 0) {
      // Nothing below the floor is of use: candidates under it are raised to it. The floor gets the
      // regular order and, for few charts, the other order (beside it, or after it failed).
      bool floorFailed = false;
      for (const Failure& f : failures) floorFailed |= f.s == floor;
      if (floorFailed) {
        c0 = c1 = floor, alt0 = true, n = 1;
      } else {
        c0 = std::max(c0, floor), c1 = std::max(c1, floor);
        if (c1 > c0 * (1.0 + 1e-7)) n = 2;
        else if (secondOpinions) alt1 = true, n = 2;
        else n = 1;
      }
    }
    jobs[0].s = c0;
    jobs[1].s = c1;
    jobs[0].alt = alt0;
    jobs[1].alt = alt1;
    runRound(n);
    for (int k = 0; k < n; ++k) {
      const Job& j = jobs[k];
      if (j.ok) {
        if (j.s > lo) {
          lo = j.s;
          predLo = j.s * std::sqrt(double(H) / std::max(1, j.usedH));
        }
      } else if (j.alt) {
        for (Failure& f : failures)
          if (f.s == j.s) f.altTried = true;
      } else {
        failures.push_back({j.s, false});
      }
    }
    if (lo == 0 && floor > 0) {
      // The floor failed with every order it gets: the caller keeps what it has.
      for (const Failure& f : failures)
        if (f.s == floor && (f.altTried || !secondOpinions)) return belowFloor();
    }
    if (lo == 0) {
      // The lowest failure's placed share guides the next shrink.
      double fmin = std::numeric_limits<double>::infinity();
      for (int k = 0; k < n; ++k)
        if (!jobs[k].ok && jobs[k].s < fmin) fmin = jobs[k].s, loPlacedFail = jobs[k].placed;
    }
    const double h2 = hiAbove();
    const double bracket = secondOpinions ? kBracketFew : pk.order.size() <= kManyCharts ? kBracketMany : kBracketHuge;
    if (lo > 0 && (h2 <= lo * bracket || lo >= sMax * (1 - 1e-9))) break;
    if (round >= 20) break;  // non-monotone corner cases: keep the best found
  }
  // Few charts: trials are cheap and success is least monotone (one big chart decides), so probe
  // inside the bracket and a little above it with both orders.
  const double hi = hiAbove();
  if (secondOpinions && lo > 0 && std::isfinite(hi)) {
    for (int k = 1; k <= 5; ++k) {
      const double sp = std::min(sMax, k <= 3 ? lo * std::pow(hi / lo, 0.25 * k) : hi * (1.0 + 0.006 * (k - 3)));
      if (!(float(sp) > res.scale)) continue;
      jobs[0].s = jobs[1].s = sp;
      jobs[0].alt = false;
      jobs[1].alt = true;
      runRound(2);
    }
  }
  return res;
}

}  // namespace radatlas::atlas
