// Counter raster: GPU (lavapipe) against the exact CPU reference, and the CPU reference against
// a brute-force per-texel implementation of the same rules written differently.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "gpu/raster_count.h"
#include "support/test_support.h"

using namespace radatlas;
using gpu::Coverage;

namespace {

gpu::Context& ctx() { return test::gpu(); }

// ---- brute force reference: each texel of the image tested on its own, int64 exact.
struct I2 { int64_t x, y; };

// Snapped to the 2^-bits grid, in units of 2^-bits / factor.
I2 snapTo(glm::vec2 v, int bits, int64_t factor = 1) {
  const double s = std::ldexp(1.0, bits);
  return {int64_t(std::nearbyint(double(v.x) * s)) * factor, int64_t(std::nearbyint(double(v.y) * s)) * factor};
}

bool ok(glm::vec2 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::fabs(v.x) <= gpu::kMaxRasterCoordinate &&
         std::fabs(v.y) <= gpu::kMaxRasterCoordinate;
}

int64_t cross(I2 o, I2 a, I2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

std::vector<uint32_t> bruteForce(const std::vector<glm::vec2>& c, uint32_t w, uint32_t h, Coverage cov, int bits) {
  std::vector<uint32_t> out(size_t(w) * h, 0);
  for (size_t t = 0; t + 2 < c.size(); t += 3) {
    if (!ok(c[t]) || !ok(c[t + 1]) || !ok(c[t + 2])) continue;
    if (cov == Coverage::Centre) {
      // Half units, so that centres (2i+1)*2^bits are integers.
      I2 v[3] = {snapTo(c[t], bits, 2), snapTo(c[t + 1], bits, 2), snapTo(c[t + 2], bits, 2)};
      int64_t area = cross(v[0], v[1], v[2]);
      if (area == 0) continue;
      if (area < 0) std::swap(v[1], v[2]);
      for (uint32_t j = 0; j < h; ++j)
        for (uint32_t i = 0; i < w; ++i) {
          const I2 p{(2 * int64_t(i) + 1) << bits, (2 * int64_t(j) + 1) << bits};
          bool in = true;
          for (int e = 0; e < 3 && in; ++e) {
            const I2 a = v[e], b = v[(e + 1) % 3];
            const int64_t f = cross(a, b, p);
            const bool topLeft = (b.y < a.y) || (b.y == a.y && b.x > a.x);
            in = f > 0 || (f == 0 && topLeft);
          }
          out[size_t(j) * w + i] += in;
        }
    } else {
      const int64_t u = int64_t(1) << bits;
      const I2 v[3] = {snapTo(c[t], bits), snapTo(c[t + 1], bits), snapTo(c[t + 2], bits)};
      for (uint32_t j = 0; j < h; ++j)
        for (uint32_t i = 0; i < w; ++i) {
          const I2 q[4] = {{int64_t(i) * u, int64_t(j) * u}, {int64_t(i + 1) * u, int64_t(j) * u},
                           {int64_t(i) * u, int64_t(j + 1) * u}, {int64_t(i + 1) * u, int64_t(j + 1) * u}};
          // Two-sided separating-axis test on x, y and every non-zero edge normal.
          std::vector<I2> axes{{1, 0}, {0, 1}};
          for (int e = 0; e < 3; ++e) {
            const I2 a = v[e], b = v[(e + 1) % 3];
            if (a.x != b.x || a.y != b.y) axes.push_back({-(b.y - a.y), b.x - a.x});
          }
          bool separated = false;
          for (const I2& n : axes) {
            int64_t tmin = INT64_MAX, tmax = INT64_MIN, qmin = INT64_MAX, qmax = INT64_MIN;
            for (const I2& p : v) tmin = std::min(tmin, n.x * p.x + n.y * p.y), tmax = std::max(tmax, n.x * p.x + n.y * p.y);
            for (const I2& p : q) qmin = std::min(qmin, n.x * p.x + n.y * p.y), qmax = std::max(qmax, n.x * p.x + n.y * p.y);
            separated |= tmax <= qmin || qmax <= tmin;
          }
          out[size_t(j) * w + i] += !separated;
        }
    }
  }
  return out;
}

// ---- inputs
float grid(std::mt19937& rng, float lo, float hi, float step) {
  std::uniform_int_distribution<int> d(int(std::ceil(lo / step)), int(std::floor(hi / step)));
  return float(d(rng)) * step;
}

// A mix of the hard cases: coordinates on the 1/256 grid, on texel centres and corners, slivers,
// shared edges, degenerate triangles, big ones, partly outside the image, and arbitrary floats
// (snapped by both sides).
std::vector<glm::vec2> mixedTriangles(uint32_t n, uint32_t w, uint32_t h, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<glm::vec2> v;
  const float W = float(w), H = float(h);
  while (v.size() < 3 * size_t(n)) {
    const int kind = int(rng() % 8);
    auto anyPt = [&](float step) { return glm::vec2(grid(rng, -4, W + 4, step), grid(rng, -4, H + 4, step)); };
    if (kind == 0) {  // small, 1/256 grid
      glm::vec2 o = anyPt(1.0f / 256);
      for (int k = 0; k < 3; ++k) v.push_back(o + glm::vec2(grid(rng, -3, 3, 1.0f / 256), grid(rng, -3, 3, 1.0f / 256)));
    } else if (kind == 1) {  // corners on texel centres
      glm::vec2 o = glm::floor(anyPt(1)) + 0.5f;
      for (int k = 0; k < 3; ++k) v.push_back(o + glm::vec2(float(int(rng() % 9) - 4), float(int(rng() % 9) - 4)));
    } else if (kind == 2) {  // corners on texel corners
      glm::vec2 o = anyPt(1);
      for (int k = 0; k < 3; ++k) v.push_back(o + glm::vec2(float(int(rng() % 7) - 3), float(int(rng() % 7) - 3)));
    } else if (kind == 3) {  // long slivers
      glm::vec2 a = anyPt(1.0f / 256), b = anyPt(1.0f / 256);
      glm::vec2 d = glm::vec2(grid(rng, -0.05f, 0.05f, 1.0f / 256), grid(rng, -0.05f, 0.05f, 1.0f / 256));
      v.insert(v.end(), {a, b, b + d});
    } else if (kind == 4) {  // a quad as two triangles sharing an edge
      glm::vec2 a = anyPt(1.0f / 64), b = a + glm::vec2(grid(rng, 0, 6, 1.0f / 64), grid(rng, -2, 2, 1.0f / 64));
      glm::vec2 c = a + glm::vec2(grid(rng, -2, 2, 1.0f / 64), grid(rng, 0, 6, 1.0f / 64));
      glm::vec2 d = b + c - a;
      v.insert(v.end(), {a, b, c, c, b, d});
    } else if (kind == 5) {  // degenerate: collinear or a point
      glm::vec2 a = anyPt(1.0f / 16), b = anyPt(1.0f / 16);
      if (rng() % 2) v.insert(v.end(), {a, b, a + (b - a) * 0.5f});
      else v.insert(v.end(), {a, a, a});
    } else if (kind == 6) {  // arbitrary floats
      glm::vec2 o(u(rng) * W, u(rng) * H);
      for (int k = 0; k < 3; ++k) v.push_back(o + glm::vec2(u(rng) * 10 - 5, u(rng) * 10 - 5));
    } else {  // big, reaching outside the image
      for (int k = 0; k < 3; ++k) v.push_back(glm::vec2(grid(rng, -W, 2 * W, 1.0f / 256), grid(rng, -H, 2 * H, 1.0f / 256)));
    }
  }
  v.resize(3 * size_t(n));
  return v;
}

size_t mismatches(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b, uint32_t w) {
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) {
      if (n < 5) ADD_FAILURE() << "texel (" << i % w << "," << i / w << "): " << a[i] << " vs " << b[i];
      ++n;
    }
  return n;
}

uint64_t total(const std::vector<uint32_t>& v) {
  uint64_t s = 0;
  for (uint32_t x : v) s += x;
  return s;
}

}  // namespace

