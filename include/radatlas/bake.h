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

/// Everything bakeScene runs after import, and its options.
struct BakeOptions {
  PrepareOptions prepare;
  AtlasOptions atlas;            // width/height: one page (a bake directory holds one page)
  /// texelSize is set from the atlas density when 0. Defaults: finalGatherRadiosityOptions()
  /// (no shadow or radiosity refinement: the final gather resolves both at texel size).
  RadiosityOptions radiosity = finalGatherRadiosityOptions();
  LightmapOptions lightmap;      // dilation 0: ceil(atlas.padding)
  float exposure = 1.0f;         // PNG previews (and the GLB's lightmap images): rgb * exposure
  bool writeObj = false;         // also scene.obj (+ scene.mtl)
};

/// Seconds per stage (wall clock; never written into files that must be byte-identical).
struct BakeTimings {
  double prepare = 0, atlas = 0, radiosity = 0, lightmap = 0, write = 0, total = 0;
};

struct BakeResult {
  PreparedMesh mesh;
  Atlas atlas;
  RadiosityResult radiosity;
  std::vector<Lightmap> lightmaps;                              // one per light group (page 0)
  LightmapReport lightmapReport;                                // splat / final gather figures
  std::vector<std::vector<glm::vec2>> lightmapUVs;              // per object, 3 per input triangle
  std::vector<std::vector<std::vector<glm::vec3>>> vertexValues;  // inputVertexValues
  BakeTimings timings;
};

/// prepareMesh -> buildAtlas -> solveRadiosity -> bakeLightmaps (+ input UVs and vertex values).
/// Throws Error when the scene has no triangle with an area, or the atlas needs more than one
/// page (use a larger atlas width/height). Cost: the sum of the stages (docs/ARCHITECTURE.md).
BakeResult bakeScene(gpu::Context& gpu, const Scene& scene, const BakeOptions& options = {},
                     const Progress& progress = {});

/// File name stem of a light group in a bake directory: the name with every character outside
/// [A-Za-z0-9_-] replaced by '_' ("default" -> "default"); "lightmap_<stem>.exr".
std::string groupFileStem(const std::string& group);

/// Checks, before the work, that a bake directory of these light groups can be written at
/// `directory`: every group's file stem at most 200 bytes and no two groups on one stem; the
/// directory absent, or a directory holding only files of a bake (so replacing it loses
/// nothing else). Throws Error(Input) naming the groups or the foreign file.
void checkBakeDirectory(const std::string& directory, const std::vector<std::string>& groups);

/// Writes a bake directory: lightmap_<g>.exr/.png, vertex_<g>.bin, scene.glb (TEXCOORD_1 +
/// MOZ_lightmap), scene.obj when asked, bake.json (deterministic: same inputs, same bytes) and
/// bake-timings.json (wall-clock seconds: the only file that differs between two identical
/// bakes). Formats: docs/LIGHTMAPS.md. Checks checkBakeDirectory first. The files go into a
/// sibling temporary directory (".<name>.tmp<pid>") that replaces the old directory as a whole
/// at the end (atomically where the file system supports RENAME_EXCHANGE), so the directory
/// holds the complete old bake or the complete new one, never a mix and never files of groups
/// the new bake lacks. A symlink to a directory is followed. Throws Error; on failure the old
/// directory is untouched and the temporary removed.
void writeBakeDirectory(const std::string& directory, const Scene& scene, const BakeResult& result,
                        const BakeOptions& options);

/// The bake.json document (what writeBakeDirectory writes), as text.
std::string bakeJson(const Scene& scene, const BakeResult& result, const BakeOptions& options);

/// Vertex values of one group in scene.glb's vertex order (node by node, primitive by primitive,
/// vertex by vertex: the writer emits triangles grouped by material in first-use order, 3
/// vertices each), for vertex_<group>.bin. Objects without triangles have no node there.
std::vector<glm::vec3> vertexValuesInGltfOrder(const Scene& scene, const std::vector<std::vector<glm::vec3>>& values);

struct BakeLoadOptions {
  /// Paths in bake.json (and references in scene.glb) resolve inside the bake directory, after
  /// `..` and symlinks; absolute ones and escapes are refused unless this is true (the CLI's
  /// --allow-outside-paths).
  bool allowOutsidePaths = false;
};

/// Loads a bake directory (bake.json + scene.glb + lightmap_*.exr + vertex_*.bin) as the
/// renderer's input. The scene is scene.glb as importScene reads it (objects and triangles in
/// the GLB's order), with its TEXCOORD_1 as lightmapUVs and bake.json's camera. Only regular
/// files are opened; a group listed twice is refused, and a vertex file's count is checked
/// against its size before anything is allocated. Throws Error naming the file (and the JSON
/// path in bake.json) that is missing or bad.
RenderInput loadBake(const std::string& directory, const BakeLoadOptions& options = {});

/// A RenderInput straight from an in-memory bake (radatlas render SCENE), without files.
RenderInput renderInputFromBake(const Scene& scene, const BakeResult& bake);

}  // namespace radatlas
