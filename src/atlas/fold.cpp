// The exact fold-over test of a chart: does its UV boundary meet itself? A chart whose triangles
// all keep their orientation (measureChart: no flip) covers some point twice only where its
// boundary folds over the chart (a locally injective map of a disk with a simple boundary curve
// is injective). Validation at one density can miss such a fold when it is smaller than a
// texel, and the final atlas then has texels whose centre two triangles of one chart cover.
#include <algorithm>
#include <cmath>

#include "atlas/chart.h"

namespace radatlas::atlas {

namespace {

double cross(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }

double pointSegmentDistance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 ab = b - a;
  const double l2 = glm::dot(ab, ab);
  const double t = l2 > 0 ? std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}

/// Do segments ab and cd cross or come closer than eps?
bool segmentsMeet(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 d, double eps) {
  const double o1 = cross(b - a, c - a), o2 = cross(b - a, d - a), o3 = cross(d - c, a - c), o4 = cross(d - c, b - c);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return true;
  return std::min({pointSegmentDistance(a, c, d), pointSegmentDistance(b, c, d), pointSegmentDistance(c, a, b),
                   pointSegmentDistance(d, a, b)}) < eps;
}

}  // namespace

bool fanOverlaps(const ChartMesh& chart, std::span<const glm::dvec2> uv) {
  // Sum of the UV corner angles at each vertex. Two consecutive boundary edges (they share a
  // vertex, so the segment test below skips them as neighbours) fold over each other exactly when
  // the fan between them turns by more than a full turn; an interior fan of unflipped triangles
  // turns by a whole number of turns, and two or more is a branch point. assembly_1m had one such
  // boundary vertex (361.3 degrees) that left a texel covered twice after three repacks.
  constexpr double kTurn = 6.283185307179586;
  std::vector<double> sum(chart.pos.size(), 0.0);
  for (const glm::uvec3& t : chart.tri)
    for (int k = 0; k < 3; ++k) {
      const glm::dvec2 o = uv[t[k]], a = uv[t[(k + 1) % 3]] - o, b = uv[t[(k + 2) % 3]] - o;
      sum[t[k]] += std::abs(std::atan2(cross(a, b), glm::dot(a, b)));
    }
  for (size_t v = 0; v < sum.size(); ++v) {
    // Boundary: a full turn less a margin (1e-6 rad) for the rounding of the sum: a fan that just
    // closes on itself is split too. Interior: halfway between one turn and two.
    const bool boundary = v < chart.boundaryVertex.size() && chart.boundaryVertex[v];
    if (sum[v] > (boundary ? kTurn - 1e-6 : 1.5 * kTurn)) return true;
  }
  return false;
}

double boundaryMeetTolerance(const ChartMesh& chart, std::span<const glm::dvec2> uv, double density) {
  const double texel = 1e-3 / density;
  std::vector<double> len;
  len.reserve(chart.boundaryEdges);
  for (size_t t = 0; t < chart.tri.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (chart.adj[t][k] < 0) len.push_back(glm::length(uv[chart.tri[t][(k + 1) % 3]] - uv[chart.tri[t][k]]));
  if (len.empty()) return texel;
  std::nth_element(len.begin(), len.begin() + ptrdiff_t(len.size() / 2), len.end());
  const double median = len[len.size() / 2];
  return median > 0 ? std::min(texel, 1e-2 * median) : texel;
}

bool boundaryMeetsItself(const ChartMesh& chart, std::span<const glm::dvec2> uv, double eps) {
  if (fanOverlaps(chart, uv)) return true;
  struct Edge { uint32_t a, b; glm::dvec2 lo, hi; };
  std::vector<Edge> edges;
  edges.reserve(chart.boundaryEdges);
  glm::dvec2 lo(1e300), hi(-1e300);
  for (size_t t = 0; t < chart.tri.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      if (chart.adj[t][k] >= 0) continue;
      const uint32_t a = chart.tri[t][k], b = chart.tri[t][(k + 1) % 3];
      const glm::dvec2 p = uv[a], q = uv[b];
      edges.push_back({a, b, glm::min(p, q) - eps, glm::max(p, q) + eps});
      lo = glm::min(lo, edges.back().lo), hi = glm::max(hi, edges.back().hi);
    }
  const size_t n = edges.size();
  if (n < 3) return false;
  // Uniform grid of about n cells over the boundary's box; each edge goes into the cells its
  // (eps-grown) box covers, and pairs are tested per cell. Boundary edges are short against the
  // chart, so a cell holds a few edges and the test costs about O(n).
  const glm::dvec2 ext = glm::max(hi - lo, glm::dvec2(1e-300));
  const double cell = std::max(std::sqrt(ext.x * ext.y / double(n)), std::max(ext.x, ext.y) / 4096.0);
  const int gx = std::max(1, int(std::ceil(ext.x / cell))), gy = std::max(1, int(std::ceil(ext.y / cell)));
  std::vector<std::pair<uint32_t, uint32_t>> entries;  // (cell, edge)
  entries.reserve(2 * n);
  for (size_t e = 0; e < n; ++e) {
    const int x0 = std::min(gx - 1, int((edges[e].lo.x - lo.x) / cell)), x1 = std::min(gx - 1, int((edges[e].hi.x - lo.x) / cell));
    const int y0 = std::min(gy - 1, int((edges[e].lo.y - lo.y) / cell)), y1 = std::min(gy - 1, int((edges[e].hi.y - lo.y) / cell));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) entries.push_back({uint32_t(y * gx + x), uint32_t(e)});
  }
  std::sort(entries.begin(), entries.end());
  for (size_t i = 0; i < entries.size();) {
    size_t j = i;
    while (j < entries.size() && entries[j].first == entries[i].first) ++j;
    for (size_t p = i; p < j; ++p)
      for (size_t q = p + 1; q < j; ++q) {
        const Edge &e = edges[entries[p].second], &f = edges[entries[q].second];
        if (e.a == f.a || e.a == f.b || e.b == f.a || e.b == f.b) continue;  // neighbours along the boundary
        if (e.hi.x < f.lo.x || f.hi.x < e.lo.x || e.hi.y < f.lo.y || f.hi.y < e.lo.y) continue;
        if (segmentsMeet(uv[e.a], uv[e.b], uv[f.a], uv[f.b], eps)) return true;
      }
    i = j;
  }
  return false;
}

}  // namespace radatlas::atlas