TEST(GpuRasterCpu, MatchesBruteForce) {
  const uint32_t w = 37, h = 29;
  for (Coverage cov : {Coverage::Centre, Coverage::Conservative}) {
    const std::vector<glm::vec2> tris = mixedTriangles(600, w, h, 11);
    const auto fast = gpu::countTrianglesCpu(tris, w, h, cov, 8);
    const auto slow = bruteForce(tris, w, h, cov, 8);
    EXPECT_EQ(mismatches(fast, slow, w), 0u) << (cov == Coverage::Centre ? "centre" : "conservative");
    EXPECT_GT(total(fast), 1000u);
  }
}

TEST(GpuRasterCpu, HandCheckedCases) {
  // Right triangle with legs 4: centres strictly inside are i+j<3 (6 texels); the centres on the
  // hypotenuse (a right edge, going down) are not counted.
  std::vector<glm::vec2> t{{0, 0}, {4, 0}, {0, 4}};
  auto c = gpu::countTrianglesCpu(t, 8, 8, Coverage::Centre);
  EXPECT_EQ(total(c), 6u);
  EXPECT_EQ(c[0 * 8 + 2], 1u);
  EXPECT_EQ(c[1 * 8 + 2], 0u);
  // Conservative: squares meeting the open region x,y>0, x+y<4: i+j<4 (10 texels).
  c = gpu::countTrianglesCpu(t, 8, 8, Coverage::Conservative);
  EXPECT_EQ(total(c), 10u);
  // A triangle touching texel (3,3) only at its corner (3,3) does not count it.
  t = {{1, 1}, {3, 1}, {3, 3}};
  c = gpu::countTrianglesCpu(t, 8, 8, Coverage::Conservative);
  EXPECT_EQ(c[3 * 8 + 3], 0u);
  EXPECT_EQ(c[2 * 8 + 2], 1u);
  EXPECT_EQ(total(c), 3u);  // (1,1) (2,1) (2,2)
  // A tiny triangle inside one texel counts it in conservative mode, nothing in centre mode.
  t = {{5.1f, 5.1f}, {5.2f, 5.1f}, {5.1f, 5.3f}};
  EXPECT_EQ(total(gpu::countTrianglesCpu(t, 8, 8, Coverage::Conservative)), 1u);
  EXPECT_EQ(total(gpu::countTrianglesCpu(t, 8, 8, Coverage::Centre)), 0u);
  // A horizontal segment through row 2 (y = 2.5) from x = 1.5 to 4.5: 4 texels, conservative.
  t = {{1.5f, 2.5f}, {4.5f, 2.5f}, {3, 2.5f}};
  EXPECT_EQ(total(gpu::countTrianglesCpu(t, 8, 8, Coverage::Conservative)), 4u);
  // ... and on a texel boundary (y = 2): nothing.
  t = {{1.5f, 2}, {4.5f, 2}, {3, 2}};
  EXPECT_EQ(total(gpu::countTrianglesCpu(t, 8, 8, Coverage::Conservative)), 0u);
  // Bad input.
  EXPECT_THROW(gpu::countTrianglesCpu(std::vector<glm::vec2>(4), 8, 8, Coverage::Centre), Error);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  t = {{0, 0}, {nan, 0}, {0, 4}, {0, 0}, {1e30f, 0}, {0, 4}};
  EXPECT_EQ(total(gpu::countTrianglesCpu(t, 8, 8, Coverage::Conservative)), 0u);
}

