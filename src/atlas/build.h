// The steps of buildAtlas (src/atlas/atlas.cpp runs them in this order):
//   attach   (attach.cpp)   removed zero-area triangles along a prepared edge (they copy its UVs);
//   augment  (augment.cpp)  removed triangles that need texels become extra triangles;
//   segment  (segment.cpp)  initial charts, then rounds of parameterise + CPU checks + GPU
//                           validation (validate), splitting what fails, until all charts pass;
//   pack     (place.cpp)    the accepted charts are packed into pages;
//   place    (place.cpp)    the placements become UVs of prepared and removed triangles;
//   measure  (measure.cpp)  utilization, overlap texels and stretch of the result.
// Data flows one way through these structs; nothing here is public API.
#pragma once
#include <algorithm>
#include <cstdint>
#include <exception>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <glm/glm.hpp>

#include "atlas/chart.h"
#include "core/timer.h"
#include "atlas/pack.h"
#include "gpu/raster_count.h"
#include "radatlas/atlas.h"

namespace radatlas::atlas {

/// AtlasOptions with every default resolved (the values the steps use).
struct Settings {
  bool fixed = true;              // width x height page (else texelsPerUnit and maxResolution)
  float crease = kDefaultCreaseAngle;
  double maxDistortion = kDefaultMaxDistortion, minFill = kDefaultMinFill, maxStretch = kDefaultMaxStretch;
  double stretchShare = kStretchShare;
  unsigned threads = 1;           // parameterisation threads
  bool gpuValidation = true;      // validation raster on the GPU (else the exact CPU raster)
};
/// `contextGiven`: buildAtlas was handed a gpu::Context (Validation::Auto then validates there);
/// else a GpuSource, and Auto decides by the mesh's size (kGpuValidationTriangles).
Settings resolve(const AtlasOptions& options, bool contextGiven, size_t triangles);

/// The prepared mesh plus, as triangles nt.., the removed triangles that get charts of their
/// own: duplicates over their twin's vertices in their own corner order, and non-degenerate
/// zero-area triangles over three new vertices. Only the fields the atlas reads are filled.
struct Augmented {
  PreparedMesh mesh;
  std::vector<uint32_t> removedOf;   // per extra triangle: index in PreparedMesh::removed
  /// Degenerate zero-area triangles (area under 1e-13 D^2) with no edge on a kept triangle, when
  /// `footprints` was asked: indices in PreparedMesh::removed. They are not in `mesh` (nothing to
  /// parameterise); footprintChart() gives each a chart of its own after segment().
  std::vector<uint32_t> footprints;
};
/// Fills `out` and returns true when some removed triangle of `scene` needs a parameterised chart
/// (out.mesh is then the augmented mesh; out.footprints is filled either way).
/// `onEdge[r]` (empty, or one flag per PreparedMesh::removed entry): removed[r] is attachable
/// (attachableZeroArea); such a triangle that is degenerate at the evaluator's scale gets no chart.
/// `footprints`: the other degenerate zero-area triangles go to out.footprints (else they get a
/// point in inputLightmapUVs).
bool augment(const Scene& scene, const PreparedMesh& pm, const std::vector<uint8_t>& onEdge, bool footprints,
             Augmented& out);


/// The input corners of a removed triangle (PreparedMesh::removed entry), or false when its
/// object, triangle or vertex indices are out of range. Cost: O(1).
bool removedCorners(const Scene& scene, const RemovedTriangle& rt, glm::vec3 (&p)[3]);

/// The corner of prepared triangle t that holds corner k of its input triangle: prepareMesh keeps
/// the input order and turns a triangle over by swapping corners 1 and 2 (PreparedMesh::turnedOver).
/// Not by nearest position: a welded point can move farther than the distance to another corner
/// (a chain of close points welds to its first one), and two input corners then took the UV of
/// one prepared corner (a zero-area UV triangle and a chart torn at that vertex). Cost: O(1).
int preparedCorner(const PreparedMesh& pm, uint32_t t, int k);

/// A removed duplicate's corners on its twin (PreparedMesh::triangles[rt.twin]): corner[k] is the
/// twin's prepared corner that input corner k of `rt` duplicates. The three are distinct: the
/// permutation of the twin's input corners nearest to rt's (least sum of squared distances; exact
/// duplicates match at distance 0), mapped by preparedCorner. False when rt is no duplicate or an
/// index is out of range. Cost: O(1).
bool duplicateCorners(const Scene& scene, const PreparedMesh& pm, const RemovedTriangle& rt, int (&corner)[3]);

/// A removed zero-area triangle with an edge that is also an edge of a prepared triangle (same
/// end points, exactly): each of its corners copies the UV of prepared corner `corner[k]`
/// (3 t + k), the third corner that of the nearer end, so that its UVs are a segment of that
/// chart edge.
struct EdgeAttachment {
  uint32_t removed = 0;    // index in PreparedMesh::removed
  uint32_t corner[3] = {0, 0, 0};
};
/// The attachable removed zero-area triangles of `pm` (input positions from `scene`), in removed
/// order. Cost: O(triangles log triangles) when there is a removed zero-area triangle, else O(removed).
std::vector<EdgeAttachment> attachableZeroArea(const Scene& scene, const PreparedMesh& pm);
/// After place(): removedUV / removedPage of each attachment that got no chart of its own, with
/// removedHasChart = 2, and the report's zeroAreaOnEdges / zeroAreaPoints counts.
void attachZeroArea(const std::vector<EdgeAttachment>& attached, const PreparedMesh& pm, Atlas& atlas);

/// The GPU context and validation raster, set up on a thread of their own (driver loading and
/// shader compiling take tens of milliseconds on lavapipe) while the CPU makes the first charts.
class GpuSetup {
 public:
  /// Starts the set-up thread when `start`; else context() and raster() are errors.
  GpuSetup(const GpuSource& source, bool start);
  ~GpuSetup();
  GpuSetup(const GpuSetup&) = delete;
  GpuSetup& operator=(const GpuSetup&) = delete;
  /// Waits for the set-up; rethrows its exception. Later calls return at once.
  void wait();
  gpu::Context& context() { return wait(), check(), *ctx_; }
  gpu::CounterRaster& raster() { return wait(), check(), *raster_; }
  double secondsWaited() const { return waited_; }

