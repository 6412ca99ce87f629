// Initial charts (combinatorial components cut at creases), chart meshes and the paper's
// two-seed split.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <tuple>

#include "atlas/chart.h"

namespace radatlas::atlas {

namespace {

struct DisjointSets {
  std::vector<uint32_t> parent;
  explicit DisjointSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a == b) return;
    // The smaller id becomes the root so that roots are deterministic.
    if (a < b) parent[b] = a; else parent[a] = b;
  }
};

glm::dvec3 faceNormal(const PreparedMesh& m, uint32_t t) {
  const glm::uvec3 f = m.triangles[t];
  const glm::dvec3 a(m.positions[f.x]), b(m.positions[f.y]), c(m.positions[f.z]);
  return glm::cross(b - a, c - a);
}

}  // namespace

uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::vector<std::vector<uint32_t>> initialCharts(const PreparedMesh& mesh, float creaseDegrees, bool splitMaterials) {
  const size_t n = mesh.triangles.size();
  std::vector<glm::dvec3> normals(n);
  for (size_t t = 0; t < n; ++t) {
    const glm::dvec3 nn = faceNormal(mesh, uint32_t(t));
    const double l = glm::length(nn);
    normals[t] = l > 0 ? nn / l : glm::dvec3(0.0);
  }
  const bool cut = creaseDegrees < 180.0f;
  const double cosCrease = std::cos(double(creaseDegrees) * 3.14159265358979323846 / 180.0);
  DisjointSets sets(n);
  for (size_t t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) {
      const int o = t < mesh.neighbours.size() ? mesh.neighbours[t][k] : -1;
      if (o < 0 || size_t(o) >= n || size_t(o) == t) continue;
      if (cut && glm::dot(normals[t], normals[size_t(o)]) < cosCrease) continue;
      if (splitMaterials && t < mesh.triangleMaterial.size() && size_t(o) < mesh.triangleMaterial.size() &&
          mesh.triangleMaterial[t] != mesh.triangleMaterial[size_t(o)])
        continue;
      sets.unite(uint32_t(t), uint32_t(o));
    }
  }
  // Roots are the smallest member, so iterating triangles in order creates charts ordered by
  // their smallest triangle.
  std::vector<uint32_t> chartOfRoot(n, ~0u);
  std::vector<std::vector<uint32_t>> charts;
  for (size_t t = 0; t < n; ++t) {
    const uint32_t r = sets.find(uint32_t(t));
    if (chartOfRoot[r] == ~0u) {
      chartOfRoot[r] = uint32_t(charts.size());
      charts.emplace_back();
    }
    charts[chartOfRoot[r]].push_back(uint32_t(t));
  }
  return charts;
}

