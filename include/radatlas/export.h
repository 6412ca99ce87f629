// radatlas: meshes with lightmap UVs (OBJ, glTF/GLB with TEXCOORD_1 and MOZ_lightmap).
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/common.h"
#include "radatlas/scene.h"

namespace radatlas {

/// Lightmap images referenced by a glTF export: encoded PNG (8-bit) or none.
struct ExportLightmap {
  std::string group;
  std::vector<uint8_t> png;   // encoded image to embed (GLB) or write beside (.gltf)
  std::string uri;            // file name for .gltf output, when not embedded
  float intensity = 1.0f;
};

struct ExportOptions {
  /// Lightmap UVs per input triangle: lightmapUVs[object][3*t + k], in [0,1].
  const std::vector<std::vector<glm::vec2>>* lightmapUVs = nullptr;
  std::vector<uint32_t> trianglePage;      // unused unless several pages (then per object offset)
  std::vector<ExportLightmap> lightmaps;   // glTF: materials point at lightmaps[0] via MOZ_lightmap
                                           // (or at the lightmap whose group is the material's lightGroup)
  /// OBJ: also write <stem>.mtl beside the OBJ (Kd, Ke, d, map_Kd) and reference it by mtllib.
  bool objWriteMtl = true;
  /// .gltf: put the binary buffer in a base64 data: URI instead of <stem>.bin beside it.
  bool gltfEmbedBuffers = false;
};

/// Writes OBJ: one `o` per object, positions, faces as triangles, vt = the lightmap UVs (the
/// only UV set OBJ holds here; without lightmap UVs the material UVs when an object has them),
/// `usemtl` per material run. Numbers are written with 9 significant digits (floats round-trip
/// exactly). Writes to a temporary file and renames, so a failure leaves no partial file.
/// Preconditions: lightmapUVs, when given, has one array per object of 3 entries per triangle.
/// Throws Error (Input for bad arguments, System for I/O). Cost: linear in the scene size.
void writeObj(const std::string& path, const Scene& scene, const ExportOptions& options);
/// Writes glTF 2.0 (.gltf or .glb by extension): a node and mesh per object, a primitive per
/// material used, unwelded (3 vertices per triangle, uint32 indices), POSITION (with min/max),
/// NORMAL when the object has corner normals, TEXCOORD_0 = material UVs when present,
/// TEXCOORD_1 = lightmap UVs when given; materials with baseColorFactor (+ baseColorTexture when
/// the scene's texture is PNG/JPEG: embedded bytes, or its file read and embedded),
/// emissiveFactor (+ KHR_materials_emissive_strength above 1), metallic 0, roughness 1; and
/// with options.lightmaps, images/textures for them and MOZ_lightmap {index, texCoord 1,
/// intensity} on every material (listed in extensionsUsed, not required). .glb embeds
/// everything; .gltf writes <stem>.bin beside it (or a data: URI with gltfEmbedBuffers) and
/// writes lightmaps with a uri beside it. Every file is written to a temporary and renamed.
/// Throws Error. Cost: linear in the scene size.
void writeGltf(const std::string& path, const Scene& scene, const ExportOptions& options);

/// The files writeObj (for a .obj path) or writeGltf (otherwise) may write for `path` with these
/// options: the mesh file first, then the MTL, .bin and lightmap images beside it. A caller
/// checks them against its inputs before the work (an output must never replace an input).
std::vector<std::string> exportFiles(const std::string& path, const ExportOptions& options);

}  // namespace radatlas