TEST(GpuRaster, RandomTrianglesMatchCpuExactly) {
  // Both counter paths: the image (GPU default) and the host-visible buffer (CPU-device default).
  for (bool host : {false, true}) {
  SCOPED_TRACE(host ? "buffer counter" : "image counter");
  gpu::CounterRaster raster(ctx());
  raster.setHostReduction(host);
  const uint32_t w = 256, h = 192;
  const std::vector<glm::vec2> tris = mixedTriangles(6000, w, h, 42);
  for (Coverage cov : {Coverage::Centre, Coverage::Conservative}) {
    SCOPED_TRACE(cov == Coverage::Centre ? "centre" : "conservative");
    const auto g = raster.count(tris, w, h, cov);
    const auto c = gpu::countTrianglesCpu(tris, w, h, cov, raster.subPixelBits());
    ASSERT_EQ(g.size(), c.size());
    EXPECT_EQ(mismatches(g, c, w), 0u);
    EXPECT_GT(total(c), 10000u);
    std::printf("  %s: %llu texel hits, GPU == CPU\n", cov == Coverage::Centre ? "centre" : "conservative",
                (unsigned long long)total(c));
  }
  }
  test::expectNoValidationMessages();
}

TEST(GpuRaster, FanAroundTexelCentreCountsItOnce) {
  gpu::CounterRaster raster(ctx());
  const uint32_t w = 16, h = 16;
  const glm::vec2 centre(7.5f, 8.5f);
  for (int spokes : {3, 4, 6, 8, 12, 16}) {
    std::vector<glm::vec2> tris;
    for (int k = 0; k < spokes; ++k) {
      // Spoke ends on the 1/256 grid so that the fan is closed exactly.
      auto end = [&](int i) {
        const double a = 2 * M_PI * i / spokes + 0.1;
        return centre + glm::vec2(std::round(std::cos(a) * 5 * 256) / 256, std::round(std::sin(a) * 5 * 256) / 256);
      };
      tris.insert(tris.end(), {centre, end(k), end(k + 1)});
    }
    const auto g = raster.count(tris, w, h, Coverage::Centre);
    EXPECT_EQ(g[8 * w + 7], 1u) << spokes << " spokes";
    for (uint32_t v : g) EXPECT_LE(v, 1u) << spokes << " spokes: a texel counted twice inside a fan";
    EXPECT_EQ(mismatches(g, gpu::countTrianglesCpu(tris, w, h, Coverage::Centre), w), 0u);
    const auto gc = raster.count(tris, w, h, Coverage::Conservative);
    EXPECT_EQ(mismatches(gc, gpu::countTrianglesCpu(tris, w, h, Coverage::Conservative), w), 0u);
  }
  test::expectNoValidationMessages();
}

