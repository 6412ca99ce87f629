// buildAtlas: the paper's loop between parameterisation and segmentation (section 2), then
// packing, plus the report, the debug picture and the lightmap UVs of input triangles.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <numeric>
#include <optional>
#include <exception>
#include <functional>
#include <thread>

#include <stb/stb_image_write.h>

#include "atlas/chart.h"
#include "atlas/pack.h"
#include "gpu/raster_count.h"
#include "radatlas/atlas.h"

namespace radatlas {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Pending {
  std::vector<uint32_t> triangles;
  uint32_t depth = 0;
};

/// A chart that passed validation, in chart units, aligned to its minimal rectangle.
struct Accepted {
  std::vector<uint32_t> triangles;
  std::vector<glm::uvec3> tri;     // local vertex indices
  std::vector<glm::dvec2> uv;      // per local vertex
  uint32_t depth = 0;
};

enum class Verdict : uint8_t { Accept, Closed, Overlap, Distortion, Fill, Size };

/// What the CPU part of one round produced for one pending chart.
struct Work {
  atlas::ChartMesh mesh;
  std::vector<glm::dvec2> uv;
  atlas::RasterChart raster;
  Verdict verdict = Verdict::Accept;
};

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
}

double triangleArea(const PreparedMesh& m, uint32_t t) {
  const glm::uvec3 f = m.triangles[t];
  const glm::dvec3 a(m.positions[f.x]), b(m.positions[f.y]), c(m.positions[f.z]);
  return 0.5 * glm::length(glm::cross(b - a, c - a));
}

/// Runs fn(i) for i in [0, n) on up to `threads` threads; results must be written per index.
template <class Fn> void parallelFor(size_t n, unsigned threads, Fn&& fn) {
  if (n == 0) return;
  threads = std::max(1u, std::min<unsigned>(threads, unsigned(n)));
  std::atomic<size_t> next{0};
  auto body = [&] {
    for (size_t i; (i = next.fetch_add(1)) < n;) fn(i);
  };
  if (threads == 1) return body();
  std::vector<std::thread> pool;
  std::exception_ptr error;
  std::mutex m;
  for (unsigned k = 0; k < threads; ++k)
    pool.emplace_back([&] {
      try {
        body();
      } catch (...) {
        std::lock_guard<std::mutex> l(m);
        if (!error) error = std::current_exception();
        next = n;
      }
    });
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

uint32_t colourOf(uint32_t chart) {
  const uint64_t h = atlas::mix64(chart * 0x9E3779B97F4A7C15ull + 17);
  // Bright, distinct colours: each channel in [64, 255].
  const uint32_t r = 64 + (h & 0xFF) * 191 / 255, g = 64 + ((h >> 8) & 0xFF) * 191 / 255, b = 64 + ((h >> 16) & 0xFF) * 191 / 255;
  return r | (g << 8) | (b << 16) | 0xFF000000u;
}

}  // namespace

/// The prepared mesh plus, as triangles nt.., the removed triangles that get charts of their
/// own: duplicates over their twin's vertices in their own corner order, and non-degenerate
/// zero-area triangles over three new vertices. Only the fields the atlas reads are filled.
struct Augmented {
  PreparedMesh mesh;
  std::vector<uint32_t> removedOf;   // per extra triangle: index in PreparedMesh::removed
};

