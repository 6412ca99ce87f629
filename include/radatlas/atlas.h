// radatlas: texture atlas generation (paper section 2): charts from combinatorics, LSCM,
// GPU-rasterised validation, two-seed segmentation, packing with gutters.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/common.h"
#include "radatlas/gpu.h"
#include "radatlas/mesh.h"

namespace radatlas {

/// Where charts are rasterised for validation (AtlasOptions::validation). Both back ends apply the
/// same exact fill rule (texel centres, top-left rule, corners snapped to 1/256 texel) to the same
/// tiles at the same places, so they give the same atlas, byte for byte, on any device whose
/// subPixelPrecisionBits is 8 (lavapipe and the common GPUs).
enum class Validation : uint8_t {
  /// The GPU when buildAtlas is handed a gpu::Context (it exists: no start-up to pay); with a
  /// GpuSource, the CPU for meshes under kGpuValidationTriangles prepared triangles (the source is
  /// then never called, so no device starts), else the GPU. See atlasNeedsGpu().
  Auto,
  Gpu,  ///< counter raster on the GPU, many charts per submission
  Cpu,  ///< gpu::addTrianglesCpuWindow per chart tile, on AtlasOptions::threads threads
};

/// Validation::Auto with a GpuSource validates on the GPU from this many prepared triangles.
/// Measured (lavapipe, 2 cores): the CPU raster takes 8 ms for 13k-52k triangles and 0.13 s for
/// 1.05M, where the GPU's takes 0.26 s plus a device start of about 0.2 s (the Vulkan loader opens
/// every installed driver; lavapipe loads LLVM). Real GPUs start in 0.1-0.3 s, so the CPU raster is
/// the cheaper one up to about this size on a small machine.
constexpr size_t kGpuValidationTriangles = 2'000'000;

struct AtlasOptions {
  /// Fixed atlas size: all charts get one uniform texel density, the largest that fits.
  /// 0 = use texelsPerUnit instead.
  uint32_t width = 1024, height = 1024;
  /// Texels per scene unit (length) when width == 0; pages of at most maxResolution a side.
  float texelsPerUnit = 0.0f;
  uint32_t maxResolution = 4096;
  float padding = 2.0f;          // gutter in texels between conservatively touched texels of charts
  uint64_t seed = 1;             // segmentation seed: same seed, same atlas
  /// Cut initial charts along edges whose dihedral angle exceeds this (degrees, [0, 180]; a
  /// negative value means this default).
  float creaseAngleDegrees = 60.0f;
  /// Area distortion bound: area-weighted mean of max(s1 s2, 1/(s1 s2)) per chart (>= 1).
  float maxDistortion = 1.25f;
  /// Fill-ratio threshold: used texels / texels of the chart's minimal rectangle, in [0, 1).
  float minFill = 0.40f;
  /// Cut initial charts along material borders too (the baked radiosity jumps there with the
  /// albedo, so bilinear filtering must not blend across them).
  bool splitMaterials = true;
  /// Per-chart L2 stretch bound (area-normalised, >= 1; it measures angle distortion only):
  /// charts above it are split like charts over maxDistortion.
  float maxStretch = 1.01f;
  /// Threads for the parameterisation of charts (0: the machine's, at most 4) and for the
  /// packer's trial packings (0: at most 2). The atlas is the same for any value.
  unsigned threads = 0;
  /// Minimum chart footprint in texels: every chart (with a triangle of non-zero area) covers at
  /// least this many texel centres of its own, so it gets lightmap samples of its own. A chart
  /// short of it at the atlas density is moved by a sub-texel amount, and if that is not enough
  /// it is scaled up (its density then exceeds the atlas's; AtlasReport::grownCharts). 0: off.
  uint32_t minChartTexels = 1;
  /// Fixed-size mode: a chart whose longer side, at the validation density (the atlas density
  /// expected from filling 70% of the page), exceeds this share of the page's longer side while
  /// it is more than twice as long as wide is split (report: splits "size"). Long thin parts
  /// (blades, rails, pipes) otherwise fix the scale by their length and leave most of a square page
  /// empty (xatlas: maxChartSize). 0: off. Default 0.7 (measured, --res 1024: twisted blade
  /// 0.252 -> 0.744 utilization, 40 x 1 x 0.6 box 0.081 -> 0.814, I-beam rail 0.106 -> 0.781; no
  /// corpus mesh changes; 0.5 split charts of renault-scenic and bathroom3 and cost them 1.6 and
  /// 0.3 points).
  float longChartShare = 0.7f;
  /// Fixed-size mode (width x height): when at most 160 charts use under 0.70 of the page, split
  /// the longest charts in two and pack again, keeping the best utilization (at most 8 rounds; see
  /// docs/ATLAS.md, "Pack-driven splits"; issue 9: double-torus 0.581 -> 0.670 at 1024^2).
  bool packSplits = true;
  /// Fixed-size mode: the long charts split by longChartShare (and long tubes, first split along
  /// their length) are cut again across their length into pieces of one page row at a scan of
  /// trial densities, and the best packing is kept, the halving included (docs/ATLAS.md, "Row
  /// cuts"; issue 9 at 1024^2: long_pipe 0.641 -> 0.947, rail 0.781 -> 0.876, long_box 0.814 ->
  /// 0.931, twisted blade 0.744 -> 0.948; no corpus mesh has a long chart).
  bool rowCuts = true;
  /// Fixed-size mode, at most 1000 charts with at least 0.9 of their area in irregular ones: pack
  /// the final charts once more with charts that fill under 0.8 of their aligned box (irregular)
  /// also trying 45-degree turns, and keep that packing when its
  /// utilization is higher (AtlasReport::eighthTurns). Costs one more packing. Measured at the bench's pages
  /// (docs/ATLAS.md, "Eighth turns"): bear 0.7354 -> 0.7452, refined_elephant 0.7548 -> 0.7715.
  bool eighthTurns = true;
  /// Fixed-density mode (texelsPerUnit): when a long tube (over twice as long as half its girth)
  /// was split, split those tubes along their length instead, into half-tubes, pack again and keep
  /// the better utilization (AtlasReport::tubesAlong; docs/ATLAS.md, "Tube trial"). Costs one more
  /// segmentation of the tubes and one more packing, only when there is such a tube.
  bool tubeTrial = true;
  /// After the splits, merge adjacent charts of one initial chart whose union passes every check
  /// and whose minimal rectangle with the gutter is no larger than theirs together (a split through
  /// the middle of a chart that failed near one end leaves neighbours that pass together; see
  /// docs/ATLAS.md, "Merges"). The merged charts are packed first and the unmerged ones once more
  /// (a full search of their own), the better utilization kept (AtlasReport::chartMerges,
  /// unmergedKept). Costs that second packing and the merge trials (up to 2.4x the time of a
  /// mid-size CAD mesh).
  bool mergeCharts = true;
  /// Validation raster back end (see Validation; the atlas is the same with either).
  Validation validation = Validation::Auto;
};

struct AtlasChart {
  std::vector<uint32_t> triangles;   // prepared-mesh triangle ids
  uint32_t page = 0;
  glm::uvec2 origin{0}, size{0};     // placed rectangle in texels (incl. nothing of the gutter)
  uint32_t splits = 0;               // depth of segmentation that produced it
};

struct AtlasReport {
  size_t initialCharts = 0, charts = 0;
  size_t splitsOverlap = 0, splitsDistortion = 0, splitsFill = 0, splitsClosed = 0;
  size_t splitsSize = 0;             // fixed-density mode: chart larger than a page
  size_t splitsPack = 0;             // fixed-size mode: the longest charts split to pack better (packSplits)
  /// Merges of adjacent charts after the splits in the delivered atlas (AtlasOptions::mergeCharts);
  /// 0 when the unmerged charts packed better and were kept (then unmergedKept).
  size_t chartMerges = 0;
  bool unmergedKept = false;
  double utilization = 0;            // texels with a covered centre / (width*height*pages)
  /// Texels whose centre two triangles of the final atlas cover: sub-texel fold-overs of a chart's
  /// boundary that validation (at its own density, before packing) could not see. Usually 0.
  size_t overlapTexels = 0;
  double l2Stretch = 0, linfStretch = 0;
  double texelsPerUnit = 0;          // the uniform density chosen
  double secondsCharts = 0, secondsParam = 0, secondsValidate = 0, secondsPack = 0, secondsTotal = 0;
  size_t validationSubmits = 0;      // GPU submissions (0 when validated on the CPU)
  bool validatedOnGpu = false;       // which back end validated (AtlasOptions::validation)
  bool eighthTurns = false;          // the packing kept is the one with eighth turns (AtlasOptions::eighthTurns)
  bool tubesAlong = false;           // the long tubes kept are split along their length (AtlasOptions::tubeTrial)
  size_t removedCharts = 0;          // charts made of removed triangles (scene overload only)
  /// Minimum footprint (AtlasOptions::minChartTexels): charts moved by a sub-texel shift, charts
  /// scaled up, and charts (prepared and removed) that still cover fewer texel centres than asked
  /// (only charts whose triangles are all degenerate, or that would outgrow the page).
  size_t shiftedCharts = 0, grownCharts = 0, chartsUnderMinimum = 0;
  size_t chartsWithoutCentre = 0;    // charts that cover no texel centre at all
  /// Scene overload only: removed zero-area triangles (degenerate, no chart of their own) written
  /// on an edge of a chart they share it with (removedHasChart == 2; they join that chart); those
  /// with no edge on a kept triangle that got a minimum footprint of their own instead (a chart
  /// covering minChartTexels texel centres, removedHasChart == 1: an evaluator that joins triangles
  /// by shared edges sees them as charts of their own, even when they touch a chart at a vertex);
  /// and those written as a point (only with minChartTexels == 0: each is then a chart without a
  /// texel centre to such an evaluator).
  size_t zeroAreaOnEdges = 0, zeroAreaFootprints = 0, zeroAreaPoints = 0;
  /// Times the final atlas had a texel centre that two triangles of one chart cover, and those
  /// charts were split and everything packed again (the per-texel fold test; usually 0).
  size_t foldRepacks = 0;
  /// What page size and density were chosen, and why (one sentence; "page_choice" in the JSON).
  std::string pageChoice;
  /// What the atlas could not give that the options asked for, one sentence each naming the option
  /// to change (today: charts under AtlasOptions::minChartTexels when the page cannot hold every
  /// chart at that size). "warnings" in the JSON; the CLI prints them on stderr.
  std::vector<std::string> warnings;
};

/// The atlas: lightmap UVs for every prepared triangle, normalised to [0,1] of its page.
struct Atlas {
  uint32_t width = 0, height = 0, pages = 1;
  std::vector<glm::vec2> cornerUV;   // 3 per prepared triangle, in [0,1]
  std::vector<uint32_t> trianglePage; // per prepared triangle
  std::vector<uint32_t> triangleChart; // per prepared triangle
  std::vector<AtlasChart> charts;     // charts of prepared triangles only
  /// Scene overload only (else empty): 3 UVs per PreparedMesh::removed entry, and its page.
  /// Duplicates and zero-area triangles that are not degenerate at the evaluator's scale get
  /// their own charts (their own texels), so that a reversed duplicate is not a flipped copy
  /// of its twin and a thin sliver keeps a non-zero UV area; removedHasChart says which.
  /// The texels of these charts hold no radiosity of their own: a baker that wants them lit
  /// samples the twin (Duplicate) or leaves them to dilation. removedHasChart == 2: a degenerate
  /// zero-area triangle on an edge of a chart (it copies that edge's UVs, see zeroAreaOnEdges).
  std::vector<glm::vec2> removedUV;
  std::vector<uint32_t> removedPage;
  std::vector<uint8_t> removedHasChart;
  AtlasReport report;
};

/// Builds the atlas of a prepared mesh. Validation rasterises charts on `gpu` (many charts per
/// submission), or on the CPU with Validation::Cpu. Deterministic for given mesh, options and device. Throws Error on absurd options
/// or when the charts cannot fit (e.g. padding larger than the atlas). Cost: segmentation O(n log n)
/// in triangles, one sparse complex LSCM solve per chart, a few GPU validation submissions per
/// round, and the packer's scale search (a handful of trial packings of every chart's footprint);
/// docs/ATLAS.md and BENCHMARKS.md give figures (about 1-3 s per 100k triangles on 2 cores).
Atlas buildAtlas(gpu::Context& gpu, const PreparedMesh& mesh, const AtlasOptions& options = {},
                 const Progress& progress = {});

/// Same, and the removed triangles of `scene` (the scene `mesh` was prepared from) that need
/// texels of their own get charts too (see Atlas::removedUV): duplicates (grouped into charts by
/// shared edges, in their own orientation) and zero-area triangles whose area is at least
/// 1e-13 D^2 (D = PreparedMesh::boundsDiagonal), one chart each. This is what `radatlas atlas`
/// uses: an evaluator then sees no flipped, overlapping or UV-degenerate triangle. Cost: as above,
/// plus O(removed triangles).
Atlas buildAtlas(gpu::Context& gpu, const Scene& scene, const PreparedMesh& mesh, const AtlasOptions& options = {},
                 const Progress& progress = {});

/// Where buildAtlas gets its GPU context: called at most once (never when validation runs on the
/// CPU, see atlasNeedsGpu), on a thread of buildAtlas's own, and must return a context that
/// outlives the call. buildAtlas starts it at once and meanwhile makes and
/// parameterises the first charts on the CPU, so a caller that creates the context inside it (or
/// waits there for a context being created on another thread) overlaps the driver start-up
/// with that work. An exception it throws is rethrown by buildAtlas.
using GpuSource = std::function<gpu::Context&()>;

/// Whether buildAtlas with a GpuSource will call it for `mesh` under `options`: a caller that
/// starts the device ahead (to overlap its start-up with import) starts it only when this is true.
/// Cost: O(1).
bool atlasNeedsGpu(const AtlasOptions& options, const PreparedMesh& mesh);

/// Same as the Scene overload above, with the context from `gpu` (see GpuSource), called only
/// when atlasNeedsGpu(options, mesh).
Atlas buildAtlas(const GpuSource& gpu, const Scene& scene, const PreparedMesh& mesh, const AtlasOptions& options = {},
                 const Progress& progress = {});

/// Lightmap UVs for every *input* triangle of the scene (object by object, 3 per triangle), so
/// that no input triangle is missing from an export: kept triangles take their atlas UVs;
/// removed zero-area triangles take a point of a chart they touch; duplicates their twin's UVs.
/// Precondition: `mesh` was prepared from `scene` and `atlas` built from `mesh`. Cost: O(triangles).
std::vector<std::vector<glm::vec2>> inputLightmapUVs(const Scene& scene, const PreparedMesh& mesh,
                                                     const Atlas& atlas);

/// The atlas page of every *input* triangle, result[object][t]: the page of the chart whose UVs
/// inputLightmapUVs gives it (a kept triangle's own, a duplicate's twin's, a removed zero-area
/// triangle's chart point's; 0 when it takes none). What an export's lightmapPages needs.
/// Preconditions and cost: as inputLightmapUVs.
std::vector<std::vector<uint32_t>> inputLightmapPages(const Scene& scene, const PreparedMesh& mesh,
                                                      const Atlas& atlas);

/// Report as JSON text (what `radatlas atlas --report` writes). Cost: O(charts).
std::string atlasReportJson(const Atlas& atlas);

/// Debug picture: charts in distinct colours, one RGBA8 image per page (width*height*4 bytes).
/// Cost: O(pages * width * height + triangles' texel footprints), on the CPU.
std::vector<std::vector<uint8_t>> atlasDebugImages(const PreparedMesh& mesh, const Atlas& atlas);

/// Writes atlasDebugImages as PNG: page 0 to `path`, page p > 0 to path with "-p" inserted
/// before the extension ("atlas.png" -> "atlas-1.png"). Returns the paths written. Throws Error.
std::vector<std::string> writeAtlasDebugPngs(const std::string& path, const PreparedMesh& mesh, const Atlas& atlas);

}  // namespace radatlas
