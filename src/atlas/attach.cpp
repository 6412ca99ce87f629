// attachZeroArea(): removed zero-area triangles that lie along an edge of the prepared mesh take
// the UVs of that edge (a UV segment on a chart's own edge), instead of a point of their own.
// A point is a chart of its own for an evaluator that joins triangles by shared edges and UVs
// (atlas-metrics): a chart with no texel centre, i.e. no lightmap sample. On the edge it joins
// the chart there, covers no texel centre (zero UV area) and touches only texels that chart
// already touches, so it adds no conflict, bleed or fold.
#include <algorithm>
#include <numeric>

#include "atlas/build.h"

namespace radatlas::atlas {

namespace {

bool lessPos(const glm::vec3& a, const glm::vec3& b) {
  return a.x < b.x || (a.x == b.x && (a.y < b.y || (a.y == b.y && a.z < b.z)));
}

}  // namespace

std::vector<EdgeAttachment> attachableZeroArea(const Scene& scene, const PreparedMesh& pm) {
  std::vector<EdgeAttachment> out;
  std::vector<uint32_t> candidates;
  for (size_t r = 0; r < pm.removed.size(); ++r)
    if (pm.removed[r].reason == RemovalReason::ZeroArea) candidates.push_back(uint32_t(r));
  if (candidates.empty()) return out;  // the edge table below costs O(triangles): only when needed

  // Position classes: prepared vertices at exactly the same point share one (manifold splitting
  // duplicates vertices, and the evaluator welds them again).
  const size_t nv = pm.positions.size();
  std::vector<uint32_t> byPos(nv);
  std::iota(byPos.begin(), byPos.end(), 0u);
  std::sort(byPos.begin(), byPos.end(), [&](uint32_t a, uint32_t b) {
    return lessPos(pm.positions[a], pm.positions[b]) || (pm.positions[a] == pm.positions[b] && a < b);
  });
  std::vector<uint32_t> cls(nv, 0);
  for (size_t i = 1; i < nv; ++i)
    cls[byPos[i]] = cls[byPos[i - 1]] + (pm.positions[byPos[i]] != pm.positions[byPos[i - 1]]);
  auto classOf = [&](const glm::vec3& p) -> int64_t {
    auto it = std::lower_bound(byPos.begin(), byPos.end(), p,
                               [&](uint32_t v, const glm::vec3& q) { return lessPos(pm.positions[v], q); });
    return it != byPos.end() && pm.positions[*it] == p ? int64_t(cls[*it]) : -1;
  };

  // Edges of prepared triangles by the classes of their ends, lower class first, with the corner
  // (3 t + k) at each end; sorted so that the first match is the same on every run.
  struct Edge { uint32_t lo, hi, cornerLo, cornerHi; };
  std::vector<Edge> edges;
  edges.reserve(pm.triangles.size() * 3);
  for (size_t t = 0; t < pm.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t ca = 3 * uint32_t(t) + uint32_t(k), cb = 3 * uint32_t(t) + uint32_t((k + 1) % 3);
      const uint32_t a = cls[pm.triangles[t][k]], b = cls[pm.triangles[t][(k + 1) % 3]];
      if (a == b) continue;
      edges.push_back(a < b ? Edge{a, b, ca, cb} : Edge{b, a, cb, ca});
    }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.cornerLo < y.cornerLo;
  });

  for (uint32_t r : candidates) {
    const RemovedTriangle& rt = pm.removed[r];
    glm::vec3 p[3];
    if (!removedCorners(scene, rt, p)) continue;
    const int64_t c[3] = {classOf(p[0]), classOf(p[1]), classOf(p[2])};
    for (int k = 0; k < 3; ++k) {
      const int j = (k + 1) % 3, o = (k + 2) % 3;
      if (c[k] < 0 || c[j] < 0 || c[k] == c[j]) continue;
      const uint32_t lo = uint32_t(std::min(c[k], c[j])), hi = uint32_t(std::max(c[k], c[j]));
      auto it = std::lower_bound(edges.begin(), edges.end(), std::pair<uint32_t, uint32_t>(lo, hi),
                                 [](const Edge& e, const std::pair<uint32_t, uint32_t>& q) {
                                   return e.lo != q.first ? e.lo < q.first : e.hi < q.second;
                                 });
      if (it == edges.end() || it->lo != lo || it->hi != hi) continue;
      EdgeAttachment a;
      a.removed = r;
      a.corner[k] = uint32_t(c[k]) == it->lo ? it->cornerLo : it->cornerHi;
      a.corner[j] = uint32_t(c[j]) == it->lo ? it->cornerLo : it->cornerHi;
      // The third corner copies the nearer end: the UV triangle is then a segment of the edge
      // (exactly zero area), never a sliver beside it that could cover a centre twice.
      const bool nearK = glm::distance(p[o], p[k]) <= glm::distance(p[o], p[j]);
      a.corner[o] = nearK ? a.corner[k] : a.corner[j];
      out.push_back(a);
      break;
    }
  }
  return out;
}

void attachZeroArea(const std::vector<EdgeAttachment>& attached, const PreparedMesh& pm, Atlas& atlas) {
  for (const EdgeAttachment& a : attached) {
    if (atlas.removedHasChart[a.removed] == 1) continue;  // it got a chart of its own (augment)
    for (int k = 0; k < 3; ++k) atlas.removedUV[3 * a.removed + k] = atlas.cornerUV[a.corner[k]];
    atlas.removedPage[a.removed] = atlas.trianglePage[a.corner[0] / 3];
    atlas.removedHasChart[a.removed] = 2;
    ++atlas.report.zeroAreaOnEdges;
  }
  for (size_t r = 0; r < pm.removed.size(); ++r)
    atlas.report.zeroAreaPoints += pm.removed[r].reason == RemovalReason::ZeroArea && atlas.removedHasChart[r] == 0;
}

}  // namespace radatlas::atlas