TEST(GpuRaster, SharedEdgeMeshCoversEachCentreOnce) {
  // A jittered grid mesh over [2, 60]^2: centre mode must give exactly 1 inside, no gaps.
  gpu::CounterRaster raster(ctx());
  const uint32_t w = 64, h = 64, n = 12;
  std::mt19937 rng(3);
  std::vector<glm::vec2> p((n + 1) * (n + 1));
  for (uint32_t j = 0; j <= n; ++j)
    for (uint32_t i = 0; i <= n; ++i) {
      glm::vec2 q(2 + 58.0f * i / n, 2 + 58.0f * j / n);
      q = glm::round(q * 256.0f) / 256.0f;
      if (i > 0 && i < n && j > 0 && j < n) q += glm::vec2(grid(rng, -1, 1, 0.5f), grid(rng, -1, 1, 0.5f));
      p[j * (n + 1) + i] = q;
    }
  std::vector<glm::vec2> tris;
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t i = 0; i < n; ++i) {
      const glm::vec2 a = p[j * (n + 1) + i], b = p[j * (n + 1) + i + 1], c = p[(j + 1) * (n + 1) + i],
                      d = p[(j + 1) * (n + 1) + i + 1];
      tris.insert(tris.end(), {a, b, d, a, d, c});
    }
  const auto g = raster.count(tris, w, h, Coverage::Centre);
  for (uint32_t j = 3; j < 59; ++j)
    for (uint32_t i = 3; i < 59; ++i) ASSERT_EQ(g[j * w + i], 1u) << i << "," << j;
  EXPECT_EQ(mismatches(g, gpu::countTrianglesCpu(tris, w, h, Coverage::Centre), w), 0u);
  test::expectNoValidationMessages();
}

TEST(GpuRaster, CountTilesMatchesCpuStats) {
  // Both reductions: the compute pass and the host's (the default on a CPU device).
  for (bool host : {false, true}) {
  SCOPED_TRACE(host ? "host reduction" : "compute reduction");
  gpu::CounterRaster raster(ctx());
  raster.setHostReduction(host);
  const uint32_t w = 300, h = 200;
  const std::vector<glm::vec2> tris = mixedTriangles(3000, w, h, 7);
  const std::vector<gpu::Tile> tiles{{0, 0, 300, 200},  {0, 0, 100, 100},  {100, 0, 200, 100}, {0, 100, 300, 100},
                                     {250, 150, 1000, 1000}, {10, 10, 0, 5}, {400, 400, 10, 10}, {37, 41, 65, 129}};
  for (Coverage cov : {Coverage::Centre, Coverage::Conservative}) {
    SCOPED_TRACE(cov == Coverage::Centre ? "centre" : "conservative");
    const auto g = raster.countTiles(tris, w, h, cov, tiles);
    const auto c = gpu::tileStatsCpu(gpu::countTrianglesCpu(tris, w, h, cov, raster.subPixelBits()), w, h, tiles);
    ASSERT_EQ(g.size(), tiles.size());
    for (size_t t = 0; t < tiles.size(); ++t) {
      EXPECT_EQ(g[t].used, c[t].used) << "tile " << t;
      EXPECT_EQ(g[t].overlap, c[t].overlap) << "tile " << t;
    }
    EXPECT_GT(c[0].used, 1000u);
    EXPECT_GT(c[0].overlap, 100u);
    EXPECT_EQ(c[0].used, c[1].used + c[2].used + c[3].used);
    EXPECT_EQ(g[5].used, 0u);
    EXPECT_EQ(g[6].used, 0u);
  }
  EXPECT_TRUE(raster.countTiles(tris, w, h, Coverage::Centre, {}).empty());
  }
  test::expectNoValidationMessages();
}