bool augment(const Scene& scene, const PreparedMesh& pm, Augmented& out) {
  const size_t nt = pm.triangles.size();
  double D = pm.boundsDiagonal;
  if (!(D > 0)) {
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const glm::vec3& p : pm.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
    D = pm.positions.empty() ? 0.0 : glm::length(hi - lo);
  }
  std::vector<glm::uvec3> extra;
  std::vector<uint32_t> extraMaterial;
  std::vector<glm::vec3> newPositions;
  const uint32_t firstNew = uint32_t(pm.positions.size());
  for (size_t r = 0; r < pm.removed.size(); ++r) {
    const RemovedTriangle& rt = pm.removed[r];
    if (rt.object >= scene.objects.size() || rt.triangle >= scene.objects[rt.object].triangles.size()) continue;
    const Object& obj = scene.objects[rt.object];
    const glm::uvec3 in = obj.triangles[rt.triangle];
    if (std::max({in.x, in.y, in.z}) >= obj.positions.size()) continue;
    const glm::vec3 p[3] = {obj.positions[in.x], obj.positions[in.y], obj.positions[in.z]};
    if (rt.reason == RemovalReason::Duplicate && rt.twin < nt) {
      const glm::uvec3 tw = pm.triangles[rt.twin];
      glm::uvec3 d;
      for (int k = 0; k < 3; ++k) {
        int best = 0;
        float bd = glm::distance(p[k], pm.positions[tw[0]]);
        for (int j = 1; j < 3; ++j)
          if (float dj = glm::distance(p[k], pm.positions[tw[j]]); dj < bd) bd = dj, best = j;
        d[k] = tw[best];
      }
      if (d.x == d.y || d.y == d.z || d.x == d.z) continue;
      extra.push_back(d);
      extraMaterial.push_back(rt.twin < pm.triangleMaterial.size() ? pm.triangleMaterial[rt.twin] : 0);
      out.removedOf.push_back(uint32_t(r));
    } else if (rt.reason == RemovalReason::ZeroArea) {
      const double a = 0.5 * glm::length(glm::cross(glm::dvec3(p[1]) - glm::dvec3(p[0]), glm::dvec3(p[2]) - glm::dvec3(p[0])));
      // The evaluator's degenerate bound is 1e-12 D^2: keep a margin so that every triangle it
      // measures has texels (a point UV elsewhere would be "UV-degenerate" there).
      if (!(a >= 1e-13 * D * D) || !(a > 0)) continue;
      const uint32_t base = firstNew + uint32_t(newPositions.size());
      for (int k = 0; k < 3; ++k) newPositions.push_back(p[k]);
      extra.push_back(glm::uvec3(base, base + 1, base + 2));
      extraMaterial.push_back(rt.triangle < obj.triangleMaterial.size() ? obj.triangleMaterial[rt.triangle] : 0);
      out.removedOf.push_back(uint32_t(r));
    }
  }
  if (extra.empty()) return false;
  PreparedMesh& m = out.mesh;
  m.positions = pm.positions;
  m.positions.insert(m.positions.end(), newPositions.begin(), newPositions.end());
  m.triangles = pm.triangles;
  m.triangles.insert(m.triangles.end(), extra.begin(), extra.end());
  m.neighbours = pm.neighbours;
  m.neighbours.resize(nt, glm::ivec3(-1));
  m.neighbours.resize(m.triangles.size(), glm::ivec3(-1));
  m.triangleMaterial = pm.triangleMaterial;
  m.triangleMaterial.resize(nt, 0);
  m.triangleMaterial.insert(m.triangleMaterial.end(), extraMaterial.begin(), extraMaterial.end());
  // Extra triangles are neighbours of each other across an edge used exactly twice in
  // opposite directions (never of prepared triangles: they lie on top of those).
  struct HalfEdge { uint32_t lo, hi, tri; uint8_t k; bool forward; };
  std::vector<HalfEdge> he;
  for (size_t i = 0; i < extra.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = extra[i][k], b = extra[i][(k + 1) % 3];
      he.push_back({std::min(a, b), std::max(a, b), uint32_t(nt + i), uint8_t(k), a < b});
    }
  std::sort(he.begin(), he.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.tri != y.tri ? x.tri < y.tri : x.k < y.k;
  });
  for (size_t i = 0; i < he.size();) {
    size_t j = i + 1;
    while (j < he.size() && he[j].lo == he[i].lo && he[j].hi == he[i].hi) ++j;
    if (j - i == 2 && he[i].forward != he[i + 1].forward) {
      m.neighbours[he[i].tri][he[i].k] = int(he[i + 1].tri);
      m.neighbours[he[i + 1].tri][he[i + 1].k] = int(he[i].tri);
    }
    i = j;
  }
  return true;
}

