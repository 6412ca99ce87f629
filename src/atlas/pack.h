// Chart packing: places parameterised charts in atlas pages so that the texels each chart
// touches conservatively are at least `padding` empty texels away from any other chart's
// (bilinear filtering and the dilation gutter never mix two charts).
//
// How: every chart is rasterised conservatively (a texel counts when the closed triangle meets
// the texel square grown by 1/256 texel, so float rounding of the final UVs cannot add a touch
// the packer did not see) into a bitmap at an integer texel offset, dilated by the padding
// (Chebyshev), and placed at its first fit in scanline order ("bottom-left": lowest top edge,
// then leftmost) against the page's occupancy bitmap, trying quarter turns (half turns too when
// the footprint is not nearly symmetric); later small charts therefore fill holes and empty
// corners of concave charts. The first fit is exact (the same as trying every position, see
// PackOptions::exhaustiveSearch); it is found fast with band-level row filters (bands of
// 1..16 rows: longest free run per band row vs the chart's longest run common to its rows),
// candidates from each band row's free runs (listed once per placement that touches the row),
// skips past occupied runs, 64-texel words, and a resume point for repeated small footprints.
// Charts go in order of decreasing box perimeter (a second order, by area, is tried when a scale
// fails inside the search bracket).
//
// Measured (Release, one core of the shared 2-core machine, CPU time of packFixed; bench-pack):
// 100 / 1000 synthetic charts at 1024: 50 / 147 ms, utilisation 0.84 / 0.75; at 2048: 115 /
// 318 ms, 0.85 / 0.82 (bench-pack --threads 1 --repeat 3, load 1.6; 49 / 188 and 123 / 463 ms
// before the free-run lists, same run). Charts of our own atlas stage repacked (bench-pack --from-obj): renault-
// scenic 320 charts at 1024 in 0.19 s (0.78), elephant-with-holes 177 in 0.25 s (0.61), fandisk
// 16 in 0.09 s (0.71). Axis-projected charts (bench-pack --from-mesh): poolTable 1803 charts at
// 2048 in 0.77 s (0.85), bathroom3 553 at 1024 in 0.12 s (0.82), bunny 318 at 2048 in 0.24 s
// (0.71). atlas_metrics: 0 texel conflicts, 0 bleed texels, min chart distance 3 on all of them.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace radatlas::atlas {

/// One chart to pack: its UV triangles (3 corners each) in chart-local units, where one unit is
/// one scene-length unit at texel density 1 (LSCM output rescaled to the chart's 3D area).
/// Any rotation to a minimal rectangle may already have been applied; the packer may rotate by
/// multiples of 90 degrees (of 45 with PackOptions::eighthTurns) and mirror nothing. Degenerate (zero-area) triangles are allowed:
/// they are packed by the texels they touch like any other.
struct PackChart {
  std::vector<glm::vec2> uv;
};

struct PackOptions {
  uint32_t width = 1024, height = 1024;  // page size in texels (fixed mode), or max page size
  float padding = 2.0f;                  // empty texels between charts' touched texels
                                         // (a fraction rounds up: 2.5 -> 3 empty texels)
  bool rotate90 = true;                  // allow quarter turns
  /// Rotate each chart (by Placement::angle) to the minimal-area rectangle of its convex hull
  /// before packing. Cheap (convex hull + rotating calipers). Turn off when the caller has
  /// already aligned the charts and wants angle == 0 in every placement.
  bool alignToMinimalRectangle = true;
  /// Testing aid: find each chart's first fit by trying every position in scanline order, without
  /// the accelerations. Gives the same placements, hundreds of times slower.
  bool exhaustiveSearch = false;
  /// packFixed: threads for its trial packings (0: up to 2, as the machine has). The result is
  /// the same for any value.
  unsigned threads = 0;
  /// Minimum footprint: every chart with a triangle of non-zero area covers at least this many
  /// texel centres (with a 1/1024-texel margin) in its placement. A chart short of it at the
  /// packing scale is first shifted by a sub-texel amount (its widest triangle's incentre onto a
  /// texel centre), then grown about its origin (Placement::grow) until it does, or for a
  /// sliver, scaled across its thin axis (Placement::thicken). 0: off.
  uint32_t minChartTexels = 0;
  /// Also try each chart turned by 45 degrees (then by its quarter turns, and half turns when
  /// asymmetric) when its area fills under 0.8 of its aligned box and the turned footprint still
  /// covers minChartTexels texel centres: irregular (organic) charts interlock better in more
  /// orientations. Placement::angle then includes the 45 degrees. Doubles the search for such charts.
  bool eighthTurns = false;
  /// packFixed: a scale expected to be near the result (e.g. that of a packing of nearly the same
  /// charts), tried first, with 1% above it, instead of the estimate from the charts' area: saves
  /// the search a round or two. 0: none. The result may differ (success is not monotone in the
  /// scale) but is deterministic for a given hint.
  double scaleHint = 0;
  /// packFixed: the caller has no use for a packing below this scale (e.g. it already holds one
  /// at least as good). Trials under it are raised to it; when the floor itself fails (with both
  /// chart orders for at most 192 charts), or no scale at or above it can fit (a chart's box, or
  /// the charts' area, exceeds the page), the search stops and returns PackResult::belowFloor.
  /// The result above the floor may differ from an unfloored search's (success is not monotone
  /// in the scale) but is deterministic. 0: none.
  double scaleFloor = 0;
};