ChartMesh extractChart(const PreparedMesh& mesh, std::span<const uint32_t> triangles) {
  ChartMesh c;
  c.triangles.assign(triangles.begin(), triangles.end());
  const size_t nt = c.triangles.size();
  // Local vertex ids in the order of the global ones (the pins and every later tie-break follow
  // that order). An open-addressing table of the chart's own size (global id -> local id) finds
  // each vertex once instead of sorting every corner and searching for it, and keeps nothing
  // sized by the whole mesh between calls.
  size_t cap = 16;
  while (cap < nt * 6) cap <<= 1;  // under half full: at most 3 nt vertices
  const size_t mask = cap - 1;
  std::vector<uint32_t> key(cap, ~0u), val(cap, 0);
  auto slot = [&](uint32_t g) {
    size_t h = size_t((uint64_t(g) * 0x9e3779b97f4a7c15ull) >> 32) & mask;
    while (key[h] != ~0u && key[h] != g) h = (h + 1) & mask;
    return h;
  };
  c.vertices.reserve(nt);
  for (uint32_t t : c.triangles) {
    const glm::uvec3 f = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const size_t h = slot(f[k]);
      if (key[h] == ~0u) key[h] = f[k], c.vertices.push_back(f[k]);
    }
  }
  std::sort(c.vertices.begin(), c.vertices.end());
  const size_t nv = c.vertices.size();
  for (size_t v = 0; v < nv; ++v) val[slot(c.vertices[v])] = uint32_t(v);
  c.tri.resize(nt);
  for (size_t i = 0; i < nt; ++i) {
    const glm::uvec3 f = mesh.triangles[c.triangles[i]];
    c.tri[i] = glm::uvec3(val[slot(f.x)], val[slot(f.y)], val[slot(f.z)]);
  }
  c.pos.resize(nv);
  for (size_t v = 0; v < nv; ++v) c.pos[v] = glm::dvec3(mesh.positions[c.vertices[v]]);

  // Half-edges keyed by their unordered vertex pair; an edge is interior when exactly two
  // half-edges of opposite direction share it. Ordered by (lo, hi, tri, k): bucketed by lo
  // (counting sort), then each bucket (the few edges of one vertex) by (hi, tri, k).
  struct HalfEdge { uint32_t lo, hi, tri; uint8_t k; bool forward; };
  std::vector<uint32_t> first(nv + 1, 0);
  for (size_t i = 0; i < nt; ++i)
    for (int k = 0; k < 3; ++k) ++first[std::min(c.tri[i][k], c.tri[i][(k + 1) % 3]) + 1];
  for (size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
  std::vector<HalfEdge> he(nt * 3);
  {
    std::vector<uint32_t> fill(first.begin(), first.end() - 1);
    for (size_t i = 0; i < nt; ++i)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = c.tri[i][k], b = c.tri[i][(k + 1) % 3];
        he[fill[std::min(a, b)]++] = {std::min(a, b), std::max(a, b), uint32_t(i), uint8_t(k), a < b};
      }
  }
  for (size_t v = 0; v < nv; ++v)
    std::sort(he.begin() + first[v], he.begin() + first[v + 1], [](const HalfEdge& x, const HalfEdge& y) {
      return std::tie(x.hi, x.tri, x.k) < std::tie(y.hi, y.tri, y.k);
    });
  c.adj.assign(nt, glm::ivec3(-1));
  c.boundaryVertex.assign(nv, 0);
  for (size_t i = 0; i < he.size();) {
    size_t j = i + 1;
    while (j < he.size() && he[j].lo == he[i].lo && he[j].hi == he[i].hi) ++j;
    if (j - i == 2 && he[i].forward != he[i + 1].forward && he[i].lo != he[i].hi) {
      c.adj[he[i].tri][he[i].k] = int(he[i + 1].tri);
      c.adj[he[i + 1].tri][he[i + 1].k] = int(he[i].tri);
    } else {
      for (size_t q = i; q < j; ++q) ++c.boundaryEdges;
      c.boundaryVertex[he[i].lo] = c.boundaryVertex[he[i].hi] = 1;
    }
    i = j;
  }
  return c;
}

namespace {

/// The chart's vertex graph in CSR form (each triangle edge listed from both ends).
void vertexGraph(const ChartMesh& c, std::vector<uint32_t>& start, std::vector<uint32_t>& nbr) {
  const size_t nv = c.pos.size();
  start.assign(nv + 1, 0);
  for (const glm::uvec3& f : c.tri)
    for (int k = 0; k < 3; ++k) start[f[k] + 1] += 2;
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  nbr.resize(start[nv]);
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (const glm::uvec3& f : c.tri)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = f[k], b = f[(k + 1) % 3], o = f[(k + 2) % 3];
      nbr[fill[a]++] = b;
      nbr[fill[a]++] = o;
    }
}

/// Dijkstra over the chart's edges weighted by 3D length, from several sources, over the vertices
/// with allowed[v] (all when empty); pred[v] is the vertex it was reached from (~0u for a source or
/// an unreached vertex).
std::vector<double> edgeDistances(const ChartMesh& c, const std::vector<uint32_t>& start, const std::vector<uint32_t>& nbr,
                                  const std::vector<uint32_t>& sources, const std::vector<uint8_t>& allowed = {},
                                  std::vector<uint32_t>* pred = nullptr) {
  std::vector<double> d(c.pos.size(), std::numeric_limits<double>::infinity());
  if (pred) pred->assign(c.pos.size(), ~0u);
  using Item = std::pair<double, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  for (uint32_t s : sources)
    if (allowed.empty() || allowed[s]) d[s] = 0, q.push({0.0, s});
  while (!q.empty()) {
    const auto [dv, v] = q.top();
    q.pop();
    if (dv > d[v]) continue;
    for (uint32_t e = start[v]; e < start[v + 1]; ++e) {
      const uint32_t w = nbr[e];
      if (!allowed.empty() && !allowed[w]) continue;
      const double nd = dv + glm::length(c.pos[w] - c.pos[v]);
      if (nd < d[w]) {
        d[w] = nd;
        if (pred) (*pred)[w] = v;
        q.push({nd, w});
      }
    }
  }
  return d;
}

