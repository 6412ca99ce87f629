// measure(): figures of the final atlas: utilization, overlap texels (charts never share a texel,
// so a texel covered twice is a fold inside one chart) and stretch.
#include <algorithm>
#include <cmath>
#include <limits>

#include "atlas/build.h"

namespace radatlas::atlas {

double triangleArea(const PreparedMesh& m, uint32_t t) {
  const glm::uvec3 f = m.triangles[t];
  const glm::dvec3 a(m.positions[f.x]), b(m.positions[f.y]), c(m.positions[f.z]);
  return 0.5 * glm::length(glm::cross(b - a, c - a));
}

namespace {

/// Exact CPU centre counts of one chart in a window of its own, at the evaluator's 1/65536-texel
/// snapping (at the GPU's 1/256 a sliver the packer thickened or shifted to cover a centre, by a
/// margin of 1/1024 texel, can snap to zero area), into `counts` (resized and zeroed, its
/// capacity kept between calls). The window's first texel is `origin`, an integer translation of
/// the corners, which keeps the counts and is exact in float for texel coordinates under 2^24.
/// The exact integer edge functions stay within 64 bits for windows under 4096 texels a side
/// (larger ones use 1/256).
void chartCounts(const std::vector<glm::vec2>& corners, std::vector<glm::vec2>& local, std::vector<uint32_t>& counts,
                 glm::ivec2* origin = nullptr, glm::uvec2* windowSize = nullptr) {
  glm::vec2 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
  for (const glm::vec2& p : corners) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const glm::vec2 o = glm::floor(lo);
  const glm::uvec2 size = glm::uvec2(glm::max(glm::ceil(hi - o), glm::vec2(1.0f))) + 1u;
  local.resize(corners.size());
  for (size_t i = 0; i < corners.size(); ++i) local[i] = corners[i] - o;
  if (origin) *origin = glm::ivec2(o);
  if (windowSize) *windowSize = size;
  const uint32_t bits = std::max(size.x, size.y) < 4096 ? 16 : 8;
  counts.assign(size_t(size.x) * size.y, 0);
  gpu::addTrianglesCpuWindow(local, gpu::Tile{0, 0, size.x, size.y}, gpu::Coverage::Centre, counts, bits);
}

/// Per page, every chart counted in a window of its own (chartCounts) and added at its place: the
/// page's utilization (texels covered) and overlap texels (covered twice, by one chart or two) at
/// the same snapping as the evaluator's (a whole 32768-texel page cannot be rasterised at 1/65536
/// in 64 bits; at 1/256 the report counted 0.010 of a page of needles the evaluator found 0.132
/// of). Two bits per page texel (covered, covered twice) instead of a count: a 4096^2 page takes
/// 4 MiB, not 64. The same windows give each chart's own centre count (chartsWithoutCentre,
/// chartsUnderMinimum).
void countTexels(const Placed& placed, uint32_t minTexels, Atlas& atlas) {
  size_t usedTexels = 0;
  std::vector<uint32_t> own;
  std::vector<glm::vec2> local;
  const int64_t W = atlas.width, H = atlas.height;
  std::vector<uint64_t> covered, twice;
  for (uint32_t p = 0; p < atlas.pages; ++p) {
    bool any = false;
    for (size_t c = 0; c < placed.chartCorners.size(); ++c) {
      const std::vector<glm::vec2>& corners = placed.chartCorners[c];
      if (placed.chartPage[c] != p || corners.empty()) continue;
      if (!any) {
        covered.assign((size_t(W) * size_t(H) + 63) / 64, 0);
        twice.assign(covered.size(), 0);
        any = true;
      }
      glm::ivec2 o;
      glm::uvec2 size;
      chartCounts(corners, local, own, &o, &size);
      size_t n = 0;
      for (int64_t j = 0; j < int64_t(size.y); ++j)
        for (int64_t i = 0; i < int64_t(size.x); ++i) {
          const uint32_t v = own[size_t(j) * size.x + size_t(i)];
          if (v == 0) continue;
          ++n;
          const int64_t x = o.x + i, y = o.y + j;
          if (x < 0 || x >= W || y < 0 || y >= H) continue;
          const size_t t = size_t(y) * size_t(W) + size_t(x);
          const uint64_t bit = uint64_t(1) << (t & 63);
          uint64_t& cw = covered[t >> 6];
          uint64_t& tw = twice[t >> 6];
          if (cw & bit) {
            if (!(tw & bit)) tw |= bit, ++atlas.report.overlapTexels;
          } else {
            cw |= bit, ++usedTexels;
            if (v > 1) tw |= bit, ++atlas.report.overlapTexels;
          }
        }
      atlas.report.chartsWithoutCentre += n == 0;
      atlas.report.chartsUnderMinimum += n < minTexels;
    }
  }
  atlas.report.utilization = double(usedTexels) / (double(W) * double(H) * double(atlas.pages));
}

/// L2 and Linf stretch of the final UVs, normalised so that the UV area equals the 3D area.
void stretch(const PreparedMesh& mesh, const std::vector<glm::vec2>& allUV, Atlas& atlas) {
  const size_t nt = mesh.triangles.size();
  double a3Sum = 0, auvSum = 0, l2 = 0;
  std::vector<double> s1s(nt, 0), s2s(nt, 0), a3s(nt, 0);
  const glm::dvec2 texel(atlas.width, atlas.height);
  for (size_t t = 0; t < nt; ++t) {
    const glm::uvec3 f = mesh.triangles[t];
    const glm::dvec2 q0 = glm::dvec2(allUV[3 * t]) * texel, q1 = glm::dvec2(allUV[3 * t + 1]) * texel,
                     q2 = glm::dvec2(allUV[3 * t + 2]) * texel;
    double s1, s2, det;
    triangleSingularValues(glm::dvec3(mesh.positions[f.x]), glm::dvec3(mesh.positions[f.y]),
                           glm::dvec3(mesh.positions[f.z]), q0, q1, q2, s1, s2, det);
    if (det == 0) continue;
    a3s[t] = triangleArea(mesh, uint32_t(t));
    s1s[t] = s1, s2s[t] = s2;
    a3Sum += a3s[t];
    auvSum += std::abs(det) * a3s[t];
  }
  const double k2 = auvSum > 0 ? a3Sum / auvSum : 1.0, k = std::sqrt(k2);
  double linf = 0;
  for (size_t t = 0; t < nt; ++t) {
    if (a3s[t] == 0) continue;
    l2 += a3s[t] * 0.5 * (s1s[t] * s1s[t] + s2s[t] * s2s[t]) * k2;
    if (a3s[t] >= 1e-6 * a3Sum) linf = std::max(linf, s1s[t] * k);
  }
  atlas.report.l2Stretch = a3Sum > 0 ? std::sqrt(l2 / a3Sum) : 1.0;
  atlas.report.linfStretch = a3Sum > 0 ? linf : 1.0;
}

}  // namespace

std::vector<size_t> foldedCharts(const std::vector<std::vector<glm::vec2>>& chartCorners) {
  std::vector<size_t> out;
  std::vector<glm::vec2> local;
  std::vector<uint32_t> counts;
  for (size_t c = 0; c < chartCorners.size(); ++c) {
    if (chartCorners[c].size() < 6) continue;
    chartCounts(chartCorners[c], local, counts);
    if (std::any_of(counts.begin(), counts.end(), [](uint32_t v) { return v > 1; })) out.push_back(c);
  }
  return out;
}

void measure(const PreparedMesh& mesh, const std::vector<glm::vec2>& allUV, const Placed& placed, uint32_t minTexels,
             Atlas& atlas) {
  countTexels(placed, minTexels, atlas);
  stretch(mesh, allUV, atlas);
}

}  // namespace radatlas::atlas