TEST(GpuRaster, CountTilesInPassesAndBandsMatchesCpuStats) {
  // The host reduction of centre coverage draws 65536 triangles per submission and reads the
  // counts back in bands of 8 MiB: over 2 passes and 2 bands here (2048 x 1100 x 4 bytes).
  gpu::CounterRaster raster(ctx());
  raster.setHostReduction(true);
  const uint32_t w = 2048, h = 1100;
  // Triangles of a 16 x 16 image, each moved to a random place (so that the big ones stay cheap).
  std::vector<glm::vec2> tris = mixedTriangles(140000, 16, 16, 11);
  std::mt19937 rng(12);
  for (size_t t = 0; t < tris.size(); t += 3) {
    const glm::vec2 o(float(rng() % (w - 8)), float(rng() % (h - 8)));
    for (int k = 0; k < 3; ++k) tris[t + k] += o;
  }
  const std::vector<gpu::Tile> tiles{{0, 0, w, h}, {0, 0, 1024, 1023}, {1024, 0, 1024, 1023}, {0, 1023, w, 77},
                                     {100, 1000, 900, 60}, {2000, 1090, 500, 500}, {3000, 0, 10, 10}};
  const auto g = raster.countTiles(tris, w, h, Coverage::Centre, tiles);
  const auto c = gpu::tileStatsCpu(gpu::countTrianglesCpu(tris, w, h, Coverage::Centre, raster.subPixelBits()), w, h, tiles);
  ASSERT_EQ(g.size(), tiles.size());
  for (size_t t = 0; t < tiles.size(); ++t) {
    EXPECT_EQ(g[t].used, c[t].used) << "tile " << t;
    EXPECT_EQ(g[t].overlap, c[t].overlap) << "tile " << t;
  }
  EXPECT_GT(c[0].overlap, 1000u);
  EXPECT_EQ(c[0].used, c[1].used + c[2].used + c[3].used);
  EXPECT_EQ(g[6].used, 0u);
  test::expectNoValidationMessages();
}

TEST(GpuRaster, AddTrianglesCpuSumsCalls) {
  const uint32_t w = 96, h = 80;
  const std::vector<glm::vec2> tris = mixedTriangles(2000, w, h, 5);
  for (Coverage cov : {Coverage::Centre, Coverage::Conservative}) {
    std::vector<uint32_t> sum(size_t(w) * h, 0);
    const size_t half = (tris.size() / 6) * 3;
    gpu::addTrianglesCpu(std::span(tris).first(half), w, h, cov, sum);
    gpu::addTrianglesCpu(std::span(tris).subspan(half), w, h, cov, sum);
    EXPECT_EQ(sum, gpu::countTrianglesCpu(tris, w, h, cov));
  }
  std::vector<uint32_t> wrong(10);
  EXPECT_THROW(gpu::addTrianglesCpu(tris, w, h, Coverage::Centre, wrong), Error);
}

TEST(GpuRaster, ChunkedInputIsOneSubmissionAndExact) {
  for (bool host : {false, true}) {
    gpu::CounterRaster raster(ctx());
    raster.setHostReduction(host);
    raster.setChunkTriangles(1000);  // 5.5 chunks
    const uint32_t w = 128, h = 128;
    const std::vector<glm::vec2> tris = mixedTriangles(5500, w, h, 9);
    for (Coverage cov : {Coverage::Centre, Coverage::Conservative})
      EXPECT_EQ(mismatches(raster.count(tris, w, h, cov), gpu::countTrianglesCpu(tris, w, h, cov), w), 0u) << host;
  }
  test::expectNoValidationMessages();
}

