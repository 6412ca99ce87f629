// radatlas: mesh preparation (combinatorics first) and mesh statistics.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/common.h"
#include "radatlas/scene.h"

namespace radatlas {

/// The bounding box is that of every input vertex (all objects, referenced or not); its
/// diagonal D sets every tolerance below. weldDistance = weldTolerance * D.
/// prepareMesh refuses (Error::Input) a model whose bounding box's diagonal exceeds this many units:
/// the GPU passes and the solver work in 32-bit floats, whose squared areas overflow beyond it.
constexpr double kMaxSceneExtent = 1e9;

struct PrepareOptions {
  /// Vertices at most weldTolerance * D apart are welded (transitively, within objects and
  /// across objects; a chain of close points becomes one point). 0 welds exactly equal
  /// positions only (-0 equals 0). A welded point takes the position of its lowest-numbered
  /// input vertex (objects in order, then vertices in order). Must be finite and in [0, 0.1];
  /// otherwise Error.
  double weldTolerance = 1e-7;
  /// Drop zero-area triangles. Zero area means: two corners have the same welded point, or
  /// the triangle's smallest height (2 * area / longest edge, in double on welded positions)
  /// is at most weldDistance (exactly 0 when weldTolerance is 0). A sliver taller than that
  /// is kept. When false such triangles are kept: a repeated-point one gets its own three
  /// vertices and no neighbours.
  bool removeDegenerate = true;
  /// Drop a triangle whose set of three welded points equals that of an earlier non-zero-area
  /// triangle (either orientation); the first one (objects in order, then triangles) is kept.
  bool removeDuplicates = true;
  /// Fill PreparedMesh::cornerNormals and cornerUVs (36 bytes per triangle). False leaves them
  /// empty, for callers that need only the geometry and the source maps (buildAtlas reads
  /// neither; `radatlas atlas` prepares its mesh so).
  bool cornerAttributes = true;
};

/// Why a triangle is not in PreparedMesh::triangles.
enum class RemovalReason : uint8_t { ZeroArea, Duplicate };

struct RemovedTriangle {
  uint32_t object = 0, triangle = 0;   // index in Scene::objects and in Object::triangles
  RemovalReason reason = RemovalReason::ZeroArea;
  uint32_t twin = ~0u;                 // Duplicate: the prepared triangle it duplicates; else ~0u
};

/// The whole scene as one indexed, manifold triangle mesh. Every input triangle is either in
/// `triangles` (with its origin in triangleObject/triangleSource) or listed in `removed`.
/// Manifold: each edge has at most two triangles, consistently oriented or split apart;
/// each vertex has one fan. Non-manifold edges and vertices of the input were split by
/// duplicating vertices (never by dropping faces); T-junctions stay borders.
struct PreparedMesh {
  std::vector<glm::vec3> positions;      // after welding and manifold splitting, in order of
                                         // first use by a corner (triangle by triangle)
  std::vector<uint32_t> vertexWeld;      // per vertex: welded point id (equal id = same 3D point)
  std::vector<glm::uvec3> triangles;     // kept triangles, indices into positions
  std::vector<glm::ivec3> neighbours;    // per triangle: triangle across edge (corner k, k+1), or -1
  std::vector<uint32_t> triangleObject;  // index in Scene::objects
  std::vector<uint32_t> triangleSource;  // index in Object::triangles
  std::vector<uint32_t> triangleMaterial;  // index in Scene::materials (0 when the object has none)
  std::vector<glm::vec3> cornerNormals;  // 3 per triangle: input normals (normalised), else (or
                                         // when zero / not finite) the unit face normal; (0,0,1)
                                         // for a kept zero-area triangle
  std::vector<glm::vec2> cornerUVs;      // 3 per triangle: material UVs, else (0,0)
  std::vector<RemovedTriangle> removed;  // in input order (objects, then triangles)
  uint32_t inputTriangles = 0;           // triangles.size() + removed.size()

  /// Per object, per input triangle: its index in `triangles` (>= 0), or -1 - k when it is
  /// removed[k]. sourceToPrepared[o].size() == scene.objects[o].triangles.size().
  /// Every input triangle appears exactly once here.
  std::vector<std::vector<int32_t>> sourceToPrepared;