Atlas buildAtlasCore(const GpuSource& gpuSource, const Scene* scene, const PreparedMesh& prepared,
                     const AtlasOptions& options, const Progress& progress) {
  checkOptions(options);
  const auto tStart = Clock::now();
  // GPU set-up (the context, when the caller creates it lazily, and the validation pipelines:
  // tens of milliseconds of driver loading and shader compiling on lavapipe) runs on a thread
  // while the first round of charts is parameterised on the CPU.
  gpu::Context* gpuPtr = nullptr;
  std::optional<gpu::CounterRaster> raster;
  std::exception_ptr gpuError;
  std::thread gpuSetup([&] {
    try {
      gpuPtr = &gpuSource();
      raster.emplace(*gpuPtr);
      raster->warmUp(gpu::Coverage::Centre);
    } catch (...) {
      gpuError = std::current_exception();
    }
  });
  struct Joiner {
    std::thread& t;
    ~Joiner() {
      if (t.joinable()) t.join();
    }
  } joiner{gpuSetup};
  double secondsGpuWait = 0;
  auto gpuReady = [&] {
    if (gpuSetup.joinable()) {
      const auto t = Clock::now();
      gpuSetup.join();
      secondsGpuWait = since(t);
    }
    if (gpuError) std::rethrow_exception(gpuError);
  };
  Augmented aug;
  const bool augmented = scene && augment(*scene, prepared, aug);
  const PreparedMesh& mesh = augmented ? aug.mesh : prepared;
  const size_t ntPrepared = prepared.triangles.size();
  const bool fixed = options.width != 0;
  const float crease = options.creaseAngleDegrees >= 0 ? options.creaseAngleDegrees : atlas::kDefaultCreaseAngle;
  const double maxDistortion = options.maxDistortion >= 0 ? options.maxDistortion : atlas::kDefaultMaxDistortion;
  const double minFill = options.minFill >= 0 ? options.minFill : atlas::kDefaultMinFill;
  const double maxStretch = options.maxStretch >= 0 ? options.maxStretch : atlas::kDefaultMaxStretch;
  const double stretchShare = atlas::kStretchShare;
  const size_t nt = mesh.triangles.size();  // including the extra ones

  Atlas atlas;
  AtlasReport& rep = atlas.report;
  atlas.width = fixed ? options.width : 0;
  atlas.height = fixed ? options.height : 0;
  atlas.cornerUV.assign(ntPrepared * 3, glm::vec2(0.0f));
  atlas.trianglePage.assign(ntPrepared, 0);
  atlas.triangleChart.assign(ntPrepared, 0);
  std::vector<glm::vec2> allUV(nt * 3, glm::vec2(0.0f));
  if (scene) {
    atlas.removedUV.assign(prepared.removed.size() * 3, glm::vec2(0.0f));
    atlas.removedPage.assign(prepared.removed.size(), 0);
    atlas.removedHasChart.assign(prepared.removed.size(), 0);
  }

  double totalArea = 0;
  for (size_t t = 0; t < nt; ++t) totalArea += triangleArea(mesh, uint32_t(t));

  // ---- initial charts
  report(progress, "atlas: charts", 0.0);
  std::vector<Pending> pending;
  for (std::vector<uint32_t>& c : atlas::initialCharts(mesh, crease, options.splitMaterials))
    pending.push_back({std::move(c), 0});
  rep.initialCharts = pending.size();
  rep.secondsCharts = since(tStart);

  // Validation density: the final one in fixed-density mode; in fixed-size mode an estimate of
  // the packer's result (it fills about 70% of the page with chart area).
  double density = fixed ? std::sqrt(0.7 * double(options.width) * double(options.height) / std::max(totalArea, 1e-300))
                         : double(options.texelsPerUnit);
  if (!std::isfinite(density) || density <= 0) density = 1.0;
  // In fixed-density mode a chart must fit one page: bigger ones are split ("size").
  const double maxChartTexels = fixed ? 1e300 : double(options.maxResolution) - 2.0 * std::ceil(options.padding) - 2.0;

  uint32_t counterSize = 0;
  std::vector<Accepted> accepted;
  size_t acceptedTriangles = 0;
  const unsigned threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));

  // A chart that passed validation (or is one triangle) joins `accepted`.
  auto acceptChart = [&](Work& w, const Pending& p) {
    if (w.uv.empty()) {
      // A one-triangle chart whose parameterisation was refused (cannot happen for a
      // projection, kept for safety): lay it out isometrically.
      atlas::ChartParam cp = atlas::parameterizeChart(w.mesh);
      w.uv = std::move(cp.uv);
      const atlas::MinRect r = atlas::minimalRectangle(w.uv);
      atlas::alignToRectangle(w.uv, r.angle);
    }
    acceptedTriangles += w.mesh.tri.size();
    accepted.push_back({std::move(w.mesh.triangles), std::move(w.mesh.tri), std::move(w.uv), p.depth});
  };
  // An invalid chart is split in two; the halves go into `out`.
  auto splitInto = [&](Work& w, const Pending& p, std::vector<Pending>& out) {
    switch (w.verdict) {
      case Verdict::Closed: ++rep.splitsClosed; break;
      case Verdict::Overlap: ++rep.splitsOverlap; break;
      case Verdict::Distortion: ++rep.splitsDistortion; break;
      case Verdict::Fill: ++rep.splitsFill; break;
      case Verdict::Size: ++rep.splitsSize; break;
      default: break;
    }
    // The seed depends on the chart (its smallest triangle) and the option, not on the order
    // of processing.
    const uint64_t seed = atlas::mix64(options.seed ^ atlas::mix64(uint64_t(w.mesh.triangles.front()) + 1));
    auto halves = atlas::splitChart(w.mesh, seed);
    if (halves.first.empty() || halves.second.empty()) {
      // Never expected; guarantees progress: halves of the triangle list.
      std::vector<uint32_t> all = w.mesh.triangles;
      halves.first.assign(all.begin(), all.begin() + all.size() / 2);
      halves.second.assign(all.begin() + all.size() / 2, all.end());
    }
    if (!halves.first.empty()) out.push_back({std::move(halves.first), p.depth + 1});
    if (!halves.second.empty()) out.push_back({std::move(halves.second), p.depth + 1});
  };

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
      // ---- CPU: chart meshes, parameterisation, flips and distortion (parallel, per index)
      const auto tParam = Clock::now();
      parallelFor(cpu.size(), threads, [&](size_t i) {
        Work& w = cw[i];
        w.mesh = atlas::extractChart(mesh, cpu[i].triangles);
        if (w.mesh.tri.size() > 1 && w.mesh.boundaryEdges == 0) {
          w.verdict = Verdict::Closed;
          return;
        }
        atlas::ChartParam p = atlas::parameterizeChart(w.mesh);
        if (!p.solved) {
          w.verdict = Verdict::Distortion;
          return;
        }
        w.uv = std::move(p.uv);
        if (w.mesh.tri.size() > 1) {
          const atlas::ChartMeasure m = atlas::measureChart(w.mesh, w.uv);
          if (m.flipped > 0 || m.uvDegenerate > 0) {
            w.verdict = Verdict::Overlap;
            return;
          }
          // Angle distortion: a per-chart bound, and a share of the whole mesh's L2 excess
          // (L2^2 - 1 = sum over charts of A_c e_c / A_total with e_c = the chart's own L2^2 - 1),
          // so that big charts are split until each adds little. Charts of few triangles are
          // exempt: their excess comes from coarse faceting, which splitting hardly reduces.
          const double excess = std::max(0.0, m.l2Sum / std::max(m.area3, 1e-300) - 1.0);
          if (m.areaDistortion > maxDistortion || excess > maxStretch * maxStretch - 1.0 ||
              (w.mesh.tri.size() >= atlas::kStretchShareMinTriangles && excess * m.area3 > stretchShare * totalArea)) {
            w.verdict = Verdict::Distortion;
            return;
          }
        }
        const atlas::MinRect r = atlas::minimalRectangle(w.uv);
        w.raster.size = atlas::alignToRectangle(w.uv, r.angle);
        if (w.mesh.tri.size() > 1 && std::max(w.raster.size.x, w.raster.size.y) * density > maxChartTexels) {
          w.verdict = Verdict::Size;
          return;
        }
        w.raster.corners.reserve(w.mesh.tri.size() * 3);
        for (const glm::uvec3& f : w.mesh.tri)
          for (int k = 0; k < 3; ++k) w.raster.corners.push_back(glm::vec2(w.uv[f[k]]));
      });
      rep.secondsParam += since(tParam);
      std::vector<Pending> again;
      for (size_t i = 0; i < cw.size(); ++i) {
        if (cw[i].verdict == Verdict::Accept || cw[i].mesh.tri.size() <= 1) {
          work.push_back(std::move(cw[i]));
          workOf.push_back(std::move(cpu[i]));
        } else {
          splitInto(cw[i], cpu[i], again);
          ++cpuSplits;
        }
      }
      cpu = std::move(again);
    }

    // ---- GPU: overlap and fill of every surviving multi-triangle chart, few submissions
    const auto tVal = Clock::now();
    if (!counterSize) {
      gpuReady();
      counterSize = std::min<uint32_t>(4096, std::max<uint32_t>(256, gpuPtr->properties().limits.maxImageDimension2D));
    }
    std::vector<const atlas::RasterChart*> toRaster;
    std::vector<size_t> rasterOf;
    for (size_t i = 0; i < work.size(); ++i)
      if (work[i].verdict == Verdict::Accept && work[i].mesh.tri.size() > 1)
        toRaster.push_back(&work[i].raster), rasterOf.push_back(i);
    const std::vector<atlas::RasterResult> rr =
        atlas::rasterizeCharts(*raster, counterSize, toRaster, density, rep.validationSubmits);
    for (size_t k = 0; k < rr.size(); ++k) {
      Work& w = work[rasterOf[k]];
      if (rr[k].overlap > 0) w.verdict = Verdict::Overlap;
      else if (rr[k].rectTexels >= atlas::kFillMinRectTexels && double(rr[k].used) < minFill * rr[k].rectTexels)
        w.verdict = Verdict::Fill;
    }
    rep.secondsValidate += since(tVal);

    // ---- accept or split
    std::vector<Pending> next;
    size_t gpuSplits = 0;
    for (size_t i = 0; i < work.size(); ++i) {
      Work& w = work[i];
      if (w.verdict == Verdict::Accept || w.mesh.tri.size() <= 1) {
        acceptChart(w, workOf[i]);
      } else {
        splitInto(w, workOf[i], next);
        ++gpuSplits;
      }
    }
    if (std::getenv("RADATLAS_ATLAS_TRACE"))
      std::fprintf(stderr, "round: %zu charts to the GPU, %zu split on the CPU first, %zu split after the GPU\n",
                   work.size(), cpuSplits, gpuSplits);
    pending = std::move(next);
    report(progress, "atlas: charts", nt ? 0.9 * double(acceptedTriangles) / double(nt) : 0.9);
  }
  gpuReady();  // a failed GPU set-up is an error even when no chart needed validation
  // Deterministic chart order: by smallest triangle.
  std::sort(accepted.begin(), accepted.end(),
            [](const Accepted& a, const Accepted& b) { return a.triangles.front() < b.triangles.front(); });
  rep.charts = 0;
  for (const Accepted& a : accepted) rep.charts += a.triangles.front() < ntPrepared;

  // ---- packing
  const auto tPack = Clock::now();
  report(progress, "atlas: pack", 0.0);
  std::vector<atlas::PackChart> packCharts(accepted.size());
  for (size_t c = 0; c < accepted.size(); ++c) {
    std::vector<glm::vec2>& uv = packCharts[c].uv;
    uv.reserve(accepted[c].tri.size() * 3);
    for (const glm::uvec3& f : accepted[c].tri)
      for (int k = 0; k < 3; ++k) uv.push_back(glm::vec2(accepted[c].uv[f[k]]));
  }
  atlas::PackOptions po;
  po.padding = options.padding;
  po.rotate90 = true;
  po.alignToMinimalRectangle = false;  // charts are already aligned (the fill test needed it)
  atlas::PackResult pr;
  if (accepted.empty()) {
    pr.width = fixed ? options.width : 1, pr.height = fixed ? options.height : 1, pr.pages = 1;
    pr.scale = float(density);
  } else if (fixed) {
    po.width = options.width, po.height = options.height;
    pr = atlas::packFixed(packCharts, po);
  } else {
    po.width = po.height = options.maxResolution;
    pr = atlas::packScaled(packCharts, options.texelsPerUnit, po);
  }
  atlas.width = pr.width, atlas.height = pr.height, atlas.pages = std::max(1u, pr.pages);
  rep.texelsPerUnit = pr.scale;
  const glm::vec2 inv(1.0f / float(atlas.width), 1.0f / float(atlas.height));
  std::vector<std::vector<glm::vec2>> pageCorners(atlas.pages);
  for (size_t c = 0; c < accepted.size(); ++c) {
    const atlas::Placement& pl = pr.placements[c];
    const std::vector<glm::vec2> placed = atlas::placeChart(packCharts[c], pr.scale, pl);
    const std::vector<uint32_t>& tris = accepted[c].triangles;
    for (size_t i = 0; i < tris.size(); ++i)
      for (int k = 0; k < 3; ++k) allUV[3 * tris[i] + k] = placed[3 * i + k] * inv;
    std::vector<glm::vec2>& pc = pageCorners[std::min(pl.page, atlas.pages - 1)];
    pc.insert(pc.end(), placed.begin(), placed.end());
    if (tris.front() >= ntPrepared) {
      // A chart of removed triangles (extra triangles never join prepared ones).
      ++rep.removedCharts;
      if (tris.size() == 1) {
        // A zero-area sliver can be thinner than float UVs (and the evaluator's 1/65536-texel
        // grid) resolve: raise its apex to 1/1000 texel above the longest edge. It is alone in
        // its chart and the packer's 1/256-texel margin covers the move.
        glm::dvec2 q[3];
        for (int k = 0; k < 3; ++k) q[k] = glm::dvec2(placed[k]);
        int base = 0;
        double best = -1;
        for (int k = 0; k < 3; ++k)
          if (double l = glm::length(q[(k + 1) % 3] - q[k]); l > best) best = l, base = k;
        const glm::dvec2 a = q[base], b = q[(base + 1) % 3];
        glm::dvec2& c = q[(base + 2) % 3];
        if (best > 0) {
          const glm::dvec2 d = (b - a) / best;
          glm::dvec2 n(-d.y, d.x);
          double h = glm::dot(c - a, n);
          if (h < 0) n = -n, h = -h;
          const double minH = 1e-3;
          if (h < minH) c += n * (minH - h);
          for (int k = 0; k < 3; ++k) allUV[3 * tris[0] + k] = glm::vec2(q[k]) * inv;
        }
      }
      for (uint32_t t : tris) {
        const uint32_t r = aug.removedOf[t - ntPrepared];
        atlas.removedHasChart[r] = 1;
        atlas.removedPage[r] = pl.page;
        for (int k = 0; k < 3; ++k) atlas.removedUV[3 * r + k] = allUV[3 * t + k];
      }
      continue;
    }
    const uint32_t id = uint32_t(atlas.charts.size());
    AtlasChart& ch = atlas.charts.emplace_back();
    ch.triangles = std::move(accepted[c].triangles);
    ch.page = pl.page;
    ch.splits = accepted[c].depth;
    glm::vec2 lo(1e30f), hi(-1e30f);
    for (const glm::vec2& p : placed) lo = glm::min(lo, p), hi = glm::max(hi, p);
    ch.origin = glm::uvec2(glm::max(glm::floor(lo), glm::vec2(0.0f)));
    ch.size = glm::uvec2(glm::max(glm::ceil(hi) - glm::vec2(ch.origin), glm::vec2(0.0f)));
    for (uint32_t t : ch.triangles) {
      atlas.trianglePage[t] = pl.page;
      atlas.triangleChart[t] = id;
      for (int k = 0; k < 3; ++k) atlas.cornerUV[3 * t + k] = allUV[3 * t + k];
    }
  }
  rep.secondsPack = since(tPack);

  // ---- figures of the result: utilization, overlap texels (charts never share a texel, so a
  // texel covered twice is a fold inside one chart) and stretch
  size_t usedTexels = 0;
  const auto tUtil = Clock::now();
  // Exact CPU count (the same rule as the GPU raster); cheaper than a GPU pass plus readback
  // for one image on lavapipe, and independent of the device.
  for (uint32_t p = 0; p < atlas.pages; ++p) {
    if (pageCorners[p].empty()) continue;
    const std::vector<uint32_t> counts =
        gpu::countTrianglesCpu(pageCorners[p], atlas.width, atlas.height, gpu::Coverage::Centre);
    for (uint32_t c : counts) usedTexels += c != 0, rep.overlapTexels += c > 1;
  }
  if (std::getenv("RADATLAS_ATLAS_TRACE"))
    std::fprintf(stderr, "waited %.3f s for the GPU set-up, utilization count %.3f s\n", secondsGpuWait, since(tUtil));
  rep.utilization = double(usedTexels) / (double(atlas.width) * double(atlas.height) * double(atlas.pages));
  {
    double a3Sum = 0, auvSum = 0, l2 = 0;
    std::vector<double> s1s(nt, 0), s2s(nt, 0), a3s(nt, 0);
    const glm::dvec2 texel(atlas.width, atlas.height);
    for (size_t t = 0; t < nt; ++t) {
      const glm::uvec3 f = mesh.triangles[t];
      const glm::dvec2 q0 = glm::dvec2(allUV[3 * t]) * texel, q1 = glm::dvec2(allUV[3 * t + 1]) * texel,
                       q2 = glm::dvec2(allUV[3 * t + 2]) * texel;
      double s1, s2, det;
      atlas::triangleSingularValues(glm::dvec3(mesh.positions[f.x]), glm::dvec3(mesh.positions[f.y]),
                                    glm::dvec3(mesh.positions[f.z]), q0, q1, q2, s1, s2, det);
      if (det == 0) continue;
      a3s[t] = triangleArea(mesh, uint32_t(t));
      s1s[t] = s1, s2s[t] = s2;
      a3Sum += a3s[t];
      auvSum += std::abs(det) * a3s[t];
    }
    const double k2 = auvSum > 0 ? a3Sum / auvSum : 1.0, k = std::sqrt(k2);
    double linf = 0;
    for (size_t t = 0; t < nt; ++t) {
      if (a3s[t] == 0) continue;
      l2 += a3s[t] * 0.5 * (s1s[t] * s1s[t] + s2s[t] * s2s[t]) * k2;
      if (a3s[t] >= 1e-6 * a3Sum) linf = std::max(linf, s1s[t] * k);
    }
    rep.l2Stretch = a3Sum > 0 ? std::sqrt(l2 / a3Sum) : 1.0;
    rep.linfStretch = a3Sum > 0 ? linf : 1.0;
  }
  rep.secondsTotal = since(tStart);
  report(progress, "atlas: pack", 1.0);
  return atlas;
}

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

