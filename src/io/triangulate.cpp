// radatlas io: polygon triangulation by ear clipping in the plane of the Newell normal.
#include <algorithm>
#include <cmath>

#include "io/io_internal.h"

namespace radatlas {
namespace {

// Work bound for one polygon: ear tests cost O(n) each and a degenerate polygon can need
// O(n^2) of them. Past this many point-in-triangle tests the rest becomes a fan, so a hostile
// polygon of 100k vertices cannot hang the importer (still n-2 triangles).
constexpr size_t kMaxTests = size_t(1) << 25;

double cross2(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Corner numbers of the triangulation of the polygon given by 2D points, CCW or not.
void earClip(const std::vector<glm::dvec2>& pts, std::vector<uint32_t>& out) {
  const size_t n = pts.size();
  std::vector<uint32_t> prev(n), next(n);
  for (size_t i = 0; i < n; ++i) {
    prev[i] = uint32_t((i + n - 1) % n);
    next[i] = uint32_t((i + 1) % n);
  }
  glm::dvec2 lo = pts[0], hi = pts[0];
  for (const glm::dvec2& p : pts) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  glm::dvec2 ext = hi - lo;
  const double eps = 1e-12 * std::max(ext.x * ext.x + ext.y * ext.y, 1e-300);

  size_t tests = 0;
  auto isEar = [&](uint32_t b) {
    uint32_t a = prev[b], c = next[b];
    const glm::dvec2 &A = pts[a], &B = pts[b], &C = pts[c];
    if (cross2(A, B, C) <= eps) return false;
    for (uint32_t p = next[c]; p != a; p = next[p]) {
      ++tests;
      const glm::dvec2& P = pts[p];
      // Points coinciding with a corner (duplicated vertices, bridges) do not block the ear.
      if (P == A || P == B || P == C) continue;
      if (cross2(A, B, P) >= -eps && cross2(B, C, P) >= -eps && cross2(C, A, P) >= -eps) return false;
    }
    return true;
  };
  auto emit = [&](uint32_t b) {
    uint32_t a = prev[b], c = next[b];
    out.push_back(a);
    out.push_back(b);
    out.push_back(c);
    next[a] = c;
    prev[c] = a;
  };

  size_t remaining = n;
  uint32_t cur = 0;
  while (remaining > 3) {
    if (tests > kMaxTests) break;
    // Pass 1: a proper ear. Pass 2: a vertex with no turn (collinear or doubled), whose
    // removal cuts off a zero-area triangle. Pass 3: any convex vertex (self-intersecting
    // input). Pass 4: the current vertex, so that every polygon gets n-2 triangles.
    uint32_t found = UINT32_MAX;
    uint32_t v = cur;
    for (size_t k = 0; k < remaining && found == UINT32_MAX; ++k, v = next[v])
      if (isEar(v)) found = v;
    if (found == UINT32_MAX) {
      v = cur;
      for (size_t k = 0; k < remaining && found == UINT32_MAX; ++k, v = next[v])
        if (std::fabs(cross2(pts[prev[v]], pts[v], pts[next[v]])) <= eps) found = v;
    }
    if (found == UINT32_MAX) {
      v = cur;
      for (size_t k = 0; k < remaining && found == UINT32_MAX; ++k, v = next[v])
        if (cross2(pts[prev[v]], pts[v], pts[next[v]]) > eps) found = v;
    }
    if (found == UINT32_MAX) found = cur;
    cur = next[found];
    emit(found);
    --remaining;
  }
  // Fan over what is left (3 vertices normally; more only past the work bound).
  uint32_t a = cur, b = next[a];
  while (remaining >= 3) {
    uint32_t c = next[b];
    out.push_back(a);
    out.push_back(b);
    out.push_back(c);
    b = c;
    --remaining;
  }
}

}  // namespace

namespace io {

namespace {

template <class Vec>
void triangulate(const std::vector<Vec>& positions, const uint32_t* idx, size_t n, std::vector<uint32_t>& out) {
  if (n < 3) return;
  if (n == 3) {
    out.insert(out.end(), {0u, 1u, 2u});
    return;
  }
  // Newell normal, about the centroid for precision far from the origin.
  glm::dvec3 centre(0.0);
  for (size_t i = 0; i < n; ++i) centre += glm::dvec3(positions[idx[i]]);
  centre /= double(n);
  glm::dvec3 normal(0.0);
  for (size_t i = 0; i < n; ++i) {
    glm::dvec3 a = glm::dvec3(positions[idx[i]]) - centre;
    glm::dvec3 b = glm::dvec3(positions[idx[(i + 1) % n]]) - centre;
    normal += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  double len = glm::length(normal);
  if (!(len > 0.0) || !std::isfinite(len)) {
    // No plane (all points on a line or one point): a fan keeps the polygon's n-2 triangles.
    for (uint32_t i = 1; i + 1 < n; ++i) out.insert(out.end(), {0u, i, i + 1});
    return;
  }
  normal /= len;
  // A basis (u, v) of the plane with u x v = normal, so the polygon projects counter-clockwise.
  glm::dvec3 helper = std::fabs(normal.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  glm::dvec3 u = glm::normalize(glm::cross(helper, normal));
  glm::dvec3 v = glm::cross(normal, u);
  std::vector<glm::dvec2> pts(n);
  for (size_t i = 0; i < n; ++i) {
    glm::dvec3 p = glm::dvec3(positions[idx[i]]) - centre;
    pts[i] = glm::dvec2(glm::dot(p, u), glm::dot(p, v));
  }
  earClip(pts, out);
}

}  // namespace

void triangulateIndexed(const std::vector<glm::vec3>& positions, const uint32_t* idx, size_t n,
                        std::vector<uint32_t>& out) {
  triangulate(positions, idx, n, out);
}

void triangulateIndexed(const std::vector<glm::dvec3>& positions, const uint32_t* idx, size_t n,
                        std::vector<uint32_t>& out) {
  triangulate(positions, idx, n, out);
}

}  // namespace io

std::vector<uint32_t> triangulatePolygon(const std::vector<glm::vec3>& points) {
  std::vector<uint32_t> idx(points.size()), out;
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = uint32_t(i);
  if (points.size() >= 3) out.reserve(3 * (points.size() - 2));
  io::triangulateIndexed(points, idx.data(), idx.size(), out);
  return out;
}

}  // namespace radatlas