  // What the connectivity step met (on the welded, kept triangles, before splitting):
  size_t nonManifoldEdges = 0;     // welded edges with 3 or more triangles (extra ones cut off)
  size_t inconsistentEdges = 0;    // welded edges with exactly 2 triangles traversing it the same
                                   // way (orientation conflict) in the input
  size_t reorientedTriangles = 0;  // triangles turned over (corners 1 and 2 swapped) to face as
                                   // their neighbours across such edges, where those patches close
                                   // a surface (reversed faces of a solid: the side that makes the
                                   // enclosed volume positive), or on an open sheet where its input
                                   // normals face against its windings or, without normals, where
                                   // the reversed edges enclose the smaller side; the edges then
                                   // pair like any other. Other open sheets keep their windings.
                                   // The bake lights the side a prepared triangle faces.
  size_t inconsistentBorders = 0;  // inconsistent edges left after turning (on open sheets, or
                                   // non-orientable through them): each is two borders
  std::vector<uint8_t> turnedOver; // per triangle: 1 when turned over (reorientedTriangles of
                                   // them); empty when none is
  size_t insideOutTurned = 0;      // of reorientedTriangles, those of inside-out parts: closed,
                                   // consistently wound so as to enclose a negative volume, with
                                   // input normals mostly facing against the windings (an
                                   // exporter that flipped a mirrored part's windings only)
  size_t insideOutTurnedParts = 0; // those parts
  size_t backwardSheetsTurned = 0; // of reorientedTriangles, those of backward sheets: open, without
                                   // reversed edges, with input normals over at least half their
                                   // area mostly facing against the windings (a mirrored panel whose
                                   // exporter flipped the windings only; a single-sided car panel
                                   // was lit on its inside)
  size_t backwardSheetsTurnedParts = 0; // those sheets
  size_t insideOutParts = 0;       // inside-out parts left wound inwards (no normals against the
                                   // windings): a room seen from within, or a solid wound the
                                   // wrong way, which the bake lights on its inside
  size_t splitVertices = 0;        // vertices added by manifold splitting (positions.size() minus
                                   // the number of distinct welded points used)
  size_t openMeshRefusals = 0;     // faces OpenMesh's add_face refused and that were re-added
                                   // with duplicated vertices (0 on well-formed input)
  double boundsDiagonal = 0.0;     // D: diagonal of the bounding box of all input vertices

