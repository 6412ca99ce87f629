// Internal pieces of the atlas stage (paper section 2): initial charts, chart meshes, the
// two-seed split, LSCM, per-chart measures and the GPU validation of many charts at once.
// Everything here is deterministic: no unordered containers leak their order into results.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/mesh.h"

namespace radatlas::gpu {
class Context;
class CounterRaster;
}  // namespace radatlas::gpu

namespace radatlas::atlas {

// ------------------------------------------------------------------------------- defaults
// Chosen from the corpus measurements in docs/ATLAS.md; AtlasOptions shows the same values (a
// static_assert in atlas.cpp keeps them equal).
inline constexpr float kDefaultCreaseAngle = 60.0f;   // degrees
inline constexpr float kDefaultMaxDistortion = 1.25f; // area-weighted mean of max(s1 s2, 1/(s1 s2))
inline constexpr float kDefaultMinFill = 0.40f;       // used texels / minimal rectangle texels
inline constexpr float kDefaultMaxStretch = 1.01f;    // per-chart L2 stretch (angle distortion)
/// A chart whose L2 excess (L2^2 - 1) times its area exceeds this share of the mesh's area is
/// split: it would add more than kStretchShare to the mesh's L2^2.
inline constexpr double kStretchShare = 3e-6;
inline constexpr size_t kStretchShareMinTriangles = 32;
/// The fill test only judges charts whose minimal rectangle holds at least this many texels at
/// the validation density: below it, texel quantisation decides the ratio, not the shape.
inline constexpr double kFillMinRectTexels = 64.0;
/// AtlasOptions::longChartShare applies to charts more than this many times as long as wide.
inline constexpr double kLongChartAspect = 2.0;
/// Row cuts (SegmentInput::cutLength): a piece is cut again only when it is longer than this many
/// times the row length (a re-parameterised piece may come out a little longer than its cut).
inline constexpr double kRowCutSlack = 1.05;
/// Sliver rule of the conformal energy: a triangle of quality q = 4 sqrt(3) A / (l0^2+l1^2+l2^2)
/// (1 for equilateral, 0 for degenerate) below kSliverQuality has its energy weight scaled by
/// q / kSliverQuality (see docs/ATLAS.md).
inline constexpr double kSliverQuality = 1e-3;

// ------------------------------------------------------------------------------- charts
/// Initial charts: edge-connected components of the prepared mesh (through `neighbours`), cut
/// along edges whose dihedral angle exceeds creaseDegrees (>= 180: no cut) and, when
/// splitMaterials, along material borders. Each chart lists its triangles in increasing order;
/// charts are ordered by their smallest triangle. Cost: O(n).
std::vector<std::vector<uint32_t>> initialCharts(const PreparedMesh& mesh, float creaseDegrees, bool splitMaterials);

/// A chart as its own small indexed mesh (vertices = the prepared vertices it uses).
struct ChartMesh {
  std::vector<uint32_t> triangles;   // prepared triangle ids
  std::vector<uint32_t> vertices;    // prepared vertex id of each local vertex
  std::vector<glm::uvec3> tri;       // local vertex indices, per triangle
  std::vector<glm::dvec3> pos;       // per local vertex
  std::vector<glm::ivec3> adj;       // per triangle and edge (k, k+1): local triangle across, or -1
  std::vector<uint8_t> boundaryVertex;  // per local vertex: on a border edge of the chart
  size_t boundaryEdges = 0;
};

/// Builds the chart mesh of `triangles` (prepared ids). Adjacency inside the chart comes from
/// matching half-edges on prepared vertex ids, so it never links triangles the prepared mesh
/// split apart. Cost: O(t log t).
ChartMesh extractChart(const PreparedMesh& mesh, std::span<const uint32_t> triangles);

/// Deterministic 64-bit mixing (splitmix64 finaliser).
uint64_t mix64(uint64_t x);

/// The paper's two-seed split of a chart with >= 2 triangles: a vertex v picked by `seed`,
/// A = farthest from v, B = farthest from A (Dijkstra over edge lengths); two regions grown
/// greedily from A and B in order of distance, each edge-connected, until they meet. Returns
/// the two triangle sets (prepared ids, increasing), both non-empty. Where edges with a dihedral
/// angle of at least creaseDegrees (180: none) cut the chart into zones that put A and B apart,
/// the halves are unions of whole zones instead (each half holding at least a tenth of the area);
/// failing that, the same with planar facets as zones (edges over half a degree) when those
/// average two triangles or more. Cost: O(t log t).
std::pair<std::vector<uint32_t>, std::vector<uint32_t>> splitChart(const ChartMesh& chart, uint64_t seed,
                                                                   double creaseDegrees = 180.0);

/// Is the chart an annulus (a tube): edge-connected, Euler characteristic V - E + F = 0 and
/// exactly two boundary loops? Such a chart cannot be laid flat without a fold, and the
/// two-seed split cuts it across its loops (its seeds are far apart along the tube) into more
/// annuli. Cost: O(t).
bool isAnnulus(const ChartMesh& chart);

/// The split of an annulus along its length: seam S_A = the shortest edge path from one boundary
/// loop to the other, seam S_B = a loop-to-loop path as far from S_A as possible (the path through
/// the vertices at least tau from S_A, tau the largest that still joins the loops), and two
/// regions grown from the triangles on each seam in order of distance to it. Each half is a strip
/// round its seam from one loop to the other (a disk): a tube becomes two half-tubes, which a
/// developable tube lays out isometrically as rectangles. Falls back to splitChart when the seams
/// cannot be found. Returns the two triangle sets (prepared ids, increasing). Cost: O(t log t).
std::pair<std::vector<uint32_t>, std::vector<uint32_t>> splitAnnulus(const ChartMesh& chart, uint64_t seed);

/// The 3D size of an annulus: `length` = the shortest edge path from one boundary loop to the
/// other, `girth` = the mean length of the two loops. Cost: O(t log t).
void annulusSize(const ChartMesh& chart, double& length, double& girth);

/// Cuts a parameterised chart across its longer axis into pieces whose extent along that axis is
/// at most `pieceLength` (chart units), from the low end: full-length pieces, then what is left.
/// A triangle goes by its lowest corner along the axis, so the cuts follow mesh edges and a piece
/// reaches at most one triangle past its cut. `uv` must be aligned to the chart's minimal
/// rectangle (alignToRectangle), `size` that rectangle. Returns at least two pieces (prepared
/// ids, increasing) when the chart is longer than pieceLength and has two triangles or more, else
/// one. Cost: O(t log t).
std::vector<std::vector<uint32_t>> cutAcross(const ChartMesh& chart, std::span<const glm::dvec2> uv, glm::dvec2 size,
                                             double pieceLength);

// ------------------------------------------------------------------------------- parameterisation
struct ChartParam {
  std::vector<glm::dvec2> uv;    // per local vertex, chart units = scene length (area-preserving in total)
  bool planar = false;           // parameterised by projection
  bool solved = true;            // false when the solver failed (the chart is then split)
  /// LSCM charts: the map that minimises the chart's L2 stretch (its Dirichlet energy over its UV
  /// area) in the span of the LSCM map and a few inverse-iteration steps from it, normalised like
  /// `uv`; empty when it does not lower the energy ratio. The caller checks it for flips and folds
  /// and keeps `uv` when it has any.
  std::vector<glm::dvec2> relaxed;
};

/// Parameterises a chart with a boundary: by projection onto its plane when planar, else LSCM
/// (Levy et al. 2002) with two boundary vertices far apart pinned, solved by normal equations
/// and sparse LDL^T. The result is rescaled so that its UV area equals its 3D area and mirrored
/// when needed so that the majority (by 3D area) of triangles has positive UV area.
/// Precondition: chart.boundaryEdges > 0. Cost: about O(v^1.5) for a mesh-like chart.
ChartParam parameterizeChart(const ChartMesh& chart);

/// Distortion figures of a parameterised chart (UV area already equal to 3D area).
struct ChartMeasure {
  double area3 = 0, areaUV = 0;
  double areaDistortion = 1;      // area-weighted mean of max(s1 s2, 1/(s1 s2))
  double l2Sum = 0;               // sum of A3 (s1^2+s2^2)/2 (for the global L2 stretch)
  double linf = 1;                // max s1
  size_t flipped = 0;             // triangles with UV area of the other sign than the majority
  size_t uvDegenerate = 0;        // triangles with (relatively) zero UV area but non-zero 3D area
};
ChartMeasure measureChart(const ChartMesh& chart, std::span<const glm::dvec2> uv);

/// Singular values (s1 >= s2 >= 0) of the map from a 3D triangle to its UV triangle; the sign
/// of the UV area is returned in `det` (signed s1*s2).
void triangleSingularValues(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2, const glm::dvec2& q0,
                            const glm::dvec2& q1, const glm::dvec2& q2, double& s1, double& s2, double& det);

/// Does the chart's UV boundary meet itself: two boundary edges without a common vertex that
/// cross or come closer than eps (chart units)? With no flipped triangle, this is what a fold-over
/// of the chart needs (src/atlas/fold.cpp). Cost: about O(boundary edges) (a uniform grid).
/// Also true when fanOverlaps(chart, uv).
bool boundaryMeetsItself(const ChartMesh& chart, std::span<const glm::dvec2> uv, double eps);

/// The eps of boundaryMeetsItself for a chart validated at `density` (texels per chart unit):
/// 1/1000 texel (float UVs in the page move about that much), but at most 1/100 of the chart's
/// median boundary edge. At low densities (triangles of a thousandth of a texel) 1/1000 texel
/// spans several triangles and every boundary would "meet itself"; such charts are grown by the
/// minimum footprint anyway, and the exact test of the placed charts still guards the page.
/// Cost: O(boundary edges).
double boundaryMeetTolerance(const ChartMesh& chart, std::span<const glm::dvec2> uv, double density);

/// Does the fan of some vertex turn by more than a full turn in UV: a boundary vertex whose
/// corner angles sum to 2 pi or more (its two boundary edges fold over each other, which the
/// segment test cannot see: they share that vertex), or an interior vertex that winds round
/// twice (a branch point)? Either covers points near the vertex twice without a flipped
/// triangle. Cost: O(triangles).
bool fanOverlaps(const ChartMesh& chart, std::span<const glm::dvec2> uv);

// ------------------------------------------------------------------------------- geometry
/// Minimal-area enclosing rectangle of a point set (rotating calipers over the convex hull).
struct MinRect {
  double angle = 0;       // rotate points by -angle to make the rectangle axis-aligned
  double width = 0, height = 0;
};
MinRect minimalRectangle(std::span<const glm::dvec2> points);
std::vector<glm::dvec2> convexHull(std::vector<glm::dvec2> points);

/// Rotates uv by -angle and translates so that the bounding box starts at (0,0); returns its size.
glm::dvec2 alignToRectangle(std::vector<glm::dvec2>& uv, double angle);

// ------------------------------------------------------------------------------- GPU validation
/// One chart to rasterise: triangle corners (3 per triangle) in chart units, aligned so that
/// the bounding box starts at (0,0) with the given size.
struct RasterChart {
  std::vector<glm::vec2> corners;
  glm::dvec2 size{0.0};
};
struct RasterResult { uint32_t used = 0, overlap = 0; double density = 0; double rectTexels = 0; };

/// Rasterises every chart at `density` texels per unit (lower for a chart that would not fit
/// the counter image), each in its own tile of a big counter image, with centre coverage;
/// many charts per submission (a new submission only when the image is full). Adds the number
/// of submissions to `submits`. With `raster` null, each tile is rasterised on the CPU instead
/// (gpu::addTrianglesCpuWindow at 8 sub-pixel bits, tiles on `threads` threads) at the same place
/// in the same image, so the results are those of a GPU with 8 sub-pixel bits, texel for texel.
std::vector<RasterResult> rasterizeCharts(gpu::CounterRaster* raster, uint32_t imageSize,
                                          const std::vector<const RasterChart*>& charts, double density,
                                          size_t& submits, unsigned threads = 1);

}  // namespace radatlas::atlas