std::vector<std::vector<glm::vec2>> inputLightmapUVs(const Scene& scene, const PreparedMesh& mesh, const Atlas& atlas) {
  std::vector<std::vector<glm::vec2>> out(scene.objects.size());
  // Corner k of prepared triangle t that sits at input position p (prepared corners keep the
  // input order, but welding may move a point, so match by nearest position).
  auto matchCorners = [&](uint32_t t, const Object& obj, const glm::uvec3& in, glm::vec2* uv) {
    const glm::uvec3 f = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 p = obj.positions[in[k]];
      int best = k;
      float bd = glm::distance(p, mesh.positions[f[k]]);
      for (int j = 0; j < 3; ++j) {
        const float d = glm::distance(p, mesh.positions[f[j]]);
        if (d < bd) bd = d, best = j;
      }
      uv[k] = atlas.cornerUV[3 * t + best];
    }
  };
  const glm::vec2 texel(float(std::max(atlas.width, 1u)), float(std::max(atlas.height, 1u)));
  // Prepared vertices sorted by position, and one corner of each, for removed triangles.
  std::vector<uint32_t> byPos(mesh.positions.size());
  std::iota(byPos.begin(), byPos.end(), 0u);
  auto less = [](const glm::vec3& a, const glm::vec3& b) {
    return a.x < b.x || (a.x == b.x && (a.y < b.y || (a.y == b.y && a.z < b.z)));
  };
  std::sort(byPos.begin(), byPos.end(), [&](uint32_t a, uint32_t b) {
    return less(mesh.positions[a], mesh.positions[b]) || (mesh.positions[a] == mesh.positions[b] && a < b);
  });
  std::vector<uint32_t> vertexCorner(mesh.positions.size(), ~0u);
  for (size_t t = mesh.triangles.size(); t-- > 0;)
    for (int k = 0; k < 3; ++k) vertexCorner[mesh.triangles[t][k]] = uint32_t(3 * t + k);
  auto pointAt = [&](const glm::vec3& p) {
    auto it = std::lower_bound(byPos.begin(), byPos.end(), p,
                               [&](uint32_t v, const glm::vec3& q) { return less(mesh.positions[v], q); });
    for (; it != byPos.end() && mesh.positions[*it] == p; ++it)
      if (vertexCorner[*it] != ~0u && vertexCorner[*it] < atlas.cornerUV.size()) return atlas.cornerUV[vertexCorner[*it]];
    return glm::vec2(0.0f);
  };
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const Object& obj = scene.objects[o];
    std::vector<glm::vec2>& uv = out[o];
    uv.assign(obj.triangles.size() * 3, glm::vec2(0.0f));
    for (size_t i = 0; i < obj.triangles.size(); ++i) {
      const int32_t code = o < mesh.sourceToPrepared.size() && i < mesh.sourceToPrepared[o].size()
                               ? mesh.sourceToPrepared[o][i]
                               : std::numeric_limits<int32_t>::min();
      if (code >= 0 && size_t(code) < mesh.triangles.size() && atlas.cornerUV.size() >= 3 * mesh.triangles.size()) {
        matchCorners(uint32_t(code), obj, obj.triangles[i], &uv[3 * i]);
        continue;
      }
      if (code < 0 && code != std::numeric_limits<int32_t>::min() && size_t(-1 - code) < mesh.removed.size()) {
        const size_t ri = size_t(-1 - code);
        const RemovedTriangle& r = mesh.removed[ri];
        if (ri < atlas.removedHasChart.size() && atlas.removedHasChart[ri] && 3 * ri + 2 < atlas.removedUV.size()) {
          for (int k = 0; k < 3; ++k) uv[3 * i + k] = atlas.removedUV[3 * ri + k];
          continue;
        }
        if (r.reason == RemovalReason::Duplicate && r.twin < mesh.triangles.size() &&
            atlas.cornerUV.size() >= 3 * mesh.triangles.size()) {
          matchCorners(r.twin, obj, obj.triangles[i], &uv[3 * i]);
          continue;
        }
      }
      // A removed zero-area triangle: one point (no area, so it covers no texel centre), on a
      // texel corner so that it touches no texel either, near a chart vertex at its position
      // when one matches exactly, else at the page origin.
      glm::vec2 point = pointAt(obj.positions[obj.triangles[i].x]);
      point = glm::round(point * texel) / texel;
      uv[3 * i] = uv[3 * i + 1] = uv[3 * i + 2] = point;
    }
  }
  return out;
}