  /// Entries of `removed` with reason ZeroArea / Duplicate. Cost: O(removed).
  size_t zeroAreaRemoved() const;
  size_t duplicatesRemoved() const;
};

/// Welds, removes zero-area and duplicate triangles, builds half-edge connectivity with
/// OpenMesh and splits non-manifold edges and vertices into manifold pieces.
///
/// Pairing: triangles are neighbours across a welded edge only when exactly two of them use
/// it in opposite directions, or, on an edge with 3 or more triangles, greedily in input
/// order (each triangle pairs with the first later unpaired one of opposite direction; the
/// rest become borders). Then each welded point becomes one vertex per fan (corners linked
/// through paired edges), so bowties are split too. The faces are added to an OpenMesh
/// TriMesh in input order and `neighbours` is read from its half-edges; a face OpenMesh
/// refuses is re-added with duplicated vertices (never dropped). T-junctions stay borders.
///
/// Output order is deterministic: kept triangles in input order; vertices in order of first
/// use by a corner. Cost: O(n log n) in triangles (about a second per million triangles,
/// Release, one core). Throws Error on absurd options or malformed scenes (index out of
/// range, non-finite position, array sizes that disagree, material out of range).
/// Thread-safe except that OpenMesh's global omerr() stream is silenced while it runs.
PreparedMesh prepareMesh(const Scene& scene, const PrepareOptions& options = {});

/// Checks what the stages index with: every triangle's vertices lie in `positions`, and the
/// per-triangle arrays have one entry (three for corners) per triangle, with neighbours in range:
/// neighbours and triangleMaterial when `complete` (as prepareMesh fills them) or not empty,
/// cornerNormals / cornerUVs when not empty. Throws Error (Input) naming `where` and the first
/// triangle at fault. buildAtlas (complete) and bakeLightmaps call it on the mesh they are given (a
/// mesh edited after prepareMesh read memory out of bounds there). Cost: one pass over the triangles.
void checkPreparedMesh(const PreparedMesh& mesh, const std::string& where, bool complete);

/// The input triangles prepareMesh turned over (PreparedMesh::turnedOver), per object, in
/// order: what an exporter turns over too, so that the output winds as the prepared mesh does
/// (and its lightmap UVs, which follow the prepared triangles, wind as their faces). Removed
/// triangles are not listed: they keep their windings. Empty lists when none was turned.
/// Cost: O(input triangles).
std::vector<std::vector<uint32_t>> turnedInputTriangles(const PreparedMesh& mesh);

/// Turns those triangles over in `scene`: corners 1 and 2 swapped in Object::triangles,
/// cornerNormals, cornerUVs and cornerLightmapUVs, and a corner normal that points against the
/// turned face (written for the old winding) negated, as prepareMesh does in
/// PreparedMesh::cornerNormals. `turned` comes from turnedInputTriangles on a mesh prepared from
/// this scene. Cost: O(turned triangles).
void turnInputTriangles(Scene& scene, const std::vector<std::vector<uint32_t>>& turned);

/// The same on one per-corner array per object (3 entries per input triangle, such as
/// inputLightmapUVs' result), so that each value stays with its corner. Arrays of another size
/// are left alone.
template <class T>
void turnInputCorners(std::vector<std::vector<T>>& perCorner, const std::vector<std::vector<uint32_t>>& turned) {
  for (size_t o = 0; o < perCorner.size() && o < turned.size(); ++o)
    for (uint32_t t : turned[o])
      if (3 * size_t(t) + 2 < perCorner[o].size()) std::swap(perCorner[o][3 * size_t(t) + 1], perCorner[o][3 * size_t(t) + 2]);
}

/// What `radatlas info` prints. "Kept" triangles are those prepareMesh keeps with the same
/// options (welded, zero-area and duplicates removed as the options say), before splitting.
struct MeshInfo {
  size_t objects = 0, triangles = 0;     // input triangles (Scene::triangleCount())
  size_t vertices = 0;                   // input vertices (sum of Object::positions sizes)
  size_t weldedVertices = 0;             // distinct welded points among all input vertices
  size_t materials = 0;                  // Scene::materials.size()
  size_t polygonsTriangulated = 0;       // input faces with more than 3 corners: per object, the
                                         // triangleFace values shared by 2 or more triangles
  size_t components = 0;                 // edge-connected components of the prepared mesh (via
                                         // PreparedMesh::neighbours)
  size_t boundaryLoops = 0;              // closed loops of border edges of the prepared mesh
  size_t nonManifoldEdges = 0;           // welded edges with 3 or more kept triangles
  size_t nonManifoldVertices = 0;        // welded points whose kept triangles form 2 or more fans
                                         // (fan: triangles connected through welded edges at that
                                         // point, any orientation): bowties
  size_t inconsistentEdges = 0;          // welded edges with 2 kept triangles oriented the same way
  size_t reorientedTriangles = 0;        // of those triangles, the ones prepareMesh turns over
                                         // (PreparedMesh::reorientedTriangles, inside-out parts'
                                         // included)
  size_t insideOutTurnedParts = 0;       // inside-out closed parts turned over by their normals
                                         // (PreparedMesh::insideOutTurnedParts)
  size_t insideOutParts = 0;             // closed parts left wound inwards (PreparedMesh::insideOutParts)
  size_t backwardSheetsTurnedParts = 0;  // open sheets wound against their normals, turned over
                                         // (PreparedMesh::backwardSheetsTurnedParts)
  size_t degenerateTriangles = 0;        // zero area, as PrepareOptions::removeDegenerate defines
                                         // (counted whatever that option says)
  size_t duplicateTriangles = 0;         // same welded point set as an earlier non-zero-area
                                         // triangle (counted whatever removeDuplicates says)
  size_t tJunctions = 0;                 // welded points of kept triangles lying within
                                         // max(weldTolerance, 1e-6) * D of the interior of a border
                                         // edge (welded edge of exactly 1 kept triangle) that they
                                         // are not an endpoint of, and farther than that from both
                                         // endpoints; each point counted once
  size_t lights = 0;                     // Scene::lights.size()
  size_t emissiveMaterials = 0;          // materials with an emission component > 0
  glm::vec3 boundsMin{0.0f}, boundsMax{0.0f};  // of all input vertices, less Scene::origin; 0 when there are none
};

/// Computes MeshInfo (runs prepareMesh). Cost: O(n log n) in triangles. Throws as prepareMesh.
MeshInfo analyzeScene(const Scene& scene, const PrepareOptions& options = {});

}  // namespace radatlas
