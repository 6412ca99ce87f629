// radatlas: import of scenes and export of meshes with lightmap UVs.
#pragma once
#include <string>
#include <vector>

#include "radatlas/common.h"
#include "radatlas/scene.h"

namespace radatlas {

/// Options of importScene. The defaults read everything a file refers to.
struct ImportOptions {
  /// Read the textures referenced by MTL / glTF (encoded bytes kept in Scene::textures, never
  /// decoded). false: Texture::uri only.
  bool loadTextures = true;
  /// Read files the scene refers to (OBJ mtllib, MTL maps, glTF external buffers and images).
  /// false: only the given bytes are used (fuzzing, untrusted input); references are warnings
  /// (glTF external buffers are then an error, since the geometry is missing).
  bool readExternalFiles = true;
  /// References (glTF buffer and image URIs) resolve inside the folder of the file that names
  /// them, after percent-decoding, `..` and symlinks; absolute paths and escapes are refused
  /// (Error naming the file) unless this is true (the CLI's --allow-outside-paths).
  bool allowOutsidePaths = false;
};

/// Formats importScene understands.
enum class SceneFormat { Unknown, Obj, Ply, Off, Stl, Gltf, Glb };

/// Picks the format of `name` + bytes: the extension (case-insensitive) when it is one of ours,
/// else the content (PLY/OFF/glTF/GLB magic, STL size rule, OBJ keywords). Returns Unknown when
/// neither says. Cost: looks at most at the first 4 KiB.
SceneFormat detectSceneFormat(const std::string& name, const void* data, size_t size);

/// Imports OBJ (+MTL), PLY (ASCII, binary LE/BE), OFF, STL (ASCII, binary), glTF 2.0 / GLB,
/// chosen by content and extension. Polygons are triangulated by ear clipping in their
/// best-fit plane; every triangle records the polygon it came from.
///
/// What comes back, per format:
/// - Objects: OBJ one per `o` name, or per `g` name when the file has no `o` (same name = same
///   object); glTF one per mesh instance (node), all its primitives together, in world space
///   (node matrices applied, normals by the inverse transpose, winding flipped under mirroring);
///   PLY/OFF one; STL one per `solid` (binary: one).
/// - Object::triangleFace: index of the source polygon within its object (OBJ/STL: the n-th
///   face of the object; PLY/OFF: the face element index; glTF: the triangle index within the
///   object, since glTF has only triangles).
/// - Corner normals/UVs only when the whole object has them (OBJ objects mixing corners with
///   and without vt/vn drop them with a warning; glTF primitives without NORMAL get their face
///   normal). STL facet normals are not kept.
/// - Materials: a default grey "default" material is added when a triangle has none or names
///   a missing one (a warning, not an error), so every triangleMaterial is a valid index.
/// - Textures: Texture::uri is the resolved path of a file texture (MTL map_Kd/map_Ke, glTF
///   image uri); with loadTextures the encoded bytes are in Texture::encoded too (never
///   decoded). Missing texture files are warnings.
/// - Scene::warnings lists what was tolerated: skipped points/lines (OBJ l/p, glTF modes 0-3,
///   counted), faces with fewer than 3 vertices, missing MTL files or materials.
/// Throws Error (one line, "<name>: [line N: ]problem") on malformed, truncated, empty,
/// UTF-16, or unsupported input, on out-of-range indices and non-finite coordinates, and when
/// no triangle is left. Counts in headers are checked against the bytes present before
/// anything is allocated. Only regular files are opened (the scene file, MTL libraries,
/// textures, glTF buffers and images): a FIFO or device is refused, never waited on; glTF
/// references stay inside the file's folder (ImportOptions::allowOutsidePaths). Coordinates
/// beyond 1e30 in magnitude are refused with the file and line. Cost: linear in file size (about 1 s per million OBJ triangles on
/// one core); polygons of n corners cost O(n^2) at worst, bounded (see triangulatePolygon).
Scene importScene(const std::string& path, const ImportOptions& options = {});

/// Same as importScene, from bytes in memory (not retained after the call); `name` is used in
/// messages, to pick the format by extension and to resolve relative references (with
/// readExternalFiles). Fuzz targets call this. Same errors and cost as importScene.
Scene importSceneFromMemory(const std::string& name, const void* data, size_t size,
                            const ImportOptions& options = {});

/// The built-in default scene: the Cornell box from the published Cornell measurement data
/// (units: metres, positions from the data in mm / 1000), with its camera and light (an emissive
/// material of light group "default"); source "builtin:cornell". Never throws. Cost: negligible.
Scene cornellBox();

/// Triangulates a simple polygon (possibly concave) given by 3D points, by ear clipping in the
/// plane of its Newell normal. Returns indices into `points`, 3 per triangle, n-2 triangles for
/// n >= 3 points, none for fewer. Collinear and repeated points give zero-area triangles rather
/// than blocking the clipper; polygons without a plane (all collinear) and self-intersecting
/// ones still get n-2 triangles (a fan, or the best ears available), so nothing is dropped.
/// Cost: O(n^2) for ordinary polygons; work is capped (~3e7 point tests) after which the rest
/// becomes a fan, so hostile input cannot hang.
std::vector<uint32_t> triangulatePolygon(const std::vector<glm::vec3>& points);

}  // namespace radatlas
