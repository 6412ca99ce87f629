// radatlas: meshes with lightmap UVs (OBJ, glTF/GLB with TEXCOORD_1, MOZ_lightmap and every light
// group's lightmap).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/common.h"
#include "radatlas/scene.h"

namespace radatlas {

/// One lightmap image of a glTF export: an encoded PNG of one light group (or of the mix of all
/// groups) on one atlas page. The PNG holds sRGB-encoded values v in [0,1]; the lightmap value
/// (irradiance / pi, docs/LIGHTMAPS.md) is v * intensity / pi, which is what MOZ_lightmap viewers
/// (three.js, Hubs) compute: albedo * lightMap * intensity / pi.
struct ExportLightmap {
  std::string group;          // light group name (extras.radatlas.lightmaps[].group); "" allowed for a mix
  /// true: the sum of every group at weight 1, the image MOZ_lightmap shows when a page has one;
  /// it is not listed among the groups.
  bool mix = false;
  uint32_t page = 0;          // atlas page this image covers (the TEXCOORD_1 of triangles on that page)
  std::vector<uint8_t> png;   // encoded PNG (required; anything else is an Error)
  std::string uri;            // .gltf only: file name beside the .gltf; "" embeds it (.glb always embeds)
  float intensity = 1.0f;     // MOZ_lightmap intensity, finite and >= 0 (pi * the value a PNG 1.0 means)
};

struct ExportOptions {
  /// Lightmap UVs per input triangle: (*lightmapUVs)[object][3*t + k], in [0,1] of the triangle's
  /// page. nullptr: no TEXCOORD_1 (OBJ: vt = material UVs) and no lightmaps.
  const std::vector<std::vector<glm::vec2>>* lightmapUVs = nullptr;
  /// Atlas page of every input triangle's lightmap UVs: (*lightmapPages)[object][t]. nullptr: every
  /// triangle is on page 0. glTF: a primitive per (material, page), each with
  /// extras.radatlas.lightmapPage; each page's materials point at that page's images. OBJ (with
  /// lightmapUVs): `g lightmap_page_P` before each run of faces on page P (face order kept).
  const std::vector<std::vector<uint32_t>>* lightmapPages = nullptr;
  /// glTF: the lightmap images (any order; per page, MOZ_lightmap takes the mix, else the first image
  /// of the page). Empty: no lightmap textures, no MOZ_lightmap. Needs lightmapUVs.
  std::vector<ExportLightmap> lightmaps;
  /// OBJ: also write <stem>.mtl beside the OBJ (Kd, Ke, d, map_Kd) and reference it by mtllib.
  bool objWriteMtl = true;
  /// .gltf: put the binary buffer in a base64 data: URI instead of <stem>.bin beside it.
  bool gltfEmbedBuffers = false;
};

/// Writes OBJ: one `o` per object, positions, faces as triangles, vt = the lightmap UVs (the
/// only UV set OBJ holds here; without lightmap UVs the material UVs when an object has them),
/// `usemtl` per material run, and with lightmapPages `g lightmap_page_P` per page run. Numbers
/// are written with 9 significant digits (floats round-trip exactly). Writes to a temporary file and renames, so a failure leaves no partial file.
/// Preconditions: lightmapUVs, when given, has one array per object of 3 entries per triangle.
/// Throws Error (Input for bad arguments, System for I/O). Cost: linear in the scene size.
void writeObj(const std::string& path, const Scene& scene, const ExportOptions& options);

/// Writes glTF 2.0 (.gltf or .glb by extension): a node and mesh per object, a primitive per
/// (material, lightmap page) in gltfTriangleOrder, unwelded (3 vertices per triangle, uint32
/// indices), POSITION (with min/max), NORMAL when the object has corner normals, TEXCOORD_0 =
/// material UVs when present, TEXCOORD_1 = lightmap UVs when given; materials with
/// baseColorFactor (+ baseColorTexture when the scene's texture is PNG/JPEG: embedded bytes, or its
/// file read and embedded), emissiveFactor (+ KHR_materials_emissive_strength above 1), metallic 0,
/// roughness 1. With options.lightmaps, per page: images/textures for them (clamp-to-edge, linear
/// sampler), MOZ_lightmap {index, texCoord 1, intensity} on every material of that page (listed in
/// extensionsUsed, not required), and the material's
///   extras.radatlas = {"lightmapPage": p, "lightmaps": [{"group", "index", "texCoord": 1, "intensity"}, ...]}
/// listing every group image of the page (not the mix), so that a viewer can mix groups.
/// .glb embeds everything; .gltf writes <stem>.bin beside it (or a data: URI with
/// gltfEmbedBuffers) and lightmaps with a uri beside it. Every file is written to a temporary and
/// renamed. Output passes the Khronos glTF-Validator with 0 errors and 0 warnings (tested).
/// Throws Error: bad sizes of lightmapUVs/lightmapPages, a page without images, non-PNG lightmap
/// bytes, an extension other than .gltf/.glb, a GLB over 4 GiB, I/O (System). Cost: linear in the
/// scene size plus the image bytes.
void writeGltf(const std::string& path, const Scene& scene, const ExportOptions& options);

/// The order in which writeGltf emits an object's triangles (one primitive per run): grouped by
/// (material, page) in order of first use, input order within a group. `pages` has one page per
/// triangle, or is empty (all page 0). A reader of scene.glb's vertices (vertex_<group>.bin) uses
/// this to line up per-triangle data. Cost: O(n log n) in the object's triangles.
std::vector<uint32_t> gltfTriangleOrder(const Object& object, const std::vector<uint32_t>& pages = {});

/// The files writeObj (for a .obj path) or writeGltf (otherwise) may write for `path` with these
/// options: the mesh file first, then the MTL, .bin and lightmap images beside it. A caller
/// checks them against its inputs before the work (an output must never replace an input).
std::vector<std::string> exportFiles(const std::string& path, const ExportOptions& options);

}  // namespace radatlas