std::string atlasReportJson(const Atlas& atlas) {
  const AtlasReport& r = atlas.report;
  std::string s = "{";
  auto num = [&](const char* k, double v, bool last = false) {
    char b[96];
    std::snprintf(b, sizeof b, "\"%s\": %.9g%s", k, std::isfinite(v) ? v : 0.0, last ? "" : ", ");
    s += b;
  };
  num("width", atlas.width);
  num("height", atlas.height);
  num("pages", atlas.pages);
  num("triangles", double(atlas.triangleChart.size()));
  num("initial_charts", double(r.initialCharts));
  num("charts", double(r.charts));
  s += "\"splits\": {";
  num("overlap", double(r.splitsOverlap));
  num("distortion", double(r.splitsDistortion));
  num("fill", double(r.splitsFill));
  num("closed", double(r.splitsClosed));
  num("size", double(r.splitsSize), true);
  s += "}, ";
  num("utilization", r.utilization);
  num("overlap_texels", double(r.overlapTexels));
  num("l2_stretch", r.l2Stretch);
  num("linf_stretch", r.linfStretch);
  num("texels_per_unit", r.texelsPerUnit);
  s += "\"seconds\": {";
  num("charts", r.secondsCharts);
  num("parameterise", r.secondsParam);
  num("validate", r.secondsValidate);
  num("pack", r.secondsPack);
  num("total", r.secondsTotal, true);
  s += "}, ";
  num("removed_charts", double(r.removedCharts));
  num("validation_submits", double(r.validationSubmits), true);
  s += "}";
  return s;
}

