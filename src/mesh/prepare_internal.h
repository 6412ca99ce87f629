// Internal to the mesh stage: the welded classification shared by prepareMesh and analyzeScene.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/mesh.h"

namespace radatlas::mesh_detail {

/// The scene's triangles after welding, before connectivity: one entry per input triangle in
/// global order (objects in order, then triangles).
struct Welded {
  std::vector<uint32_t> objectVertexOffset;    // per object: first global vertex index
  std::vector<uint32_t> objectTriangleOffset;  // per object + 1: first global triangle index
  std::vector<uint32_t> weldOf;                // per global input vertex: welded point id
  std::vector<glm::vec3> weldPosition;         // per welded point
  std::vector<glm::uvec3> tri;                 // per global triangle: welded point ids
  std::vector<uint8_t> zeroArea;               // per global triangle: 1 when zero area
  std::vector<uint32_t> duplicateOf;           // per global triangle: global index of the first
                                               // triangle with the same point set, or ~0u
  glm::vec3 boundsMin{0.0f}, boundsMax{0.0f};
  double diagonal = 0.0;
  double weldDistance = 0.0;
};

/// Validates the scene and options (throws Error) and welds / classifies every triangle.
Welded weld(const Scene& scene, const PrepareOptions& options);

/// Extra counts that only analyzeScene needs, computed on the kept welded triangles.
struct KeptStats {
  size_t nonManifoldVertices = 0;
  size_t tJunctions = 0;
};

/// prepareMesh, also returning the welded classification and (when `stats` is not null) the
/// counts analyzeScene reports.
PreparedMesh prepare(const Scene& scene, const PrepareOptions& options, Welded* weldedOut,
                     KeptStats* stats);

/// Union-find with union by smaller index (so the root of a set is its smallest member) and
/// path halving; deterministic whatever the order of unions.
class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) {
    for (size_t i = 0; i < n; ++i) parent_[i] = uint32_t(i);
  }
  uint32_t find(uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  bool unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (a < b) parent_[b] = a; else parent_[a] = b;
    return true;
  }

 private:
  std::vector<uint32_t> parent_;
};

/// Per kept triangle `tri[i]` (on welded points, scene triangle keptGlobal[i]): the cosine between
/// its winding normal and the mean of its input corner normals, 0 where its object has none or
/// they cancel (reversedFaceTurns' `facing`). Cost: O(triangles).
std::vector<float> inputFacing(const Scene& scene, const Welded& w, const std::vector<glm::uvec3>& tri,
                               const std::vector<uint32_t>& keptGlobal);

/// Reversed faces: an edge that exactly two triangles traverse the same way cannot pair them.
/// `tri` are the kept triangles on welded points (`points`), `mate` the pairing of their
/// half-edges 3 t + k (edge from corner k to k + 1; ~0u: unpaired), `conflicts` the unpaired
/// same-way edges as pairs of half-edges. Where the patches of paired triangles joined by
/// conflicts close a surface and agree on one orientation, the patches of the smaller area are to
/// be turned over, so that every such edge pairs and the bake lights the side their neighbours
/// face: the side that makes the enclosed volume positive (where it is too small to tell, the
/// smaller area). Open surfaces keep their windings unless the input normals tell their front
/// (`facing`, per triangle or empty: the cosine between the triangle's winding normal and its
/// input corner normals' mean, 0: no normals; a side whose normals mostly face against its
/// windings, beside one whose normals face with them, turns) or, without normals, the reversed
/// edges make up most of the smaller side's border (pieces of one sheet wound the other way).
/// A closed patch without conflicts whose windings enclose a negative volume (an inside-out part)
/// turns over where its normals mostly face against its windings, else is counted and left (a room
/// seen from within is wound so too).
struct PartTurns {
  std::vector<uint8_t> turn;        // per triangle, 1: turn it over; empty when none turns
  size_t insideOutTurned = 0;       // triangles of inside-out parts turned over by their normals
  size_t insideOutTurnedParts = 0;  // those parts
  size_t insideOutParts = 0;        // inside-out parts left as they are (no normals against them)
  size_t backwardSheetsTurned = 0;      // triangles of open sheets wound against their normals, turned over
  size_t backwardSheetsTurnedParts = 0; // those sheets
};
/// Cost: O(n log n) in triangles (union-find, the conflicts sorted).
PartTurns reversedFaceTurns(const std::vector<glm::uvec3>& tri, const std::vector<glm::vec3>& points,
                            const std::vector<uint32_t>& mate, const std::vector<uint32_t>& conflicts,
                            const std::vector<float>& facing);

}  // namespace radatlas::mesh_detail