/// Boundary edges of a chart (local vertex pairs, lo < hi), sorted.
std::vector<std::pair<uint32_t, uint32_t>> boundaryEdgeList(const ChartMesh& c) {
  std::vector<std::pair<uint32_t, uint32_t>> e;
  for (size_t t = 0; t < c.tri.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (c.adj[t][k] < 0) {
        const uint32_t a = c.tri[t][k], b = c.tri[t][(k + 1) % 3];
        e.push_back({std::min(a, b), std::max(a, b)});
      }
  std::sort(e.begin(), e.end());
  return e;
}

// Marks in `seen` the local triangles edge-connected to triangle 0; returns how many (0 for an
// empty chart).
size_t componentOfFirst(const ChartMesh& c, std::vector<uint8_t>& seen) {
  const size_t nt = c.tri.size();
  seen.assign(nt, 0);
  if (nt == 0) return 0;
  std::vector<uint32_t> stack{0};
  seen[0] = 1;
  size_t count = 1;
  while (!stack.empty()) {
    const uint32_t t = stack.back();
    stack.pop_back();
    for (int k = 0; k < 3; ++k) {
      const int o = c.adj[t][k];
      if (o >= 0 && !seen[size_t(o)]) seen[size_t(o)] = 1, ++count, stack.push_back(uint32_t(o));
    }
  }
  return count;
}

bool edgeConnected(const ChartMesh& c) {
  std::vector<uint8_t> seen;
  return !c.tri.empty() && componentOfFirst(c, seen) == c.tri.size();
}

/// Boundary loop label per local vertex (0: interior, 1.. loops), or an empty vector when the
/// boundary is not a set of simple loops (a boundary edge listed twice, or a boundary vertex with
/// other than two boundary edges). `loops` gets their number.
std::vector<uint32_t> boundaryLoopLabels(const ChartMesh& c, size_t& loops) {
  loops = 0;
  const auto e = boundaryEdgeList(c);
  for (size_t i = 1; i < e.size(); ++i)
    if (e[i] == e[i - 1]) return {};
  std::vector<uint32_t> degree(c.pos.size(), 0);
  for (const auto& [a, b] : e) ++degree[a], ++degree[b];
  for (uint32_t dg : degree)
    if (dg != 0 && dg != 2) return {};
  DisjointSets sets(c.pos.size());
  for (const auto& [a, b] : e) sets.unite(a, b);
  std::vector<uint32_t> label(c.pos.size(), 0), ofRoot(c.pos.size(), 0);
  for (size_t v = 0; v < c.pos.size(); ++v) {
    if (!degree[v]) continue;
    const uint32_t r = sets.find(uint32_t(v));
    if (!ofRoot[r]) ofRoot[r] = uint32_t(++loops);
    label[v] = ofRoot[r];
  }
  return label;
}

uint32_t farthest(const std::vector<double>& d) {
  uint32_t best = 0;
  double bd = -1;
  for (size_t v = 0; v < d.size(); ++v)
    if (std::isfinite(d[v]) && d[v] > bd) bd = d[v], best = uint32_t(v);
  return best;
}

/// Straightens the border between the two regions (1, 2) of a split: a triangle with more edge
/// neighbours across the border than in its own region (a tooth of the flood's front, which on a
/// regular triangulation zigzags one triangle deep) moves across, in triangle order, pass after
/// pass until none does. Each move shortens the border by at least one edge, so it ends; the moved
/// triangle had at most one neighbour in its region (a leaf of its dual graph), so no region loses
/// its edge-connectivity, and the seeds stay, so neither empties. Teeth cost the packer: the
/// gutter is dilated round every one (bear at 2048^2: utilization 0.7214 -> 0.7354; docs/ATLAS.md).
void smoothSplit(const ChartMesh& c, std::vector<uint8_t>& region, size_t tA, size_t tB) {
  const size_t nt = c.tri.size();
  for (bool moved = true; moved;) {
    moved = false;
    for (size_t t = 0; t < nt; ++t) {
      if (t == tA || t == tB) continue;
      int own = 0, across = 0;
      for (int e = 0; e < 3; ++e)
        if (const int o = c.adj[t][e]; o >= 0) (region[size_t(o)] == region[t] ? own : across) += 1;
      if (across > own) region[t] = uint8_t(3 - region[t]), moved = true;
    }
  }
}

/// The split along creases: zones are the parts of the chart that edges with a dihedral angle of
/// at least creaseDegrees bound (found through the other edges); two regions grow from the zones
/// of tA and tB over zone adjacency, a zone going whole to the region that reaches it nearer its
/// seed (keyA, keyB: per-triangle distances to the seeds). Fills region (1 = A, 2 = B) and returns
/// true when the chart has several zones, the seeds lie in different ones, and the smaller region
/// holds at least kCreaseSplitMinShare of the area; else leaves region alone and returns false.
/// With averageTwo, zones must average two triangles or more (at a small angle nearly every edge
/// of a smooth organic chart is a "crease": such a chart is left to the two-seed split).
constexpr double kCreaseSplitMinShare = 0.1;
/// The second level of zones: planar facets (triangulated quads and polygons of CAD and furniture
/// models), whose diagonals a split should not cut: a curved panel of long quad strips splits into
/// strips (rectangles), not along the seeds' bisector into long triangles.
constexpr double kPlanarDegrees = 0.5;
bool creaseZoneSplit(const ChartMesh& c, double creaseDegrees, bool averageTwo, size_t tA, size_t tB,
                     const std::vector<double>& keyA, const std::vector<double>& keyB, std::vector<uint8_t>& region) {
  if (!(creaseDegrees < 180.0)) return false;
  const size_t nt = c.tri.size();
  const double cosCrease = std::cos(creaseDegrees * 3.14159265358979323846 / 180.0);
  std::vector<glm::dvec3> normal(nt);
  std::vector<double> area(nt);
  for (size_t t = 0; t < nt; ++t) {
    const glm::dvec3 n = glm::cross(c.pos[c.tri[t].y] - c.pos[c.tri[t].x], c.pos[c.tri[t].z] - c.pos[c.tri[t].x]);
    const double l = glm::length(n);
    area[t] = 0.5 * l;
    normal[t] = l > 0 ? n / l : glm::dvec3(0.0);
  }
  auto crease = [&](size_t t, size_t o) { return glm::dot(normal[t], normal[o]) < cosCrease; };
  // Zones by flood fill over the edges that are not creases (a degenerate triangle's zero normal
  // makes every edge of it a crease: it is a zone of its own, joined to a region below).
  std::vector<uint32_t> zone(nt, ~0u);
  uint32_t nz = 0;
  std::vector<uint32_t> stack;
  for (size_t t0 = 0; t0 < nt; ++t0) {
    if (zone[t0] != ~0u) continue;
    zone[t0] = nz;
    stack.assign(1, uint32_t(t0));
    while (!stack.empty()) {
      const uint32_t t = stack.back();
      stack.pop_back();
      for (int e = 0; e < 3; ++e) {
        const int o = c.adj[t][e];
        if (o >= 0 && zone[size_t(o)] == ~0u && !crease(t, size_t(o))) zone[size_t(o)] = nz, stack.push_back(uint32_t(o));
      }
    }
    ++nz;
  }
  if (nz < 2 || (averageTwo && 2 * size_t(nz) > nt) || zone[tA] == zone[tB]) return false;
  // Per zone: its area, the nearest distance to each seed, and its neighbour zones.
  std::vector<double> zArea(nz, 0.0), zA(nz, std::numeric_limits<double>::infinity()), zB = zA;
  std::vector<std::vector<uint32_t>> zNbr(nz);
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t z = zone[t];
    zArea[z] += area[t];
    zA[z] = std::min(zA[z], keyA[t]);
    zB[z] = std::min(zB[z], keyB[t]);
    for (int e = 0; e < 3; ++e)
      if (const int o = c.adj[t][e]; o >= 0 && zone[size_t(o)] != z) zNbr[z].push_back(zone[size_t(o)]);
  }
  for (auto& nb : zNbr) {
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
  }
  using Item = std::tuple<double, uint8_t, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  std::vector<uint8_t> zr(nz, 0), grown(nz, 0);  // region of each zone; its neighbours queued
  zr[zone[tA]] = 1, zr[zone[tB]] = 2;
  q.push({zA[zone[tA]], 1, zone[tA]});
  q.push({zB[zone[tB]], 2, zone[tB]});
  while (!q.empty()) {
    const auto [k, r, z] = q.top();
    q.pop();
    if (grown[z] || (zr[z] && zr[z] != r)) continue;  // taken already (each zone grows once)
    zr[z] = r, grown[z] = 1;
    for (uint32_t o : zNbr[z])
      if (!zr[o]) q.push({r == 1 ? zA[o] : zB[o], r, o});
  }
  double a1 = 0, a2 = 0;
  for (uint32_t z = 0; z < nz; ++z) (zr[z] == 2 ? a2 : a1) += zArea[z];
  if (!(std::min(a1, a2) >= kCreaseSplitMinShare * (a1 + a2))) return false;
  for (size_t t = 0; t < nt; ++t) region[t] = zr[zone[t]] == 2 ? 2 : 1;
  return true;
}

}  // namespace