std::vector<std::vector<uint8_t>> atlasDebugImages(const PreparedMesh& mesh, const Atlas& atlas) {
  const uint32_t W = atlas.width, H = atlas.height;
  std::vector<std::vector<uint8_t>> pages(atlas.pages);
  for (auto& p : pages) {
    p.assign(size_t(W) * H * 4, 0);
    for (size_t i = 0; i < size_t(W) * H; ++i) p[4 * i] = p[4 * i + 1] = p[4 * i + 2] = 24, p[4 * i + 3] = 255;
  }
  const size_t nt = std::min(mesh.triangles.size(), atlas.triangleChart.size());
  for (size_t t = 0; t < nt && 3 * t + 2 < atlas.cornerUV.size(); ++t) {
    const uint32_t page = atlas.trianglePage[t];
    if (page >= pages.size()) continue;
    std::vector<uint8_t>& img = pages[page];
    const uint32_t col = colourOf(atlas.triangleChart[t]);
    glm::dvec2 q[3];
    for (int k = 0; k < 3; ++k) q[k] = glm::dvec2(atlas.cornerUV[3 * t + k]) * glm::dvec2(W, H);
    double area = (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[1].y - q[0].y) * (q[2].x - q[0].x);
    if (area == 0) continue;
    const double sgn = area > 0 ? 1 : -1;
    const int x0 = std::max(0, int(std::floor(std::min({q[0].x, q[1].x, q[2].x}))));
    const int x1 = std::min(int(W) - 1, int(std::ceil(std::max({q[0].x, q[1].x, q[2].x}))));
    const int y0 = std::max(0, int(std::floor(std::min({q[0].y, q[1].y, q[2].y}))));
    const int y1 = std::min(int(H) - 1, int(std::ceil(std::max({q[0].y, q[1].y, q[2].y}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const glm::dvec2 c(x + 0.5, y + 0.5);
        bool inside = true;
        for (int k = 0; k < 3 && inside; ++k) {
          const glm::dvec2 a = q[k], b = q[(k + 1) % 3];
          inside = sgn * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)) >= 0;
        }
        if (!inside) continue;
        // Row 0 of the image is v = 1 (the top), as image viewers show it.
        uint8_t* px = &img[(size_t(H - 1 - y) * W + x) * 4];
        px[0] = col & 0xFF, px[1] = (col >> 8) & 0xFF, px[2] = (col >> 16) & 0xFF, px[3] = 255;
      }
  }
  return pages;
}

std::vector<std::string> writeAtlasDebugPngs(const std::string& path, const PreparedMesh& mesh, const Atlas& atlas) {
  const std::vector<std::vector<uint8_t>> pages = atlasDebugImages(mesh, atlas);
  std::vector<std::string> written;
  for (size_t p = 0; p < pages.size(); ++p) {
    std::string name = path;
    if (p > 0) {
      const size_t dot = path.find_last_of('.'), slash = path.find_last_of('/');
      const size_t at = dot != std::string::npos && (slash == std::string::npos || dot > slash) ? dot : path.size();
      name = path.substr(0, at) + "-" + std::to_string(p) + path.substr(at);
    }
    if (!stbi_write_png(name.c_str(), int(atlas.width), int(atlas.height), 4, pages[p].data(), int(atlas.width) * 4))
      throw Error(name + ": cannot write PNG");
    written.push_back(name);
  }
  return written;
}

}  // namespace radatlas