TEST(GpuRaster, BadInputAndLimits) {
  gpu::CounterRaster raster(ctx());
  EXPECT_THROW(raster.count(std::vector<glm::vec2>(5), 8, 8, Coverage::Centre), Error);
  EXPECT_THROW(raster.count({}, 0, 8, Coverage::Centre), Error);
  EXPECT_THROW(raster.count({}, 8, 1u << 20, Coverage::Centre), Error);
  auto empty = raster.count({}, 8, 4, Coverage::Conservative);
  EXPECT_EQ(empty, std::vector<uint32_t>(32, 0));
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::vector<glm::vec2> t{{0, 0}, {nan, 0}, {0, 4}, {0, 0}, {inf, 0}, {0, 4}, {1, 1}, {5e6f, 1}, {1, 5}};
  for (Coverage cov : {Coverage::Centre, Coverage::Conservative})
    EXPECT_EQ(total(raster.count(t, 8, 8, cov)), 0u);
  test::expectNoValidationMessages();
}

TEST(GpuRaster, Throughput) {
  // Not a pass/fail benchmark: prints what the atlas validator can expect.
  gpu::CounterRaster raster(ctx());
  const uint32_t w = 1024, h = 1024, n = 100000;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<glm::vec2> tris;
  for (uint32_t i = 0; i < n; ++i) {
    glm::vec2 o(u(rng) * w, u(rng) * h);
    for (int k = 0; k < 3; ++k) tris.push_back(o + glm::vec2(u(rng) * 6, u(rng) * 6));
  }
  for (Coverage cov : {Coverage::Centre, Coverage::Conservative}) {
    raster.count(tris, w, h, cov);  // warm-up: shader compile
    auto t0 = std::chrono::steady_clock::now();
    const auto g = raster.count(tris, w, h, cov);
    auto t1 = std::chrono::steady_clock::now();
    const auto c = gpu::countTrianglesCpu(tris, w, h, cov, raster.subPixelBits());
    auto t2 = std::chrono::steady_clock::now();
    EXPECT_EQ(g, c);
    std::printf("  %s, %u triangles into %ux%u: GPU %.1f ms, CPU %.1f ms\n",
                cov == Coverage::Centre ? "centre" : "conservative", n, w, h,
                std::chrono::duration<double, std::milli>(t1 - t0).count(),
                std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  test::expectNoValidationMessages();
}

TEST(GpuRaster, WidestImageStaysExact) {
  // The viewport is centred on the image with a power-of-two half range; at the largest size the
  // corners reach the range's ends, where float spacing is coarsest.
  gpu::CounterRaster raster(ctx());
  const uint32_t limit = std::min(ctx().properties().limits.maxViewportDimensions[0],
                                  ctx().properties().limits.maxFramebufferWidth);
  uint32_t w = 1;
  while (w * 2 <= limit) w *= 2;
  const uint32_t h = 6;
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<glm::vec2> tris;
  for (int i = 0; i < 4000; ++i) {
    const float x = (i % 2 ? float(w) - 40 : 0) + u(rng) * 40;  // both ends of the image
    const glm::vec2 o(x, u(rng) * h);
    for (int k = 0; k < 3; ++k) {
      glm::vec2 p = o + glm::vec2(u(rng) * 6 - 3, u(rng) * 6 - 3);
      if (i % 3 == 0) p = glm::round(p * 256.0f) / 256.0f;
      if (i % 5 == 0) p = glm::floor(p) + 0.5f;
      tris.push_back(p);
    }
  }
  for (Coverage cov : {Coverage::Centre, Coverage::Conservative}) {
    const auto g = raster.count(tris, w, h, cov);
    const auto c = gpu::countTrianglesCpu(tris, w, h, cov, raster.subPixelBits());
    EXPECT_EQ(mismatches(g, c, w), 0u) << w << " wide";
    EXPECT_GT(total(c), 5000u);
  }
  test::expectNoValidationMessages();
}