std::pair<std::vector<uint32_t>, std::vector<uint32_t>> splitChart(const ChartMesh& c, uint64_t seed, double creaseDegrees) {
  const size_t nt = c.tri.size();
  std::pair<std::vector<uint32_t>, std::vector<uint32_t>> out;
  if (nt < 2) {
    out.first = c.triangles;
    return out;
  }
  // A chart that is not edge-connected inside (possible after the prepared mesh split an edge)
  // is first cut into its first component and the rest.
  {
    std::vector<uint8_t> seen;
    if (componentOfFirst(c, seen) < nt) {
      for (size_t t = 0; t < nt; ++t) (seen[t] ? out.first : out.second).push_back(c.triangles[t]);
      return out;
    }
  }
  // Vertex graph in CSR form.
  const size_t nv = c.pos.size();
  std::vector<uint32_t> start, nbr;
  vertexGraph(c, start, nbr);
  const uint32_t v0 = uint32_t(mix64(seed) % nv);
  const uint32_t A = farthest(edgeDistances(c, start, nbr, {v0}));
  const std::vector<double> dA = edgeDistances(c, start, nbr, {A});
  const uint32_t B = farthest(dA);
  const std::vector<double> dB = edgeDistances(c, start, nbr, {B});
  auto key = [&](const std::vector<double>& d, size_t t) {
    const glm::uvec3 f = c.tri[t];
    return (d[f.x] + d[f.y] + d[f.z]) / 3.0;
  };
  // Seed triangles: the one nearest to each seed vertex; if both are the same triangle (tiny
  // charts), B takes the triangle farthest from A.
  size_t tA = 0, tB = 0;
  double kA = std::numeric_limits<double>::infinity(), kB = kA, kFar = -1;
  size_t tFar = 0;
  for (size_t t = 0; t < nt; ++t) {
    const double a = key(dA, t), b = key(dB, t);
    if (a < kA) kA = a, tA = t;
    if (b < kB) kB = b, tB = t;
    if (a > kFar) kFar = a, tFar = t;
  }
  if (tA == tB) tB = tFar != tA ? tFar : (tA + 1) % nt;

  std::vector<uint8_t> region(nt, 0);  // 0 unassigned, 1 = A, 2 = B
  // The halves as region says (1 = first, 2 = second), each in increasing order.
  auto halves = [&] {
    for (size_t t = 0; t < nt; ++t) (region[t] == 2 ? out.second : out.first).push_back(c.triangles[t]);
    std::sort(out.first.begin(), out.first.end());
    std::sort(out.second.begin(), out.second.end());
    return out;
  };
  if (creaseDegrees < 180.0) {
    // Where creases cut the chart into zones that put the seeds apart, whole zones go to each
    // half: a box with bevelled edges splits into its faces and bevel strips (rectangles), not
    // along the bisector between the seeds across its faces (triangles).
    std::vector<double> keyA(nt), keyB(nt);
    for (size_t t = 0; t < nt; ++t) keyA[t] = key(dA, t), keyB[t] = key(dB, t);
    if (creaseZoneSplit(c, creaseDegrees, false, tA, tB, keyA, keyB, region) ||
        creaseZoneSplit(c, kPlanarDegrees, true, tA, tB, keyA, keyB, region))
      return halves();
  }
  using Item = std::tuple<double, uint8_t, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  // Seeds are owned from the start, so each region is non-empty whatever the distances say.
  region[tA] = 1, region[tB] = 2;
  q.push({key(dA, tA), 1, uint32_t(tA)});
  q.push({key(dB, tB), 2, uint32_t(tB)});
  while (!q.empty()) {
    const auto [k, r, t] = q.top();
    q.pop();
    if (region[t] && region[t] != r) continue;
    if (region[t] == r && t != tA && t != tB) continue;
    region[t] = r;
    const std::vector<double>& d = r == 1 ? dA : dB;
    for (int e = 0; e < 3; ++e) {
      const int o = c.adj[t][e];
      if (o >= 0 && !region[size_t(o)]) q.push({key(d, size_t(o)), r, uint32_t(o)});
    }
  }
  smoothSplit(c, region, tA, tB);
  return halves();
}

