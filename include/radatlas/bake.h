// radatlas: the bake layer. The whole pipeline as one call (prepare -> atlas -> radiosity ->
// lightmaps) and the bake directory: writing it, bake.json, and reading it back. This is what
// `radatlas bake` and `radatlas render` call; an engine or tool that bakes calls the same.
//
// The stages (mesh.h, atlas.h, radiosity.h, lightmap.h, render.h, export.h) know nothing of this
// layer: it sits on top of them, as Godot's Lightmapper interface sits over LightmapperRD.
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/atlas.h"
#include "radatlas/common.h"
#include "radatlas/gpu.h"
#include "radatlas/lightmap.h"
#include "radatlas/mesh.h"
#include "radatlas/radiosity.h"
#include "radatlas/render.h"
#include "radatlas/scene.h"

namespace radatlas {

/// Everything bakeScene runs after import, and its options. The defaults are those of
/// `radatlas bake` (whose flags set the fields named in docs/CLI.md).
struct BakeOptions {
  PrepareOptions prepare;        // welding and removal (defaults: mesh.h)
  /// The atlas, in one of two modes (docs/CLI.md: --res, --texels-per-unit):
  /// - fixed page (the default): width x height texels (1024 x 1024), both > 0; one page, at the
  ///   largest uniform density at which every chart fits it (texelsPerUnit is not used);
  /// - density: width = height = 0 and texelsPerUnit > 0: the charts at that density on as many
  ///   pages of at most maxResolution (default 4096) a side as they need; when they fit one, that
  ///   page is cut to the box they use. Atlas::report.pageChoice says what was chosen.
  AtlasOptions atlas;
  /// Density mode: the most pages a bake fills (each holds a lightmap per light group, 16 bytes a
  /// texel before mips: 256 MiB per group at 4096^2, and the final gather's buffers beside it).
  /// Charts that need more are baked at the lower density that fits this many pages, with a
  /// warning (BakeResult::warnings). >= 1.
  uint32_t maxPages = 16;
  /// Radiosity. texelSize 0 (the default) is set to the atlas's texel size (1 / texels per unit),
  /// so that elements are elementTexels texels across. Defaults: finalGatherRadiosityOptions()
  /// (no shadow or radiosity refinement: the final gather resolves both at texel size).
  RadiosityOptions radiosity = finalGatherRadiosityOptions();
  /// Lightmaps. dilation 0 (the default here, unlike LightmapOptions) follows the atlas:
  /// max(2, ceil(atlas.padding)) rings, so that dilation fills the whole gutter.
  LightmapOptions lightmap{.dilation = 0};
  /// Exposure of the lightmap_<group>.png previews: srgb(clamp(rgb * exposure)); finite, >= 0.
  /// The GLB's images do not depend on it (each is normalised by its maximum, docs/LIGHTMAPS.md).
  float exposure = 1.0f;
  bool writeObj = false;         // also scene.obj (+ scene.mtl) in the bake directory
  /// Peak memory a bake may use, in bytes: bakeScene estimates its peak (estimateBakeMemory)
  /// after preparing the mesh and before the atlas, and refuses when the estimate exceeds this.
  /// 0 (default) = what the machine has: host MemAvailable (/proc/meminfo), and for the device
  /// part the largest device-local heap (on a CPU device such as lavapipe that heap is host
  /// memory, so host and device parts are added and compared with host memory).
  uint64_t memoryLimitBytes = 0;
};

/// bakeScene's estimate of its own peak memory, and what it was compared with.
struct MemoryEstimate {
  double hostBytes = 0;          // host (process) memory at the peak, device allocations excluded
  double deviceBytes = 0;        // GPU allocations at the peak (splat images, hemicube buffers, solver rows)
  double estimatedBytes = 0;     // what is compared: host + device when the device heap is host memory, else host
  double availableBytes = 0;     // the host limit: BakeOptions::memoryLimitBytes, or MemAvailable
  double deviceAvailableBytes = 0;   // the device heap (0: not compared, the heap is host memory)
  std::string largest;           // the part that dominates, with the option that lowers it
};

/// Seconds per stage (wall clock; never written into files that must be byte-identical).
struct BakeTimings {
  double prepare = 0, atlas = 0, radiosity = 0, lightmap = 0, write = 0, total = 0;
};

/// Everything a bake computed, in memory; writeBakeDirectory writes it, renderInputFromBake draws it.
struct BakeResult {
  PreparedMesh mesh;
  Atlas atlas;
  RadiosityResult radiosity;
  /// One per (light group, atlas page), in bakeLightmaps' order: pages ascending, and within a
  /// page the groups in RadiosityResult order (one page: one per group). Lightmap::page says which.
  std::vector<Lightmap> lightmaps;
  LightmapReport lightmapReport;                                // splat / final gather figures
  MemoryEstimate memory;                                        // estimated peak, checked before the atlas
  std::vector<std::vector<glm::vec2>> lightmapUVs;              // per object, 3 per input triangle
  std::vector<std::vector<uint32_t>> lightmapPages;             // per object, page of each input triangle
  /// What the bake changed of what was asked (the density, to stay within maxPages), one line
  /// each, naming the option; also in bake.json's "warnings".
  std::vector<std::string> warnings;
  std::vector<std::vector<std::vector<glm::vec3>>> vertexValues;  // inputVertexValues
  BakeTimings timings;
};

/// prepareMesh -> buildAtlas -> solveRadiosity -> bakeLightmaps (the Scene overload: with the
/// final gather unless options.lightmap.gather.enabled is false), then inputLightmapUVs and
/// inputVertexValues: the whole pipeline after import, on `gpu` (which must outlive the call).
/// Returns every stage's result. Deterministic for given scene, options and device. Progress is
/// called from the calling thread; the call blocks until done (CPU stages use several threads).
/// Throws Error (Input) when the scene has no triangles or none with an area, when
/// BakeOptions::atlas is in neither mode (one of width/height 0, or both 0 without a positive
/// finite texelsPerUnit), when BakeOptions::maxPages is 0, when BakeOptions::exposure is not
/// finite and >= 0, when the estimated peak memory exceeds what is available (checkBakeMemory, before
/// the atlas), and as the stages do. Density mode: a scene whose charts need more than
/// maxPages pages is baked at a lower density (BakeResult::warnings); building the atlas again
/// for it costs up to 4 more atlas builds. Cost: the sum of the stages, in
/// practice the radiosity's form factors and the lightmaps' final gather (rays per gathered
/// texel, LightmapOptions::gather; docs/RADIOSITY.md).
BakeResult bakeScene(gpu::Context& gpu, const Scene& scene, const BakeOptions& options = {},
                     const Progress& progress = {});

/// Estimated peak memory of bakeScene for this prepared mesh (from the prepared triangles, the
/// page size, the light groups, the mip chain, the gather's per-texel buffers, the radiosity
/// element/unit counts the budget allows and Embree's BVH; calibrated against measured peaks,
/// docs/BENCHMARKS.md "Memory estimate"), and the memory it is compared with
/// (options.memoryLimitBytes, else host MemAvailable and the device's heap). Cost: one
/// /proc/meminfo read and one Vulkan query.
MemoryEstimate estimateBakeMemory(gpu::Context& gpu, const Scene& scene, const PreparedMesh& mesh,
                                  const BakeOptions& options);

/// Throws Error(Input) when the estimate exceeds the memory available to the bake (host, or the
/// device heap where it is separate), naming the estimate, the available memory and the
/// options that lower it (BakeOptions::atlas.width/height, the light groups,
/// BakeOptions::memoryLimitBytes). Cost: none.
void checkBakeMemory(const MemoryEstimate& estimate);

/// File name stem of a light group in a bake directory: the name with every character outside
/// [A-Za-z0-9_-] replaced by '_' ("default" -> "default", "" -> "default"); "lightmap_<stem>.exr".
/// Cost: O(name length).
std::string groupFileStem(const std::string& group);

/// File name stem of one lightmap of a bake directory: groupFileStem(group) on page 0 (a one-page
/// bake keeps the names it always had), groupFileStem(group) + "_p<page>" on page p > 0
/// ("default", 2 -> "default_p2"): lightmap_<stem>.exr and lightmap_<stem>.png. Cost: O(name length).
std::string lightmapFileStem(const std::string& group, uint32_t page);

/// Checks, before the work, that a bake directory of these light groups on `pages` atlas pages can
/// be written at `directory`: every group's file stem at most 200 bytes and no two lightmaps on
/// one file name (two groups on one stem, or a group whose stem is another's with a page suffix,
/// "a_p1" beside "a" on 2 pages); the directory absent, or a directory holding only files of a
/// bake (so replacing it loses nothing else). pages 0: not known yet (density mode, before the
/// atlas): any page count, so "a_p1" beside "a" is refused. Throws Error(Input) naming the
/// groups or the foreign file.
void checkBakeDirectory(const std::string& directory, const std::vector<std::string>& groups, uint32_t pages = 1);

/// Writes a bake directory: lightmap_<stem>.exr/.png per (group, page) (lightmapFileStem),
/// vertex_<g>.bin, scene.glb (TEXCOORD_1; a primitive per (material, page), each page's
/// materials with MOZ_lightmap on the mix of all groups of that page, or the only group, and every
/// group's image of that page in extras.radatlas.lightmaps; each image normalised by its maximum,
/// the scale in the intensity), scene.obj when asked, bake.json (deterministic: same inputs, same bytes) and
/// bake-timings.json (wall-clock seconds: the only file that differs between two identical
/// bakes). Formats: docs/LIGHTMAPS.md. Checks checkBakeDirectory first. The files go into a
/// sibling temporary directory (".<name>.tmp<pid>") that replaces the old directory as a whole
/// at the end (atomically where the file system supports RENAME_EXCHANGE), so the directory
/// holds the complete old bake or the complete new one, never a mix and never files of groups
/// the new bake lacks. A symlink to a directory is followed. Throws Error; on failure the old
/// directory is untouched and the temporary removed. Preconditions: `result` is bakeScene(scene,
/// options)'s. Cost: linear in texels and triangles (encoding the EXR and PNGs dominates: ~0.5 s
/// at 1024 x 1024).
void writeBakeDirectory(const std::string& directory, const Scene& scene, const BakeResult& result,
                        const BakeOptions& options);

/// The bake.json document (what writeBakeDirectory writes), as text. No wall-clock value: the
/// same inputs give the same text. Cost: small (plus a pass over each lightmap's level 0).
std::string bakeJson(const Scene& scene, const BakeResult& result, const BakeOptions& options);

/// Vertex values of one group in scene.glb's vertex order (node by node, primitive by primitive,
/// vertex by vertex: gltfTriangleOrder, 3 vertices per triangle), for vertex_<group>.bin.
/// values[object][3*t + k]; missing entries give 0. pages: the per-triangle lightmap pages the
/// GLB was written with (nullptr: all 0). Objects without triangles have no node there.
std::vector<glm::vec3> vertexValuesInGltfOrder(const Scene& scene, const std::vector<std::vector<glm::vec3>>& values,
                                               const std::vector<std::vector<uint32_t>>* pages = nullptr);

struct BakeLoadOptions {
  /// Paths in bake.json (and references in scene.glb) resolve inside the bake directory, after
  /// `..` and symlinks; absolute ones and escapes are refused unless this is true (the CLI's
  /// --allow-outside-paths).
  bool allowOutsidePaths = false;
};

/// Loads a bake directory (bake.json + scene.glb + lightmap_*.exr + vertex_*.bin) as the
/// renderer's input. The scene is scene.glb as importScene reads it (objects and triangles in
/// the GLB's order), with its TEXCOORD_1 as lightmapUVs and bake.json's camera. A bake with
/// "pages" (density mode) gives a lightmap per (group, page) and each triangle's page from
/// bake.json's "objects" (primitives in the GLB's order); without it, one page. Only regular
/// files are opened; a group listed twice, a (group, page) or a lightmap file listed twice are refused, and a vertex file's count is checked
/// against its size before anything is allocated. Throws Error naming the file (and the JSON
/// path in bake.json) that is missing or bad. Cost: reading the files (the EXRs dominate).
RenderInput loadBake(const std::string& directory, const BakeLoadOptions& options = {});

/// A RenderInput straight from an in-memory bake (radatlas render SCENE), without files: copies
/// the scene, UVs, lightmaps and vertex values. Cost: the copy.
RenderInput renderInputFromBake(const Scene& scene, const BakeResult& bake);

}  // namespace radatlas
