// radatlas: radiosity on the GPU: elements (triangle quadtrees), hemicube form factors,
// progressive/gathering solver, direct light from punctual lights, light groups.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/common.h"
#include "radatlas/gpu.h"
#include "radatlas/mesh.h"
#include "radatlas/scene.h"

namespace radatlas {

/// Options of solveRadiosity. The defaults are what the tests and the CLI use; docs/RADIOSITY.md
/// describes every one.
struct RadiosityOptions {
  /// Maximum element edge length in scene units; 0 = derived: texelSize * elementTexels when
  /// both are set, else bounding-box diagonal / 64; then doubled until the uniform level has at
  /// most elementBudget * uniformBudgetShare units (a warning says so when elementTexels asked
  /// for finer; report.elementSizeCoarsened when the size ends coarser than asked, or than
  /// diagonal / 8 by default).
  float maxElementSize = 0.0f;
  float texelSize = 0.0f;            // scene units per lightmap texel (from the atlas), 0 = unknown
  /// Element size in lightmap texels; 0 (default) = from the budget alone. The lightmap's final
  /// gather computes every texel at its own point, so elements only carry the light between
  /// surfaces and need not be texel-sized.
  float elementTexels = 0.0f;
  /// Adaptive subdivision stops at this many elements (solve units). When the element size comes
  /// from texelSize (or the default), it is doubled until the uniform subdivision has at most
  /// elementBudget * uniformBudgetShare units, leaving room for refinement (report.elementSize
  /// says what was used); an explicit maxElementSize that gives more than elementBudget units is
  /// an error.
  uint32_t elementBudget = 20000;
  /// Share of elementBudget the uniform level may take: 1/16 leaves room for refinement passes;
  /// finalGatherRadiosityOptions() takes 1/4 (no refinement: the budget buys a finer uniform
  /// level, whose indirect light the gather's rays read).
  float uniformBudgetShare = 1.0f / 16.0f;
  uint32_t refinePasses = 2;         // adaptive refinement rounds
  float refineThreshold = 0.1f;      // relative radiosity change across an element that refines it
  /// Pixels per side of the hemicube top face. 64: the lightmap's final gather reads the element
  /// solution only where its rays land, and the Cornell box is as close to the reference at 64 as
  /// at 128 (docs/BENCHMARKS.md) for a third of the form-factor time.
  uint32_t hemicubeResolution = 64;
  /// Hemicube resolution for the children made by radiosity refinement passes (in a refined bake
  /// their rows are most of the hemicubes); 0 = hemicubeResolution / 2 rounded to even, at least 8.
  /// A child's row gathers the same total (delta form factors sum to 1 at any resolution); a lower
  /// resolution only aliases small far elements, whose radiosity its neighbours share.
  uint32_t refineHemicubeResolution = 0;
  /// Stop when the unshot power (the power added by the last gathering iteration, summed over
  /// elements, RGB and light groups) is below tolerance * the initial power (emitted exitance plus
  /// the first reflection of punctual lights and sky, summed the same way).
  float tolerance = 1e-3f;
  uint32_t maxIterations = 10000;
  float ambient = 0.0f;              // ambient term (off by default)
  float creaseAngleDegrees = 30.0f;  // vertex averaging never crosses sharper edges
  bool useGpuVisibility = true;      // hemicubes on the GPU; false = Embree ray casting
  /// With useGpuVisibility: on a CPU Vulkan device (lavapipe) cast the same hemicube pixels
  /// with Embree instead (about 3x faster there, same item semantics); real GPUs rasterise.
  bool pickVisibilityByDevice = true;
  /// At most this fraction of the elements is split per radiosity refinement pass (the largest
  /// changes first), so that a pass grows the element count by at most 1 + 3 * fraction.
  float refineFraction = 0.25f;
  /// Stop after exactly this many gathering iterations (bounces of light after the initial
  /// exitance) instead of at the tolerance; 0 = converge.
  uint32_t bounces = 0;
  bool useGpuSolver = true;          // Jacobi iterations on the GPU; false = same iterations on the CPU
  /// With useGpuSolver: on a CPU Vulkan device (lavapipe) run the iterations on the CPU threads
  /// instead (the same sums in the same order; lavapipe's compute is far slower at sparse gathers).
  bool pickSolverByDevice = true;
  /// Extra quadtree levels allowed where direct light from punctual lights changes fast across
  /// an element (hard shadow borders), before the solve.
  uint32_t shadowRefineLevels = 3;
  /// Extra quadtree levels allowed where geometry cuts through an element: a wall standing on
  /// (or modelled through) a floor slab, a wall's end inside another wall, a leg on a floor. Such
  /// an element's one value, seen from its centroid, is that of one side (outside a room: the sky)
  /// and its corners carry it to the other side. An element is split when a segment between two
  /// of its sample points (corners a shadow offset inside, centroid; lifted a shadow offset along
  /// the normal), both in the open, is blocked; a level is split whole, within elementBudget *
  /// uniformBudgetShare units more than the uniform level (and elementBudget), or not at all.
  /// Whatever this is, a corner averages only the elements at it whose centroids see each other.
  uint32_t occluderRefineLevels = 4;
  /// Many lights (docs/LIGHTS.md, "Many lights"): with at most this many lit punctual lights every
  /// one is evaluated exactly at every element sample point (one shadow ray each); with more, a
  /// point evaluates exactly the lights whose unshadowed contribution there is at least
  /// 1 / lightSamples of the total, and picks lightSamples of the rest by stratified sampling
  /// proportional to their unshadowed contribution (unbiased; seeded by the point: same bytes
  /// every run). Cost per point: O(lights) without rays, plus at most 2 * lightSamples rays.
  uint32_t exactLights = 64;
  uint32_t lightSamples = 32;
  unsigned threads = 0;              // CPU threads for Embree work; 0 = hardware concurrency
};

/// RadiosityOptions for a bake whose lightmaps come from the per-texel final gather (what
/// BakeOptions uses): no shadow-border refinement and no refinement passes (elements cut by
/// geometry are still split: occluderRefineLevels), since the gather
/// evaluates direct light and indirect detail at every texel itself; the element solution only
/// carries light between surfaces (docs/RADIOSITY.md, "Final gather"), so a quarter of the budget
/// goes to its uniform level (Cornell box: 3,296 units of diag/16 instead of 824 of diag/8; the
/// coarse indirect between the blocks was 5-8% dark, docs/BENCHMARKS.md).
inline RadiosityOptions finalGatherRadiosityOptions() {
  RadiosityOptions o;
  o.shadowRefineLevels = 0;
  o.refinePasses = 0;
  o.uniformBudgetShare = 0.25f;
  return o;
}

/// A radiosity element: a sub-triangle of a prepared-mesh triangle, its corners given in the
/// triangle's own barycentric (parametric) coordinates.
struct Element {
  uint32_t triangle = 0;                  // prepared-mesh triangle
  std::array<glm::vec2, 3> bary{};        // (b1, b2) per corner; b0 = 1 - b1 - b2
};

struct LightGroupResult {
  std::string name;
  /// Incident irradiance H in W/m^2 (scene units) at each element corner, 3 per element,
  /// averaged over the elements around each vertex (area-weighted, never across creases or
  /// material borders). Exitance is B = emission*pi + albedo*H.
  std::vector<glm::vec3> cornerIrradiance;
  /// The part of cornerIrradiance that is neither direct light from punctual lights nor the
  /// first gather from emitting surfaces: light after at least one reflection, plus the sky
  /// seen directly (W/m^2), 3 per element, averaged like cornerIrradiance. The lightmap's final
  /// gather looks it up where its rays land (docs/RADIOSITY.md, "Final gather").
  std::vector<glm::vec3> cornerIndirect;
  std::vector<glm::vec3> elementRadiosity;  // B per element (W/m^2), before vertex averaging
  double emittedPower = 0;                  // W: exitance of emitters times area, plus punctual/sky power reaching surfaces
  std::vector<double> residuals;            // this group's unshot / initial power per iteration
};

struct RadiosityReport {
  size_t elements = 0, iterations = 0;
  /// Solve units: clusters of elements of triangles smaller than the element size (same material,
  /// facing the same way, within one element size), every other element alone; one hemicube each.
  size_t units = 0;
  std::vector<double> residuals;            // unshot / emitted energy after each iteration
  double secondsElements = 0, secondsFormFactors = 0, secondsSolve = 0, secondsDirect = 0, secondsTotal = 0;
  double hemicubePixelsPerSecond = 0;
  size_t hemicubes = 0;
  size_t formFactorEntries = 0;             // non-zero F_ij stored
  double elementSize = 0;                   // the maximum element edge used before refinement (scene units)
  bool elementSizeCoarsened = false;        // the texel-derived size was doubled to fit the budget
  size_t refinedElements = 0;               // elements split by adaptive refinement (shadow + radiosity)
  std::string visibility;                   // "gpu raster" or "embree rays"
  std::string solver;                       // "gpu jacobi" or "cpu jacobi"
  double peakMemoryBytes = 0;               // form-factor rows + element data (largest seen)
  /// One line each: every limit or fallback that changed what was asked (element size
  /// coarsened to fit the budget, nothing emitting, ...), with the option to change.
  std::vector<std::string> warnings;
};

struct RadiosityResult {
  std::vector<Element> elements;
  std::vector<LightGroupResult> groups;     // one per light group, in name order
  RadiosityReport report;
};

/// Reads a lights file (JSON, format in docs/LIGHTS.md) and appends its lights to scene.lights.
/// Throws Error naming the file and the problem (bad JSON, unknown type, missing field, ...);
/// scene is unchanged then. Only a regular file is read. Cost: O(file size).
void loadLightsFile(const std::string& path, Scene& scene);
/// Same, from the text of a lights file; `name` is used in messages.
void loadLightsJson(const std::string& name, const std::string& text, Scene& scene);

/// Names of the light groups of a scene, sorted: material groups with non-zero emission,
/// light groups, and "sky" when Scene::sky is non-zero. Empty when nothing emits.
/// Cost: O(materials + lights) (and a sort of the names).
std::vector<std::string> lightGroups(const Scene& scene);

/// Solves radiosity for every light group of the scene (emissive materials, lights, sky).
/// Deterministic for given inputs and device. Throws Error on absurd options or a mesh whose
/// arrays disagree. When nothing emits, returns one group "default" of zeros.
/// Cost: one hemicube per element (3*R^2 pixels each) plus sparse Jacobi iterations; see
/// docs/RADIOSITY.md.
RadiosityResult solveRadiosity(gpu::Context& gpu, const Scene& scene, const PreparedMesh& mesh,
                               const RadiosityOptions& options = {}, const Progress& progress = {});

}  // namespace radatlas