bool isAnnulus(const ChartMesh& c) {
  if (c.tri.size() < 2 || c.boundaryEdges == 0 || !edgeConnected(c)) return false;
  size_t loops = 0;
  if (boundaryLoopLabels(c, loops).empty() || loops != 2) return false;
  // Edges: interior ones are seen from both sides, boundary ones (simple loops) once.
  size_t interiorHalf = 0, boundary = 0;
  for (const glm::ivec3& a : c.adj)
    for (int k = 0; k < 3; ++k) (a[k] >= 0 ? interiorHalf : boundary) += 1;
  const long long V = (long long)c.pos.size(), E = (long long)(interiorHalf / 2 + boundary), F = (long long)c.tri.size();
  return V - E + F == 0;
}

std::pair<std::vector<uint32_t>, std::vector<uint32_t>> splitAnnulus(const ChartMesh& c, uint64_t seed) {
  const size_t nt = c.tri.size(), nv = c.pos.size();
  size_t loops = 0;
  const std::vector<uint32_t> label = boundaryLoopLabels(c, loops);
  if (nt < 4 || loops != 2) return splitChart(c, seed);
  std::vector<uint32_t> start, nbr;
  vertexGraph(c, start, nbr);
  std::vector<uint32_t> loop1;
  for (size_t v = 0; v < nv; ++v)
    if (label[v] == 1) loop1.push_back(uint32_t(v));
  // A loop-to-loop path: Dijkstra from loop 1 to the nearest vertex of loop 2, back to loop 1.
  auto seam = [&](const std::vector<uint8_t>& allowed) {
    std::vector<uint32_t> pred;
    const std::vector<double> d = edgeDistances(c, start, nbr, loop1, allowed, &pred);
    uint32_t end = ~0u;
    for (size_t v = 0; v < nv; ++v)
      if (label[v] == 2 && std::isfinite(d[v]) && (end == ~0u || d[v] < d[end])) end = uint32_t(v);
    std::vector<uint32_t> path;
    for (uint32_t v = end; v != ~0u; v = pred[v]) path.push_back(v);
    return path;
  };
  const std::vector<uint32_t> seamA = seam({});
  if (seamA.size() < 2) return splitChart(c, seed);
  const std::vector<double> dA = edgeDistances(c, start, nbr, seamA);
  // tau: the largest distance from seam A such that the vertices at least that far still join
  // the two loops (vertices added in order of decreasing distance, union-find).
  std::vector<uint32_t> order(nv);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return dA[a] != dA[b] ? dA[a] > dA[b] : a < b; });
  DisjointSets sets(nv);
  std::vector<uint8_t> active(nv, 0), flags(nv, 0);
  double tau = -1;
  for (uint32_t v : order) {
    active[v] = 1;
    flags[v] = uint8_t(label[v] == 1 ? 1 : label[v] == 2 ? 2 : 0);
    for (uint32_t e = start[v]; e < start[v + 1]; ++e) {
      const uint32_t w = nbr[e];
      if (!active[w]) continue;
      const uint32_t rv = sets.find(v), rw = sets.find(w);
      if (rv == rw) continue;
      const uint8_t f = uint8_t(flags[rv] | flags[rw]);
      sets.unite(rv, rw);
      flags[sets.find(v)] = f;
    }
    if (flags[sets.find(v)] == 3) {
      tau = dA[v];
      break;
    }
  }
  if (!(tau > 0)) return splitChart(c, seed);
  std::vector<uint8_t> far(nv, 0);
  for (size_t v = 0; v < nv; ++v) far[v] = dA[v] >= tau;
  const std::vector<uint32_t> seamB = seam(far);
  if (seamB.size() < 2) return splitChart(c, seed);
  const std::vector<double> dB = edgeDistances(c, start, nbr, seamB);
  // Two regions grown from the triangles on each seam, in order of distance to their own seam.
  auto key = [&](const std::vector<double>& d, size_t t) {
    const glm::uvec3 f = c.tri[t];
    return (d[f.x] + d[f.y] + d[f.z]) / 3.0;
  };
  std::vector<uint8_t> onA(nv, 0), onB(nv, 0);
  for (uint32_t v : seamA) onA[v] = 1;
  for (uint32_t v : seamB) onB[v] = 1;
  using Item = std::tuple<double, uint8_t, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  for (size_t t = 0; t < nt; ++t) {
    const glm::uvec3 f = c.tri[t];
    if (onA[f.x] || onA[f.y] || onA[f.z]) q.push({key(dA, t), 1, uint32_t(t)});
    if (onB[f.x] || onB[f.y] || onB[f.z]) q.push({key(dB, t), 2, uint32_t(t)});
  }
  std::vector<uint8_t> region(nt, 0);
  while (!q.empty()) {
    const auto [k, r, t] = q.top();
    q.pop();
    if (region[t]) continue;
    region[t] = r;
    const std::vector<double>& d = r == 1 ? dA : dB;
    for (int e = 0; e < 3; ++e) {
      const int o = c.adj[t][e];
      if (o >= 0 && !region[size_t(o)]) q.push({key(d, size_t(o)), r, uint32_t(o)});
    }
  }
  std::pair<std::vector<uint32_t>, std::vector<uint32_t>> out;
  for (size_t t = 0; t < nt; ++t) (region[t] == 2 ? out.second : out.first).push_back(c.triangles[t]);
  if (out.first.empty() || out.second.empty()) return splitChart(c, seed);
  std::sort(out.first.begin(), out.first.end());
  std::sort(out.second.begin(), out.second.end());
  return out;
}

