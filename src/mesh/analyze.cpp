// analyzeScene: the counts of `radatlas info`, exactly as MeshInfo defines them.
#include <algorithm>

#include "mesh/prepare_internal.h"

namespace radatlas {

namespace {

size_t countComponents(const PreparedMesh& pm) {
  mesh_detail::UnionFind uf(pm.triangles.size());
  for (size_t i = 0; i < pm.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (pm.neighbours[i][k] >= 0) uf.unite(uint32_t(i), uint32_t(pm.neighbours[i][k]));
  size_t n = 0;
  for (size_t i = 0; i < pm.triangles.size(); ++i)
    if (uf.find(uint32_t(i)) == i) ++n;
  return n;
}

// Border half-edges chained head to tail. The prepared mesh is manifold, so each vertex starts
// at most one border half-edge; the walk still terminates on anything else.
size_t countBoundaryLoops(const PreparedMesh& pm) {
  const size_t nv = pm.positions.size();
  std::vector<uint32_t> start(nv + 1, 0);
  for (size_t i = 0; i < pm.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (pm.neighbours[i][k] < 0) ++start[pm.triangles[i][k] + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1), toVertex(start[nv]);
  for (size_t i = 0; i < pm.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (pm.neighbours[i][k] < 0) toVertex[fill[pm.triangles[i][k]]++] = pm.triangles[i][(k + 1) % 3];
  std::vector<uint32_t> next(start.begin(), start.end() - 1);  // first unvisited per vertex
  size_t loops = 0;
  for (uint32_t v = 0; v < nv; ++v) {
    while (next[v] < start[v + 1]) {
      ++loops;
      uint32_t u = v;
      while (next[u] < start[u + 1]) u = toVertex[next[u]++];
    }
  }
  return loops;
}

}  // namespace

MeshInfo analyzeScene(const Scene& scene, const PrepareOptions& options) {
  mesh_detail::Welded w;
  mesh_detail::KeptStats stats;
  const PreparedMesh pm = mesh_detail::prepare(scene, options, &w, &stats);
  MeshInfo info;
  info.objects = scene.objects.size();
  info.triangles = scene.triangleCount();
  for (const Object& o : scene.objects) info.vertices += o.positions.size();
  info.weldedVertices = w.weldPosition.size();
  info.materials = scene.materials.size();
  for (const Object& o : scene.objects) {
    std::vector<uint32_t> faces = o.triangleFace;
    std::sort(faces.begin(), faces.end());
    for (size_t i = 0; i < faces.size();) {
      size_t j = i;
      while (j < faces.size() && faces[j] == faces[i]) ++j;
      if (j - i > 1) ++info.polygonsTriangulated;
      i = j;
    }
  }
  info.components = countComponents(pm);
  info.boundaryLoops = countBoundaryLoops(pm);
  info.nonManifoldEdges = pm.nonManifoldEdges;
  info.nonManifoldVertices = stats.nonManifoldVertices;
  info.inconsistentEdges = pm.inconsistentEdges;
  info.reorientedTriangles = pm.reorientedTriangles;
  info.insideOutTurnedParts = pm.insideOutTurnedParts;
  info.insideOutParts = pm.insideOutParts;
  info.backwardSheetsTurnedParts = pm.backwardSheetsTurnedParts;
  info.degenerateTriangles = size_t(std::count(w.zeroArea.begin(), w.zeroArea.end(), uint8_t(1)));
  info.duplicateTriangles = size_t(std::count_if(w.duplicateOf.begin(), w.duplicateOf.end(),
                                                 [](uint32_t d) { return d != ~0u; }));
  info.tJunctions = stats.tJunctions;
  info.lights = scene.lights.size();
  for (const Material& m : scene.materials)
    if (m.emission.x > 0.0f || m.emission.y > 0.0f || m.emission.z > 0.0f) ++info.emissiveMaterials;
  info.boundsMin = w.boundsMin;
  info.boundsMax = w.boundsMax;
  return info;
}

}  // namespace radatlas