/// Where a chart went: texel position
///   p = R(rotation*90deg) * R(angle) * (scale * uv) + offset, on `page`
/// (R(a) = counter-clockwise rotation by a). Use placeChart() to apply it: it evaluates exactly
/// the expression the packer rasterised (in double precision), so the texels the chart touches
/// are the ones the packer reserved. Write the resulting UVs (p / page size) with at least 9
/// significant digits (e.g. "%.9g"; not the shortest form that only round-trips as a float: read
/// as a double, a UV on a texel corner must stay within about 1e-6 texel of it); the packer's
/// 1/256-texel safety margin absorbs the rest.
struct Placement {
  uint32_t page = 0;
  uint8_t rotation = 0;                  // quarter turns counter-clockwise
  glm::vec2 offset{0.0f};
  float angle = 0.0f;                    // radians, applied first (minimal-rectangle alignment)
  /// Minimum footprint (PackOptions::minChartTexels), applied before the quarter turn:
  ///   p = R(rotation*90deg) * (T * R(angle) * (scale * grow * uv) + shift) + offset,
  /// T = diag(thicken.x, thicken.y).
  float grow = 1.0f;                     // >= 1; 1 for every chart that meets the minimum at `scale`
  glm::vec2 shift{0.0f};                 // sub-texel, |shift| < 1 texel
  /// A sliver that uniform growth cannot bring to the minimum before it is half a page long is
  /// scaled along its box's shorter axis only (>= 1 on that axis, 1 on the other, never past the
  /// longer side; an affine map keeps it free of flips and overlaps). Else (1, 1).
  glm::vec2 thicken{1.0f};
};

struct PackResult {
  float scale = 0.0f;                    // texels per chart unit (uniform for every chart)
  uint32_t width = 0, height = 0, pages = 0;
  std::vector<Placement> placements;     // one per input chart, same order
  uint32_t trials = 0;                   // packing attempts made (scale search / page sizes)
  /// packFixed with PackOptions::scaleFloor: nothing packed at or above the floor; scale is 0 and
  /// the placements are not set.
  bool belowFloor = false;
};

/// Fixed-size mode: the largest uniform scale at which every chart fits in ONE width x height page,
/// and the placements at that scale. Throws radatlas::Error when even a vanishing scale cannot fit
/// (e.g. more charts than texels with the padding), or on bad options (zero size, size over 32768,
/// negative or non-finite padding) or non-finite UVs. Deterministic.
/// Result: pages == 1, width/height == options'. The scale is found by a guided search in rounds
/// of two trial packings run on two threads (typically 3-4 rounds; the scales of a round depend
/// only on earlier rounds, so the result is the same on one thread); it is maximal to within 1.2%
/// (0.5% for at most 192 charts) for the packer's placement rule (success is not strictly
/// monotone in the scale, so a slightly larger scale may exist). Sets of at most 192 charts, where one big chart decides and success
/// is least monotone, also give failures a second opinion (a second chart order) and probe a few
/// scales inside and above the bracket with both orders.
/// Cost: each trial rasterises every chart (O(triangles + footprint texels)) and runs a first-fit
/// search per chart and orientation; see the measured figures at the top of this file. Memory:
/// about 5 page bitmaps (3 MB at 2048^2) plus the chart footprints.
PackResult packFixed(const std::vector<PackChart>& charts, const PackOptions& options);

/// Fixed-density mode: packs at the given scale into as many pages of at most width x height as
/// needed. When everything fits in one page, that page is shrunk to its used size (and first
/// packed into a near-square page of about the needed area, so the result is compact); with
/// several pages every page is width x height. Throws radatlas::Error when one chart alone does
/// not fit a page at this scale (the caller must split it or lower the density), or on bad options.
/// Deterministic.
PackResult packScaled(const std::vector<PackChart>& charts, float scale, const PackOptions& options);

/// Applies a placement: texel-space corners of a chart (3 per triangle) for the given scale.
std::vector<glm::vec2> placeChart(const PackChart& chart, float scale, const Placement& placement);

/// The angle (radians, in (-pi/2, pi/2]) that rotates the chart's convex hull to its minimal-area
/// bounding rectangle (rotating calipers). 0 for charts with fewer than 3 distinct hull points.
float minimalRectangleAngle(const PackChart& chart);

}  // namespace radatlas::atlas
