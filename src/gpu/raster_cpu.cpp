// Exact CPU reference of the counter raster (see raster_count.h for the rules). Every test is a
// linear function of the texel index with integer coefficients on snapped corners, so each row
// of a triangle's bounding box reduces to an exact span [lo, hi] found by integer division.
#include <algorithm>
#include <cmath>

#include "gpu/raster_count.h"

namespace radatlas::gpu {

namespace {

int64_t floorDiv(int64_t a, int64_t b) {  // b > 0
  int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}
int64_t ceilDiv(int64_t a, int64_t b) { return -floorDiv(-a, b); }  // b > 0

struct P { int64_t x, y; };

// f(Px, Py) = a*Px + b*Py + c >= bias, evaluated at (i*U + ox, j*U + oy) for texel (i, j).
struct Constraint {
  int64_t a, b, c, ox, oy, bias;
};

// Constraint "edge function of p0->p1 >= bias"; positive on the left of p0->p1 in y-down terms
// (inside of a triangle with positive cross(B-A, C-A)).
Constraint edge(P p0, P p1, int64_t bias) {
  const int64_t dx = p1.x - p0.x, dy = p1.y - p0.y;
  return {-dy, dx, dy * p0.x - dx * p0.y, 0, 0, bias};
}

Constraint negate(Constraint k) { return {-k.a, -k.b, -k.c, 0, 0, k.bias}; }

// Conservative: evaluate at the square corner where f is largest.
Constraint atMaxCorner(Constraint k, int64_t unit) {
  k.ox = k.a > 0 ? unit : 0;
  k.oy = k.b > 0 ? unit : 0;
  return k;
}

bool usable(const glm::vec2& a, const glm::vec2& b, const glm::vec2& c) {
  for (float v : {a.x, a.y, b.x, b.y, c.x, c.y})
    if (!std::isfinite(v) || std::fabs(v) > kMaxRasterCoordinate) return false;
  return true;
}

// Snaps to the 2^-bits grid, then expresses the result in units of 2^-bits / factor.
P snap(const glm::vec2& v, double scale, int64_t factor) {
  // nearbyint in the default rounding mode is round-half-even, as GLSL roundEven on the GPU.
  return {int64_t(std::nearbyint(double(v.x) * scale)) * factor, int64_t(std::nearbyint(double(v.y) * scale)) * factor};
}

// Adds 1 to every texel (i, j) with i in [i0, i1], j in [j0, j1] satisfying all constraints.
// (counts covers the window whose first texel is (x0, y0), `width` texels a row.)
void fill(uint32_t* counts, uint32_t width, int64_t x0, int64_t y0, int64_t i0, int64_t i1, int64_t j0, int64_t j1,
          int64_t unit, const Constraint* ks, int nk) {
  for (int64_t j = j0; j <= j1; ++j) {
    int64_t lo = i0, hi = i1;
    for (int n = 0; n < nk && lo <= hi; ++n) {
      const Constraint& k = ks[n];
      // f(i) = f0 + (i - i0) * s >= bias
      const int64_t f0 = k.a * (i0 * unit + k.ox) + k.b * (j * unit + k.oy) + k.c;
      const int64_t s = k.a * unit;
      const int64_t r = k.bias - f0;  // need (i - i0) * s >= r
      if (s == 0) {
        if (r > 0) hi = lo - 1;
      } else if (s > 0) {
        lo = std::max(lo, i0 + ceilDiv(r, s));
      } else {
        hi = std::min(hi, i0 + floorDiv(-r, -s));
      }
    }
    uint32_t* row = counts + size_t(j - y0) * width;
    for (int64_t i = lo; i <= hi; ++i) ++row[i - x0];
  }
}

}  // namespace

std::vector<uint32_t> countTrianglesCpu(std::span<const glm::vec2> corners, uint32_t width, uint32_t height,
                                        Coverage coverage, uint32_t subPixelBits) {
  if (corners.size() % 3 != 0)
    throw Error("countTrianglesCpu: " + std::to_string(corners.size()) + " corners is not a multiple of 3");
  if (subPixelBits > 16) throw Error("countTrianglesCpu: subPixelBits " + std::to_string(subPixelBits) + " > 16");
  std::vector<uint32_t> counts(size_t(width) * height, 0);
  addTrianglesCpu(corners, width, height, coverage, counts, subPixelBits);
  return counts;
}

void addTrianglesCpu(std::span<const glm::vec2> corners, uint32_t width, uint32_t height, Coverage coverage,
                     std::span<uint32_t> counts, uint32_t subPixelBits) {
  addTrianglesCpuWindow(corners, Tile{0, 0, width, height}, coverage, counts, subPixelBits);
}

void addTrianglesCpuWindow(std::span<const glm::vec2> corners, const Tile& window, Coverage coverage,
                           std::span<uint32_t> counts, uint32_t subPixelBits) {
  const uint32_t width = window.width, height = window.height;
  if (corners.size() % 3 != 0)
    throw Error("addTrianglesCpu: " + std::to_string(corners.size()) + " corners is not a multiple of 3");
  if (subPixelBits > 16) throw Error("addTrianglesCpu: subPixelBits " + std::to_string(subPixelBits) + " > 16");
  if (counts.size() != size_t(width) * height)
    throw Error("addTrianglesCpu: " + std::to_string(counts.size()) + " counts for a " + std::to_string(width) + "x" +
                std::to_string(height) + " image");
  if (counts.empty()) return;
  const int64_t X0 = window.x, Y0 = window.y;
  const bool centre = coverage == Coverage::Centre;
  // Centre mode works on a grid twice as fine so that texel centres are integers.
  const int64_t factor = centre ? 2 : 1;
  const int64_t unit = (int64_t(1) << subPixelBits) * factor;
  const double scale = double(int64_t(1) << subPixelBits);
  for (size_t t = 0; t + 2 < corners.size(); t += 3) {
    if (!usable(corners[t], corners[t + 1], corners[t + 2])) continue;
    P a = snap(corners[t], scale, factor), b = snap(corners[t + 1], scale, factor), c = snap(corners[t + 2], scale, factor);
    const int64_t area2 = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (area2 < 0) std::swap(b, c);
    const int64_t minX = std::min({a.x, b.x, c.x}), maxX = std::max({a.x, b.x, c.x});
    const int64_t minY = std::min({a.y, b.y, c.y}), maxY = std::max({a.y, b.y, c.y});
    Constraint ks[3];
    int nk = 0;
    int64_t i0, i1, j0, j1;
    if (centre) {
      if (area2 == 0) continue;
      const int64_t h = unit / 2;
      i0 = ceilDiv(minX - h, unit), i1 = floorDiv(maxX - h, unit);
      j0 = ceilDiv(minY - h, unit), j1 = floorDiv(maxY - h, unit);
      const P v[3] = {a, b, c};
      for (int e = 0; e < 3; ++e) {
        const P p0 = v[e], p1 = v[(e + 1) % 3];
        const int64_t dx = p1.x - p0.x, dy = p1.y - p0.y;
        // Top-left rule for this orientation (y down): a top edge is horizontal going right, a
        // left edge goes up.
        const bool topLeft = dy < 0 || (dy == 0 && dx > 0);
        Constraint k = edge(p0, p1, topLeft ? 0 : 1);
        k.ox = k.oy = h;
        ks[nk++] = k;
      }
    } else {
      // Texels whose open square meets the bounding box: this is the separating-axis test on
      // the two square axes.
      i0 = floorDiv(minX, unit), i1 = ceilDiv(maxX, unit) - 1;
      j0 = floorDiv(minY, unit), j1 = ceilDiv(maxY, unit) - 1;
      if (area2 != 0) {
        // ... and on the three edge normals: the square is not wholly outside an edge.
        ks[nk++] = atMaxCorner(edge(a, b, 1), unit);
        ks[nk++] = atMaxCorner(edge(b, c, 1), unit);
        ks[nk++] = atMaxCorner(edge(c, a, 1), unit);
      } else if (a.x != b.x || a.y != b.y || a.x != c.x || a.y != c.y) {
        // A segment: its line must cross the open square (some corner strictly on each side).
        const P q = (a.x != b.x || a.y != b.y) ? b : c;
        const Constraint k = edge(a, q, 1);
        ks[nk++] = atMaxCorner(k, unit);
        ks[nk++] = atMaxCorner(negate(k), unit);
      }
      // A point: the box test alone decides.
    }
    i0 = std::max<int64_t>(i0, X0), i1 = std::min<int64_t>(i1, X0 + width - 1);
    j0 = std::max<int64_t>(j0, Y0), j1 = std::min<int64_t>(j1, Y0 + height - 1);
    if (i0 > i1 || j0 > j1) continue;
    fill(counts.data(), width, X0, Y0, i0, i1, j0, j1, unit, ks, nk);
  }
}

namespace {

// Counts are whole numbers: uint32_t from the atomic counter, float from the blended one.
template <class T>
std::vector<TileStats> tileStatsOf(std::span<const T> counts, uint32_t width, uint32_t height, std::span<const Tile> tiles) {
  if (counts.size() != size_t(width) * height)
    throw Error("tileStatsCpu: " + std::to_string(counts.size()) + " counts for a " + std::to_string(width) + "x" +
                std::to_string(height) + " image");
  std::vector<TileStats> out(tiles.size());
  for (size_t t = 0; t < tiles.size(); ++t) {
    const Tile& tile = tiles[t];
    const uint32_t x1 = uint32_t(std::min<uint64_t>(uint64_t(tile.x) + tile.width, width));
    const uint32_t y1 = uint32_t(std::min<uint64_t>(uint64_t(tile.y) + tile.height, height));
    for (uint32_t y = tile.y; y < y1; ++y)
      for (uint32_t x = tile.x; x < x1; ++x) {
        const T c = counts[size_t(y) * width + x];
        out[t].used += c >= T(1);
        out[t].overlap += c >= T(2);
      }
  }
  return out;
}

}  // namespace

std::vector<TileStats> tileStatsCpu(std::span<const uint32_t> counts, uint32_t width, uint32_t height,
                                    std::span<const Tile> tiles) {
  return tileStatsOf(counts, width, height, tiles);
}

std::vector<TileStats> tileStatsCpu(std::span<const float> counts, uint32_t width, uint32_t height,
                                    std::span<const Tile> tiles) {
  return tileStatsOf(counts, width, height, tiles);
}

}  // namespace radatlas::gpu