void annulusSize(const ChartMesh& c, double& length, double& girth) {
  length = girth = 0;
  size_t loops = 0;
  const std::vector<uint32_t> label = boundaryLoopLabels(c, loops);
  if (loops != 2) return;
  for (const auto& [a, b] : boundaryEdgeList(c)) girth += 0.5 * glm::length(c.pos[a] - c.pos[b]);
  std::vector<uint32_t> start, nbr, loop1;
  vertexGraph(c, start, nbr);
  for (size_t v = 0; v < c.pos.size(); ++v)
    if (label[v] == 1) loop1.push_back(uint32_t(v));
  const std::vector<double> d = edgeDistances(c, start, nbr, loop1);
  length = std::numeric_limits<double>::infinity();
  for (size_t v = 0; v < c.pos.size(); ++v)
    if (label[v] == 2) length = std::min(length, d[v]);
  if (!std::isfinite(length)) length = 0;
}

std::vector<std::vector<uint32_t>> cutAcross(const ChartMesh& c, std::span<const glm::dvec2> uv, glm::dvec2 size,
                                             double pieceLength) {
  const size_t nt = c.tri.size();
  const int axis = size.x >= size.y ? 0 : 1;
  std::vector<double> lo(nt), hi(nt);
  double all = std::numeric_limits<double>::infinity(), allHi = -all;
  for (size_t t = 0; t < nt; ++t) {
    const glm::uvec3 f = c.tri[t];
    lo[t] = std::min({uv[f.x][axis], uv[f.y][axis], uv[f.z][axis]});
    hi[t] = std::max({uv[f.x][axis], uv[f.y][axis], uv[f.z][axis]});
    all = std::min(all, lo[t]), allHi = std::max(allHi, hi[t]);
  }
  std::vector<std::vector<uint32_t>> pieces;
  if (nt < 2 || !(pieceLength > 0) || !(allHi - all > pieceLength)) {
    pieces.push_back(c.triangles);
    std::sort(pieces.back().begin(), pieces.back().end());
    return pieces;
  }
  std::vector<uint32_t> order(nt);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return lo[a] != lo[b] ? lo[a] < lo[b] : a < b; });
  // Pieces by a threshold on the lowest corner: a piece [s, next) holds every triangle whose
  // lowest corner is in it; the next piece starts at the first triangle that reaches past s + L.
  double s = lo[order[0]];
  pieces.emplace_back();
  for (uint32_t t : order) {
    if (hi[t] - s > pieceLength && !pieces.back().empty() && lo[t] > s) {
      pieces.emplace_back();
      s = lo[t];
    }
    pieces.back().push_back(c.triangles[t]);
  }
  for (auto& p : pieces) std::sort(p.begin(), p.end());
  return pieces;
}

}  // namespace radatlas::atlas