 private:
  std::thread thread_;
  gpu::Context* ctx_ = nullptr;
  std::optional<gpu::CounterRaster> raster_;
  std::exception_ptr error_;
  bool started_ = true;
  double waited_ = 0;
  void check() const {
    if (!started_) throw Error("atlas: internal: GPU validation asked of an atlas validated on the CPU");
  }
};

/// A chart that passed validation, in chart units, aligned to its minimal rectangle.
struct Accepted {
  std::vector<uint32_t> triangles;
  std::vector<glm::uvec3> tri;     // local vertex indices
  std::vector<glm::dvec2> uv;      // per local vertex
  uint32_t depth = 0;
  /// 3D area and L2 excess (sum of area x (s1^2 + s2^2) / 2, less the area) of the chart's map, as
  /// the distortion check measured it; 0 for one-triangle charts, which it does not measure.
  double area3 = 0, l2Excess = 0;
};

/// Deterministic chart order: by smallest triangle.
inline void sortCharts(std::vector<Accepted>& acc) {
  std::sort(acc.begin(), acc.end(), [](const Accepted& a, const Accepted& b) { return a.triangles.front() < b.triangles.front(); });
}

/// Drops the charts flagged in `moved` (already moved out), keeping the order of the rest.
inline void removeMoved(std::vector<Accepted>& acc, const std::vector<uint8_t>& moved) {
  size_t k = 0;
  for (size_t c = 0; c < acc.size(); ++c)
    if (!moved[c]) {
      if (k != c) acc[k] = std::move(acc[c]);  // never a self-move: it would empty the chart
      ++k;
    }
  acc.resize(k);
}

/// The chart of a degenerate zero-area triangle with no kept edge (Augmented::footprints), as
/// triangle `t` of the measured mesh: a right isosceles UV triangle with legs of one texel at the
/// validation density `density` (texels per unit). It has no 3D area to parameterise; the
/// packer's minimum footprint (PackOptions::minChartTexels) then shifts or grows it until it covers
/// a texel centre of its own, so an evaluator that joins triangles by shared edges and UVs (a
/// vertex is not enough) sees a chart with a lightmap sample rather than one without any.
Accepted footprintChart(uint32_t t, double density);

/// What segment() needs besides the mesh.
struct SegmentInput {
  const PreparedMesh* mesh = nullptr;   // augmented when there are extra triangles
  double totalArea = 0;                 // 3D area of every triangle of *mesh
  double density = 1;                   // validation density, texels per unit
  double maxChartTexels = 1e300;        // longest side a chart may have at `density` ("size")
  double longChartTexels = 1e300;       // ... when it is over kLongChartAspect times as long as wide
  /// Row cuts: a long chart (the rule above) longer than kRowCutSlack times this (chart units) is
  /// cut across its longer axis into pieces of this length (cutAcross) instead of halved; 0: off.
  double cutLength = 0;
  /// When set, the long charts (and long tubes, see longAnnulus in segment.cpp) that segment()
  /// split, as they were before any split of theirs (the row-cut trials in atlas.cpp cut them
  /// again for each length they try).
  std::vector<std::vector<uint32_t>>* longCharts = nullptr;
  size_t* cuts = nullptr;               // when set, counts the charts cut into row-length pieces
  /// Fixed-density mode: a tube is long (longAnnulus) when it is over kLongChartAspect times as
  /// long as half its girth, whatever its length in texels (there is no page side to compare with).
  bool fixedDensity = false;
  /// A long tube is split along its length into two half-tubes (splitAnnulus) rather than by the
  /// two-seed split (across, into shorter tubes and rings): the fixed-density tube trial.
  bool tubesAlong = false;
  uint64_t seed = 1;
  bool splitMaterials = true;
  double padding = 2;                   // texels between charts (AtlasOptions::padding): mergeCharts' gutter
};

/// Initial charts, then rounds of parameterisation, CPU checks and one GPU validation each, with
/// failing charts split (docs/ATLAS.md, pipeline steps 1-4), until every chart passes or is one
/// triangle. Returns the accepted charts ordered by their smallest triangle. Fills the report's
/// chart counts, split counts, validation submits and the charts / parameterise / validate seconds.
std::vector<Accepted> segment(const SegmentInput& in, const Settings& settings, GpuSetup& gpu,
                              AtlasReport& report, const Progress& progress, Clock::time_point start);

/// The merge step (AtlasOptions::mergeCharts): adjacent charts of `charts` (the result of
/// segment()) that lie in one initial chart, and in no chart of SegmentInput::longCharts, are merged
/// where their union passes every check of segment() (parameterised, CPU checks, validation) and its
/// minimal rectangle grown by the gutter (padding + 1 texels at the validation density) has no more
/// area than the two parts' together. In rounds (at most 6), each chart in at most one trial per
/// round, pairs by decreasing shared border over the shorter perimeter; a failed pair is not tried
/// again, nor one whose union must exceed Settings::stretchShare (the lower excess per area of its
/// parts times its area). Returns the charts ordered by smallest triangle; `merges` counts the merges made. Cost per
/// round: one parameterisation and validation of the charts in trials (at most every triangle).
std::vector<Accepted> mergeCharts(std::vector<Accepted> charts, const SegmentInput& in, const Settings& st, GpuSetup& gpu,
                                  AtlasReport& rep, size_t& merges);

/// Splits each chart of `folded` once ("overlap") and runs the rounds on the halves: for charts
/// that the final atlas shows covering a texel centre twice (a fold the CPU and GPU checks missed).
/// One-triangle charts come back as they are. The result is not sorted.
/// forPacking: the charts are split to pack better (counted as "pack" splits), not for a fold.
/// The rounds of segment() on given charts (the long charts of SegmentInput::longCharts, cut
/// for another row length): every piece validated like any chart. The result is not sorted.
std::vector<Accepted> segmentCharts(std::vector<std::vector<uint32_t>> charts, const SegmentInput& in,
                                    const Settings& st, GpuSetup& gpu, AtlasReport& rep, const Progress& progress);

std::vector<Accepted> resegment(std::vector<Accepted> folded, const SegmentInput& in, const Settings& st, GpuSetup& gpu,
                                AtlasReport& rep, const Progress& progress, bool forPacking = false);

/// Charts (indices into the placed ones) with a texel centre that two of their triangles cover.
std::vector<size_t> foldedCharts(const std::vector<std::vector<glm::vec2>>& chartCorners);

/// Packs the accepted charts (fixed page or fixed density, see AtlasOptions). `density` is the
/// scale of an empty atlas.
struct Packed {
  std::vector<PackChart> charts;   // per accepted chart: 3 UVs per triangle, chart units
  PackResult result;
};
/// `eighthTurns`, `scaleHint`, `scaleFloor`: PackOptions' (fixed-size mode's later packings, see
/// buildAtlasCore); with a floor, result.belowFloor may say that nothing was packed.
Packed pack(const std::vector<Accepted>& accepted, const AtlasOptions& options, double density,
            bool eighthTurns = false, double scaleHint = 0, double scaleFloor = 0);

/// One sentence for AtlasReport::pageChoice: the page size and density chosen, and why.
std::string pageChoice(const PackResult& packed, const AtlasOptions& options);

/// Turns the placements into UVs: atlas.cornerUV / trianglePage / triangleChart / charts for
/// prepared triangles, removedUV / removedPage / removedHasChart for extra ones (with the sliver
/// lift), and allUV (3 per triangle of the augmented mesh, normalised). Returns the texel-space
/// corners and the page of each chart, for measure().
struct Placed {
  std::vector<std::vector<glm::vec2>> chartCorners;  // texel-space corners per packed chart
  std::vector<uint32_t> chartPage;                   // page per packed chart (< atlas.pages)
};
Placed place(std::vector<Accepted>& accepted, const Packed& packed, size_t ntPrepared,
             const std::vector<uint32_t>& removedOf, Atlas& atlas, std::vector<glm::vec2>& allUV);

/// Utilization and overlap texels (exact CPU centre counts per page, of the charts placed on it)
/// and the L2 / Linf stretch of the final UVs, into atlas.report.
/// Also counts, from the texel-space corners of each chart, the charts without a texel centre
/// and those under `minTexels` centres.
void measure(const PreparedMesh& mesh, const std::vector<glm::vec2>& allUV, const Placed& placed, uint32_t minTexels,
             Atlas& atlas);

double triangleArea(const PreparedMesh& m, uint32_t t);

}  // namespace radatlas::atlas
