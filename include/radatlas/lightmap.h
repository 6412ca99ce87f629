// radatlas: lightmaps (paper section 3): splat illumination triangles into the atlas on the GPU,
// dilate into gutters, push-pull mip chains, write EXR / PNG / glTF.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/atlas.h"
#include "radatlas/common.h"
#include "radatlas/gpu.h"
#include "radatlas/radiosity.h"
#include "radatlas/scene.h"
#include "radatlas/mesh.h"

namespace radatlas {

/// One mip level: RGBA float, row-major. rgb = lightmap value (see docs/LIGHTMAPS.md:
/// irradiance / pi, so that outgoing radiance = albedo * rgb), a = coverage in [0,1].
struct LightmapLevel {
  uint32_t width = 0, height = 0;
  std::vector<glm::vec4> texels;
};

/// The lightmap of one light group on one atlas page.
struct Lightmap {
  std::string group;                   // light group name (RadiosityResult::groups[].name)
  uint32_t page = 0;                   // atlas page
  std::vector<LightmapLevel> levels;   // levels[0] is full resolution (the atlas page); then push-pull mips
};

/// The per-texel final gather (docs/RADIOSITY.md, "Final gather"): each texel's irradiance is
/// computed at its own surface point: punctual lights exactly (one shadow ray each), emitting
/// surfaces by stratified shadow-ray samples, and everything else by a hemisphere of rays that
/// read the radiosity solution where they land. Texels whose point lies inside or behind
/// geometry are detected and filled from valid texels of their own chart. Adaptive: texels on a
/// lattice of `interpolationStep` are gathered, the ones between are interpolated from their
/// lattice neighbours where those agree (same chart, same normal, same light visibility, values
/// within `interpolationThreshold`) and gathered otherwise, level by level down to every texel.
/// In the indirect pass (Embree back end) neighbours also interpolate when Ward's irradiance-cache
/// error (distance / harmonic mean distance of their hits + sqrt(1 - n.n')) is at most
/// `interpolationError`: the gathers then follow the scene's geometry, not the page's texels, and
/// a texel gathered on a coarse lattice casts proportionally more rays (`indirectRaysStride`).
/// The indirect pass (the hemisphere) runs on one of two back ends (`backend`): Embree rays on
/// the CPU, or raster hemicubes on the GPU that read a radiance atlas (docs/RADIOSITY.md).
enum class GatherBackend {
  Auto,   // the GPU on a real GPU for up to gpuMaxTriangles triangles; else Embree (lavapipe: always)
  Cpu,    // Embree rays, `indirectRays` per texel, CPU threads
  Gpu,    // raster hemicubes of `hemicubeResolution`, many per submission
};

struct GatherOptions {
  bool enabled = true;               // false: the paper's splat of the element solution only
  uint32_t indirectRays = 128;       // hemisphere rays per gathered texel (cosine-distributed, stratified; >= 1)
  /// Shadow-ray samples of emitting surfaces per texel and group. 0: no direct light from emitting
  /// surfaces in the gather (the indirect pass then reads only the element solution's indirect).
  uint32_t areaLightSamples = 16;
  uint32_t validityRays = 16;        // rays per texel that decide whether its point is inside geometry
  float invalidBackFraction = 0.25f; // a texel whose validity rays see back faces more often is a suspect
  /// A suspect casts this many more validity rays, and is invalid only when enclosed (at most
  /// `validityOpenings` of all its rays escape or reach a front face: inside a solid) or covered
  /// (more than invalidBackFraction of them meet a back face nearer than the texel is wide: under
  /// a decal, the ceiling behind a light hung just below it, a point a hair behind the wall its
  /// floor meets). A point behind one-sided panels that has an
  /// opening (a cabin of single-sided body panels seen through glass, a floor under a carport
  /// roof) sees the scene through it and is gathered like any other texel, the panels' backs
  /// occluding. validityOpenings >= validityRays + validityConfirmRays: every suspect is invalid
  /// (the rule before: more than 25% of 16 rays on back faces was inside).
  uint32_t validityConfirmRays = 48;
  uint32_t validityOpenings = 1;
  uint32_t interpolationStep = 16;   // coarsest lattice stride in texels (a power of two; 1 = gather every texel)
  float interpolationThreshold = 0.1f;   // largest relative spread of the neighbours that interpolate
  /// Indirect pass, Embree back end: neighbours within this Ward error of the texel interpolate
  /// whatever their spread (0: by the spread only, as the GPU back end always does).
  float interpolationError = 0.2f;
  /// A texel gathered on the lattice of stride s casts indirectRays * max(1, s / this) rays (its
  /// value is interpolated over about s^2 texels; fewer rays would show as blotches); 0: indirectRays.
  uint32_t indirectRaysStride = 4;
  uint64_t seed = 1;                 // of the stratified samples: same seed, same bytes
  /// Many punctual lights, per evaluated texel: as RadiosityOptions::exactLights / lightSamples
  /// (every light exactly up to exactLights lit lights; beyond, the significant ones exactly and
  /// lightSamples of the rest sampled by their unshadowed contribution; docs/LIGHTS.md).
  uint32_t exactLights = 64;
  uint32_t lightSamples = 32;
  unsigned threads = 0;              // CPU threads; 0 = hardware concurrency
  GatherBackend backend = GatherBackend::Auto;   // who casts the indirect pass (see GatherBackend)
  uint32_t hemicubeResolution = 32;  // GPU back end: hemicube face size in pixels (even, 8..1024)
  /// Auto takes the GPU only for scenes of at most this many prepared triangles: each GPU
  /// hemicube draws every triangle 5 times (no culling), so its cost grows as triangles x gathered
  /// texels, where Embree's BVH grows as log(triangles). A conservative bound: the GPU back end has
  /// been measured on lavapipe only (docs/RADIOSITY.md, "Final gather").
  uint32_t gpuMaxTriangles = 20000;
};

struct LightmapOptions {
  /// Rings of texels (8-neighbourhood) to grow charts into the gutter: 2, the default atlas
  /// padding. 0 is taken as 2. Never grows into texels another chart touches; capped at the page
  /// size. (BakeOptions sets it from the atlas padding.)
  uint32_t dilation = 2;
  /// Build the push-pull mip chain down to 1x1 (levels[1..]); false: levels[0] only, its
  /// undefined texels still filled by push-pull.
  bool mipmaps = true;
  GatherOptions gather;              // used by the bakeLightmaps overload that takes the Scene
};

/// What bakeLightmaps did (the final gather's part is 0 when it did not run).
struct LightmapReport {
  size_t texels = 0;                 // texels a chart touches, all pages
  size_t directEvaluated = 0;        // texels whose direct light was computed (the rest interpolated)
  size_t gathered = 0;               // texels whose indirect light was gathered by rays
  size_t interpolated = 0;           // texels whose indirect light was interpolated
  size_t invalid = 0;                // texels whose point lies inside or behind geometry (filled)
  size_t unfilled = 0;               // touched texels left without a valid texel in their chart (set to 0)
  double rays = 0;                   // rays cast by the final gather
  double secondsSplat = 0, secondsGather = 0;
  std::string method;                // "final gather" or "splat"
  std::string backend;               // indirect pass: "cpu" (Embree) or "gpu" (raster hemicubes); "" when no gather
  size_t hemicubes = 0;              // GPU back end: hemicubes rendered (= gathered texels)
  double secondsGpu = 0;             // GPU back end: time in its submissions (wall clock, host side)
};

/// Splats every element's illumination triangle (corner colours) into the atlas page(s) with
/// conservative coverage, dilates, builds push-pull mips, on `gpu`. Returns one Lightmap per
/// (group, page): pages ascending, and within a page the groups in RadiosityResult order. Preconditions:
/// atlas and radiosity were computed from `mesh` (element triangles and UV counts are checked:
/// Error otherwise); page size at most the device's image limit. Deterministic. Cost: one GPU
/// submission per page, O(elements + texels); read-back and push-pull on the CPU, O(texels).
std::vector<Lightmap> bakeLightmaps(gpu::Context& gpu, const PreparedMesh& mesh, const Atlas& atlas,
                                    const RadiosityResult& radiosity, const LightmapOptions& options = {},
                                    const Progress& progress = {});

/// The lightmaps with the per-texel final gather (options.gather; what `radatlas bake` uses):
/// the element solution's indirect part (LightGroupResult::cornerIndirect) is splatted, then every
/// texel a chart touches gets the irradiance gathered at its own point (GatherOptions), then
/// dilation and mips as above. `scene` is the scene `mesh` was prepared from (lights, materials,
/// sky). With options.gather.enabled == false it is the splat above. Deterministic.
/// Cost: the splat plus, per gathered texel, validityRays (+ validityConfirmRays for a suspect) + lights + areaLightSamples * groups rays
/// (Embree, CPU threads) and, for the indirect pass, indirectRays rays (Cpu back end) or one
/// hemicube of 5 draws of every prepared triangle (Gpu back end); report (optional) says how many.
/// Throws Error (Input, naming GatherOptions::hemicubeResolution) for a bad resolution, and
/// Error (System) when the Gpu back end's radiance atlas exceeds the device's image limits.
std::vector<Lightmap> bakeLightmaps(gpu::Context& gpu, const Scene& scene, const PreparedMesh& mesh,
                                    const Atlas& atlas, const RadiosityResult& radiosity,
                                    const LightmapOptions& options = {}, const Progress& progress = {},
                                    LightmapReport* report = nullptr);

/// The largest value a half float holds: writeLightmapExr writes larger texel values (and +inf) as
/// this, NaN and negative ones as 0, rather than as inf; bakeScene warns when a lightmap has any.
constexpr float kLightmapExrMax = 65504.0f;

/// Writes linear half-float RGBA EXR (tiled 64x64, ZIP, all mip levels when present, which must
/// then be the full chain; half floats: 11 significant bits, values clamped to [0, kLightmapExrMax]).
/// Deterministic bytes.
/// Throws Error: an empty lightmap or levels of wrong sizes (Input), I/O (System); never leaves a
/// partial file under `path` (writes to a temporary and renames). Cost: O(texels), ~0.2 s for
/// 1024 x 1024 with mips.
void writeLightmapExr(const std::string& path, const Lightmap& lightmap);
/// Writes encodeLightmapPng's bytes to `path` (temporary + rename). Throws Error as it does, and
/// System for I/O. Cost: O(texels of level 0).
void writeLightmapPng(const std::string& path, const Lightmap& lightmap, float exposure = 1.0f);
/// Reads an EXR written by writeLightmapExr (level 0 and mips; group = the file's stem without
/// "lightmap_", page 0: the file holds neither). A scan-line (non-mipmapped) EXR gives one level.
/// Throws Error naming the file when it is missing, not an EXR, ripmapped or unreadable.
/// Cost: O(texels).
Lightmap readLightmapExr(const std::string& path);

/// An 8-bit sRGB PNG of level 0: srgb(clamp(rgb * exposure, 0, 1)), alpha 255 everywhere (the image
/// carries light only, coverage lives in the EXR). exposure must be finite and >= 0 (default 1).
/// What writeLightmapPng writes; writeBakeDirectory embeds it in the GLB with exposure =
/// 1 / lightmapMaxValue. Throws Error for an empty lightmap or a bad exposure. Cost: O(texels).
std::vector<uint8_t> encodeLightmapPng(const Lightmap& lightmap, float exposure = 1.0f);

/// The weighted sum of lightmaps of one atlas page, level by level: rgb = sum_g weights[g] * rgb_g
/// (weights empty: all 1, the mix `radatlas render` shows by default), alpha = the first one's
/// coverage. group is "" in the result. Preconditions: same page, level count and level sizes
/// (else Error); finite weights. Cost: O(groups * texels of all levels).
Lightmap mixLightmaps(const std::vector<Lightmap>& lightmaps, const std::vector<float>& weights = {});

/// The largest finite rgb component of level 0: the scale that maps the lightmap into [0,1]
/// without clipping (what writeBakeDirectory divides the GLB's 8-bit images by). 0 when every
/// texel is 0 or there are no levels. Cost: O(texels of level 0).
float lightmapMaxValue(const Lightmap& lightmap);

/// Replaces levels[1..] by the push-pull mip chain of levels[0] (Sander et al. 2001) and fills
/// the undefined texels of levels[0]. A texel is defined when its alpha (coverage) is > 0 or
/// when `defined` (one byte per level-0 texel, may be empty) marks it (dilated gutter texels).
/// Push: each coarser texel averages its children weighted by alpha (alpha = mean child alpha),
/// so no level averages undefined texels. Pull: from the coarsest level down, undefined texels
/// take the bilinear value of the next coarser level. Level sizes are max(1, floor(size/2^k))
/// (OpenEXR ROUND_DOWN). No texel of any level is left undefined unless nothing is covered
/// (then every texel is 0). Cost: O(width*height).
void buildPushPullMips(Lightmap& lightmap, const std::vector<uint8_t>& defined = {}, bool mipmaps = true);

/// One illumination triangle in texel space of its page, for bakeLightmapsCpu and tests.
/// Exposed for the CPU reference splat; bakeLightmaps builds the same list internally.
struct SplatTriangle {
  glm::vec2 texel[3];      // corners in texels of the page (texel (i,j) = [i,i+1]x[j,j+1])
  uint32_t chart = 0;      // atlas chart id
  uint32_t element = 0;    // index into RadiosityResult::elements
};

/// Illumination triangles of every element on `page`, in element order: element corner UV =
/// barycentric interpolation of its triangle's atlas corner UVs, scaled to texels. Precondition:
/// radiosity's element triangles index atlas.cornerUV / 3. Cost: O(elements).
std::vector<SplatTriangle> splatTriangles(const Atlas& atlas, const RadiosityResult& radiosity, uint32_t page);

/// Per-vertex lightmap values (irradiance / pi, as in the lightmap) of every light group at the
/// corners of every *input* triangle: result[group][object][3*t + k]. A kept triangle takes the
/// radiosity corner values of its prepared triangle (corner matched by position); a duplicate
/// takes its twin's; a zero-area triangle (it has no visible surface) takes 0. Preconditions: mesh
/// is prepareMesh(scene) and radiosity solveRadiosity(..., mesh). Cost: O(elements + corners).
std::vector<std::vector<std::vector<glm::vec3>>> inputVertexValues(const Scene& scene, const PreparedMesh& mesh,
                                                                   const RadiosityResult& radiosity);

/// Lightmap value of irradiance H (W/m^2): H / pi, the radiance a white (albedo 1) Lambertian
/// surface sends out, so that outgoing radiance = albedo * texel.
inline glm::vec3 lightmapValue(const glm::vec3& irradiance) { return irradiance * 0.31830988618379067f; }

}  // namespace radatlas
