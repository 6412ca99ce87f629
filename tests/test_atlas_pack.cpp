// Chart packer tests: random chart sets are packed and then checked by an independent exact
// checker (integer arithmetic on the evaluator's 1/65536-texel grid, separating axes), not by
// the packer's own rasteriser.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <random>
#include <vector>

#include "atlas/pack.h"
#include "radatlas/common.h"
#include "support/test_support.h"

using radatlas::atlas::PackChart;
using radatlas::atlas::PackOptions;
using radatlas::atlas::PackResult;
using radatlas::atlas::Placement;

namespace {

// ------------------------------------------------------------------ random charts
struct Gen {
  std::mt19937_64 rng;
  explicit Gen(uint64_t seed) : rng(seed) {}
  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  int pick(int n) { return int(std::uniform_int_distribution<int>(0, n - 1)(rng)); }

  static void quad(std::vector<glm::dvec2>& t, glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 d) {
    t.insert(t.end(), {a, b, c, a, c, d});
  }
  // A chart of roughly unit size; `kind` picks the shape family.
  std::vector<glm::dvec2> shape(int kind) {
    std::vector<glm::dvec2> t;
    switch (kind) {
      case 0: {  // random triangle
        for (int k = 0; k < 3; ++k) t.emplace_back(uni(0, 1), uni(0, 1));
        break;
      }
      case 1: {  // rectangle
        double w = uni(0.2, 1), h = uni(0.2, 1);
        quad(t, {0, 0}, {w, 0}, {w, h}, {0, h});
        break;
      }
      case 2: {  // L-shape: leaves an empty corner for others
        double a = uni(0.1, 0.5);
        quad(t, {0, 0}, {1, 0}, {1, a}, {0, a});
        quad(t, {0, a}, {a, a}, {a, 1}, {0, 1});
        break;
      }
      case 3: {  // ring with a hole
        int n = 8 + pick(17);
        double r0 = uni(0.2, 0.4), r1 = 0.5;
        for (int i = 0; i < n; ++i) {
          double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
          glm::dvec2 p0(std::cos(a0), std::sin(a0)), p1(std::cos(a1), std::sin(a1));
          quad(t, r0 * p0, r1 * p0, r1 * p1, r0 * p1);
        }
        break;
      }
      case 4: {  // thin sliver
        double len = uni(0.5, 1), wid = uni(1e-4, 2e-2);
        t.insert(t.end(), {{0, 0}, {len, wid * 0.5}, {0, wid}});
        break;
      }
      case 5: {  // comb: three teeth
        double tw = uni(0.1, 0.25);
        quad(t, {0, 0}, {1, 0}, {1, tw}, {0, tw});
        for (int k = 0; k < 3; ++k) {
          double x = k * (1 - tw) / 2;
          quad(t, {x, tw}, {x + tw, tw}, {x + tw, 1}, {x, 1});
        }
        break;
      }
      default: {  // degenerate triangles among normal ones: a segment and a point
        t.insert(t.end(), {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {0.5, 0.5}, {1, 1}, {0.2, 0.8}, {0.2, 0.8}, {0.2, 0.8}});
        break;
      }
    }
    return t;
  }

  // n charts: sizes log-uniform over two decades, a share of sub-texel ones, random rotation and
  // position (the packer must not care where a chart's UVs start).
  std::vector<PackChart> charts(int n, double tinyShare = 0.1) {
    std::vector<PackChart> out(n);
    for (int i = 0; i < n; ++i) {
      int kind = pick(7);
      auto t = shape(kind);
      double size = std::exp(uni(std::log(0.05), std::log(1.0)));
      if (uni(0, 1) < tinyShare) size = uni(1e-5, 3e-3);
      double a = uni(0, 2 * M_PI), c = std::cos(a), s = std::sin(a);
      glm::dvec2 off(uni(-50, 50), uni(-50, 50));
      for (auto& p : t) {
        glm::dvec2 q = p * size;
        q = glm::dvec2(c * q.x - s * q.y, s * q.x + c * q.y) + off;
        out[i].uv.emplace_back(float(q.x), float(q.y));
      }
    }
    return out;
  }
};

// ------------------------------------------------------------------ independent exact checker
constexpr int64_t kSnap = 65536;

// What an evaluator sees: UVs normalised by the page size as floats (as written to a file with
// %.9g, exact for floats), read back and snapped to 1/65536 texel.
std::vector<std::array<int64_t, 2>> snappedCorners(const PackChart& c, const PackResult& r, const Placement& p) {
  auto placed = radatlas::atlas::placeChart(c, r.scale, p);
  std::vector<std::array<int64_t, 2>> out;
  for (auto q : placed) {
    float u = q.x / float(r.width), v = q.y / float(r.height);
    out.push_back({std::llround(double(u) * r.width * kSnap), std::llround(double(v) * r.height * kSnap)});
  }
  return out;
}

// Closed triangle meets the open texel square (i, j)? Separating axes, exact in 128-bit integers.
bool touches(const std::array<int64_t, 2>* t, int64_t i, int64_t j) {
  using I = __int128;
  const int64_t sx0 = i * kSnap, sx1 = (i + 1) * kSnap, sy0 = j * kSnap, sy1 = (j + 1) * kSnap;
  int64_t tx0 = std::min({t[0][0], t[1][0], t[2][0]}), tx1 = std::max({t[0][0], t[1][0], t[2][0]});
  int64_t ty0 = std::min({t[0][1], t[1][1], t[2][1]}), ty1 = std::max({t[0][1], t[1][1], t[2][1]});
  if (!(tx1 > sx0 && tx0 < sx1 && ty1 > sy0 && ty0 < sy1)) return false;
  for (int e = 0; e < 3; ++e) {
    const auto &a = t[e], &b = t[(e + 1) % 3];
    I nx = -(I(b[1]) - a[1]), ny = I(b[0]) - a[0];
    if (nx == 0 && ny == 0) continue;
    I tmin = 0, tmax = 0;
    for (int k = 0; k < 3; ++k) {
      I d = nx * t[k][0] + ny * t[k][1];
      if (k == 0 || d < tmin) tmin = d;
      if (k == 0 || d > tmax) tmax = d;
    }
    I smin = 0, smax = 0;
    const int64_t cx[4] = {sx0, sx1, sx0, sx1}, cy[4] = {sy0, sy0, sy1, sy1};
    for (int k = 0; k < 4; ++k) {
      I d = nx * cx[k] + ny * cy[k];
      if (k == 0 || d < smin) smin = d;
      if (k == 0 || d > smax) smax = d;
    }
    if (!(tmax > smin && tmin < smax)) return false;
  }
  return true;
}

struct CheckResult {
  int64_t outside = 0;       // touched texels outside the page
  int64_t conflicts = 0;     // touched texel pairs of different charts closer than padding + 1
  int64_t touched = 0;
  int64_t chartsWithoutTexel = 0;
};

CheckResult check(const std::vector<PackChart>& charts, const PackResult& r, int pad) {
  CheckResult cr;
  const int W = int(r.width), H = int(r.height);
  std::vector<std::vector<int>> label(r.pages, std::vector<int>(size_t(W) * H, -1));
  for (size_t c = 0; c < charts.size(); ++c) {
    if (charts[c].uv.size() < 3) continue;
    const Placement& p = r.placements[c];
    EXPECT_LT(p.page, r.pages);
    if (p.page >= r.pages) continue;
    auto& lab = label[p.page];
    auto s = snappedCorners(charts[c], r, p);
    int64_t mine = 0;
    for (size_t t = 0; t + 2 < s.size(); t += 3) {
      int64_t x0 = std::min({s[t][0], s[t + 1][0], s[t + 2][0]}), x1 = std::max({s[t][0], s[t + 1][0], s[t + 2][0]});
      int64_t y0 = std::min({s[t][1], s[t + 1][1], s[t + 2][1]}), y1 = std::max({s[t][1], s[t + 1][1], s[t + 2][1]});
      auto fl = [](int64_t v) { return v >= 0 ? v / kSnap : -((-v + kSnap - 1) / kSnap); };
      for (int64_t j = fl(y0) - 1; j <= fl(y1) + 1; ++j)
        for (int64_t i = fl(x0) - 1; i <= fl(x1) + 1; ++i) {
          if (!touches(&s[t], i, j)) continue;
          if (i < 0 || j < 0 || i >= W || j >= H) {
            ++cr.outside;
            continue;
          }
          int& l = lab[size_t(j) * W + i];
          if (l == int(c)) continue;
          if (l >= 0) ++cr.conflicts;  // two charts on one texel
          l = int(c);
          ++mine;
        }
    }
    cr.touched += mine;
    if (mine == 0) ++cr.chartsWithoutTexel;
  }
  // Gutter: no texel of another chart within Chebyshev distance pad of a touched texel.
  for (const auto& lab : label)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        int l = lab[size_t(y) * W + x];
        if (l < 0) continue;
        for (int dy = -pad; dy <= pad; ++dy)
          for (int dx = -pad; dx <= pad; ++dx) {
            int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= W || yy >= H) continue;
            int m = lab[size_t(yy) * W + xx];
            if (m >= 0 && m != l) ++cr.conflicts;
          }
      }
  return cr;
}

// Texel centres strictly inside some triangle of chart c as placed (snapped corners, exact).
int64_t centresOf(const PackChart& c, const PackResult& r, const Placement& p) {
  using I = __int128;
  auto s = snappedCorners(c, r, p);
  std::set<std::pair<int64_t, int64_t>> seen;
  for (size_t t = 0; t + 2 < s.size(); t += 3) {
    const auto *a = &s[t][0], *b = &s[t + 1][0], *d = &s[t + 2][0];
    const I area = (I(b[0]) - a[0]) * (I(d[1]) - a[1]) - (I(b[1]) - a[1]) * (I(d[0]) - a[0]);
    if (area == 0) continue;
    const int64_t x0 = std::min({a[0], b[0], d[0]}) / kSnap - 1, x1 = std::max({a[0], b[0], d[0]}) / kSnap + 1;
    const int64_t y0 = std::min({a[1], b[1], d[1]}) / kSnap - 1, y1 = std::max({a[1], b[1], d[1]}) / kSnap + 1;
    for (int64_t j = y0; j <= y1; ++j)
      for (int64_t i = x0; i <= x1; ++i) {
        const int64_t cx = i * kSnap + kSnap / 2, cy = j * kSnap + kSnap / 2;
        const int64_t* q[3] = {a, b, d};
        bool in = true;
        for (int e = 0; e < 3 && in; ++e) {
          const int64_t *u = q[e], *v = q[(e + 1) % 3];
          const I o = (I(v[0]) - u[0]) * (I(cy) - u[1]) - (I(v[1]) - u[1]) * (I(cx) - u[0]);
          in = area > 0 ? o > 0 : o < 0;
        }
        if (in) seen.insert({i, j});
      }
  }
  return int64_t(seen.size());
}

double totalArea(const std::vector<PackChart>& charts) {
  double a = 0;
  for (const auto& c : charts)
    for (size_t t = 0; t + 2 < c.uv.size(); t += 3) {
      glm::dvec2 p0 = c.uv[t], p1 = c.uv[t + 1], p2 = c.uv[t + 2];
      a += std::abs((p1.x - p0.x) * (p2.y - p0.y) - (p1.y - p0.y) * (p2.x - p0.x)) * 0.5;
    }
  return a;
}

bool samePlacements(const PackResult& a, const PackResult& b) {
  if (a.scale != b.scale || a.width != b.width || a.height != b.height || a.pages != b.pages ||
      a.placements.size() != b.placements.size())
    return false;
  for (size_t i = 0; i < a.placements.size(); ++i) {
    const Placement &p = a.placements[i], &q = b.placements[i];
    if (p.page != q.page || p.rotation != q.rotation || std::memcmp(&p.offset, &q.offset, sizeof p.offset) != 0 ||
        std::memcmp(&p.angle, &q.angle, sizeof p.angle) != 0)
      return false;
  }
  return true;
}

}  // namespace

// ------------------------------------------------------------------ tests
TEST(AtlasPack, FixedRandomChartsHaveNoConflicts) {
  struct Case {
    uint64_t seed;
    int n;
    uint32_t w, h;
    float pad;
    double tiny;
  };
  const Case cases[] = {{1, 40, 256, 256, 2, 0.1},  {2, 120, 512, 512, 2, 0.2}, {3, 60, 384, 200, 1, 0.1},
                        {4, 80, 256, 256, 0, 0.1},  {5, 50, 300, 300, 3, 0.3},  {6, 200, 512, 512, 2, 0.5},
                        {7, 30, 128, 256, 2.5f, 0.0},
                        // Non-square and odd page shapes (issue 9: every shape holds the same guarantees).
                        {8, 150, 1000, 1537, 2, 0.2}, {9, 60, 317, 129, 2, 0.1}, {10, 100, 1537, 1000, 1.5f, 0.3}};
  for (const Case& c : cases) {
    SCOPED_TRACE("seed " + std::to_string(c.seed));
    Gen g(c.seed);
    auto charts = g.charts(c.n, c.tiny);
    PackOptions o;
    o.width = c.w;
    o.height = c.h;
    o.padding = c.pad;
    PackResult r = radatlas::atlas::packFixed(charts, o);
    EXPECT_EQ(r.pages, 1u);
    EXPECT_EQ(r.width, c.w);
    EXPECT_EQ(r.height, c.h);
    ASSERT_GT(r.scale, 0.0f);
    CheckResult cr = check(charts, r, int(std::ceil(c.pad)));
    EXPECT_EQ(cr.outside, 0);
    EXPECT_EQ(cr.conflicts, 0);
    EXPECT_EQ(cr.chartsWithoutTexel, 0);
    // The scale search must not stop far short: real UV area should fill a fair share of the page
    // (sub-texel charts and gutters take the rest).
    double fill = double(r.scale) * r.scale * totalArea(charts) / (double(c.w) * c.h);
    EXPECT_GT(fill, c.tiny >= 0.5 ? 0.2 : 0.3);
    EXPECT_LE(fill, 1.0);
  }
}

TEST(AtlasPack, FixedScaleIsMaximalForSimpleCases) {
  // One unit square in 64x64: its footprint is side*scale + 1 texels at best, so the best scale is
  // just under 64 (63 + 1 - margins); the search stops within 0.5%.
  PackChart sq;
  sq.uv = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  PackOptions o;
  o.width = o.height = 64;
  o.padding = 2;
  PackResult r = radatlas::atlas::packFixed({sq}, o);
  EXPECT_GE(r.scale, 62.6f);
  EXPECT_LT(r.scale, 64.0f);
  EXPECT_EQ(check({sq}, r, 2).conflicts, 0);
  EXPECT_EQ(check({sq}, r, 2).outside, 0);
  // Four squares: two per row, gutter of 2 texels: 2*(s+1) + 2 <= 64 -> s <= 30 (plus margins).
  std::vector<PackChart> four(4, sq);
  PackResult r4 = radatlas::atlas::packFixed(four, o);
  EXPECT_GE(r4.scale, 29.0f);
  EXPECT_LE(r4.scale, 31.0f);
  CheckResult c4 = check(four, r4, 2);
  EXPECT_EQ(c4.conflicts, 0);
  EXPECT_EQ(c4.outside, 0);
  // A rectangle 4:1 in a 256x64 page: it must be turned to lie along the long side.
  PackChart tall;
  tall.uv = {{0, 0}, {1, 0}, {1, 4}, {0, 0}, {1, 4}, {0, 4}};
  o.width = 256;
  o.height = 64;
  PackResult rt = radatlas::atlas::packFixed({tall}, o);
  EXPECT_GE(rt.scale, 62.0f);
  EXPECT_EQ(check({tall}, rt, 2).outside, 0);
}

TEST(AtlasPack, ScaleFloorStopsSearchesThatCannotReachIt) {
  // Four unit squares in 64x64 pack at a scale of about 30 (FixedScaleIsMaximalForSimpleCases).
  PackChart sq;
  sq.uv = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  const std::vector<PackChart> four(4, sq);
  PackOptions o;
  o.width = o.height = 64;
  o.padding = 2;
  const PackResult free = radatlas::atlas::packFixed(four, o);
  ASSERT_GT(free.scale, 29.0f);
  // A floor under the reachable scale: a packing at or above the floor, as exact as any.
  o.scaleFloor = 0.97 * free.scale;
  const PackResult under = radatlas::atlas::packFixed(four, o);
  EXPECT_FALSE(under.belowFloor);
  EXPECT_GE(under.scale, float(o.scaleFloor));
  EXPECT_GE(under.scale, 0.995f * free.scale);
  CheckResult cu = check(four, under, 2);
  EXPECT_EQ(cu.conflicts, 0);
  EXPECT_EQ(cu.outside, 0);
  // A floor between the reachable scale and the area's bound: the floor fails with both chart
  // orders (few charts), and the search stops there.
  o.scaleFloor = 1.03 * free.scale;
  const PackResult over = radatlas::atlas::packFixed(four, o);
  EXPECT_TRUE(over.belowFloor);
  EXPECT_EQ(over.scale, 0.0f);
  EXPECT_LE(over.trials, 2u);
  EXPECT_LT(over.trials, free.trials);
  // A floor over what the charts' area allows (4 s^2 <= 64^2, s <= 32): no trial at all.
  o.scaleFloor = 33.0;
  const PackResult none = radatlas::atlas::packFixed(four, o);
  EXPECT_TRUE(none.belowFloor);
  EXPECT_EQ(none.trials, 0u);
  // More charts than kProbeCharts (no second opinions): one failure at the floor ends it.
  Gen g(11);
  const auto many = g.charts(300, 0.2);
  PackOptions om;
  om.width = om.height = 512;
  const PackResult mFree = radatlas::atlas::packFixed(many, om);
  om.scaleFloor = 1.05 * mFree.scale;
  const PackResult mOver = radatlas::atlas::packFixed(many, om);
  EXPECT_TRUE(mOver.belowFloor);
  EXPECT_LT(mOver.trials, mFree.trials);
  EXPECT_LE(mOver.trials, 4u);  // the estimates' round, then the floor's (raised from under it)
  om.scaleFloor = 0.95 * mFree.scale;
  const PackResult mUnder = radatlas::atlas::packFixed(many, om);
  EXPECT_FALSE(mUnder.belowFloor);
  EXPECT_GE(mUnder.scale, 0.98f * mFree.scale);
  EXPECT_EQ(check(many, mUnder, 2).conflicts, 0);
}

TEST(AtlasPack, RotatedChartIsAlignedToItsMinimalRectangle) {
  PackChart c;
  const double a = 0.3;
  auto rot = [&](double x, double y) {
    return glm::vec2(float(std::cos(a) * x - std::sin(a) * y), float(std::sin(a) * x + std::cos(a) * y));
  };
  c.uv = {rot(0, 0), rot(2, 0), rot(2, 1), rot(0, 0), rot(2, 1), rot(0, 1)};
  EXPECT_NEAR(radatlas::atlas::minimalRectangleAngle(c), -0.3, 1e-5);
  PackOptions o;
  o.width = 128;
  o.height = 64;
  PackResult r = radatlas::atlas::packFixed({c}, o);
  // Aligned, a 2x1 rectangle fills a 2:1 page: scale close to 63.
  EXPECT_GT(r.scale, 60.0f);
  EXPECT_EQ(check({c}, r, 2).conflicts, 0);
  EXPECT_EQ(check({c}, r, 2).outside, 0);
}

TEST(AtlasPack, ScaledUsesSeveralPagesWhenNeeded) {
  Gen g(11);
  auto charts = g.charts(150, 0.1);
  PackOptions o;
  o.width = o.height = 128;
  o.padding = 2;
  // Density chosen so that the UV area alone is about 2.5 pages.
  double s = std::sqrt(2.5 * 128 * 128 / totalArea(charts));
  PackResult r = radatlas::atlas::packScaled(charts, float(s), o);
  EXPECT_GE(r.pages, 3u);
  EXPECT_EQ(r.width, 128u);
  EXPECT_EQ(r.height, 128u);
  EXPECT_FLOAT_EQ(r.scale, float(s));
  CheckResult cr = check(charts, r, 2);
  EXPECT_EQ(cr.outside, 0);
  EXPECT_EQ(cr.conflicts, 0);
  EXPECT_EQ(cr.chartsWithoutTexel, 0);
  for (const auto& p : r.placements) EXPECT_LT(p.page, r.pages);
}

TEST(AtlasPack, ScaledRefusalSaysTheChartsSizeAndTheDensityThatFits) {
  // A triangle 10 units long at 60 texels per unit on 128^2 pages: 600 texels, no page holds it.
  // The refusal named an internal chart number; it now gives the chart's size and a density that
  // fits, and that density packs.
  std::vector<PackChart> charts(1);
  charts[0].uv = {{0, 0}, {10, 0}, {0, 0.5f}};
  PackOptions o;
  o.width = o.height = 128;
  o.padding = 2;
  const std::string e = radatlas::test::errorOf([&] { radatlas::atlas::packScaled(charts, 60.0f, o); });
  EXPECT_EQ(e.rfind("atlas packing: a chart of 1 triangle (", 0), 0u) << e;
  EXPECT_NE(e.find(") is larger than a 128x128 page at 60 texels per unit; it fits at "), std::string::npos) << e;
  const size_t at = e.find("it fits at ") + 11;
  const float fit = std::stof(e.substr(at));
  EXPECT_GT(fit, 10.0f);
  const PackResult r = radatlas::atlas::packScaled(charts, fit, o);
  EXPECT_EQ(r.pages, 1u);
}

TEST(AtlasPack, ScaledPagesOfOddNonSquareShape) {
  Gen g(13);
  auto charts = g.charts(120, 0.2);
  PackOptions o;
  o.width = 301;
  o.height = 517;
  o.padding = 2;
  double s = std::sqrt(1.6 * 301 * 517 / totalArea(charts));
  PackResult r = radatlas::atlas::packScaled(charts, float(s), o);
  EXPECT_GE(r.pages, 2u);
  EXPECT_EQ(r.width, 301u);
  EXPECT_EQ(r.height, 517u);
  CheckResult cr = check(charts, r, 2);
  EXPECT_EQ(cr.outside, 0);
  EXPECT_EQ(cr.conflicts, 0);
  EXPECT_EQ(cr.chartsWithoutTexel, 0);
}

TEST(AtlasPack, MinimumFootprintGivesEveryChartTexelCentres) {
  // Half the charts are sub-texel specks: without the minimum many cover no texel centre; with it
  // every chart covers at least N, and the packing stays exact (shifted and grown charts are
  // rasterised as placed).
  Gen g(21);
  auto charts = g.charts(160, 0.5);
  for (const uint32_t need : {0u, 1u, 3u}) {
    SCOPED_TRACE(need);
    PackOptions o;
    o.width = 433;
    o.height = 257;
    o.padding = 2;
    o.minChartTexels = need;
    const PackResult r = radatlas::atlas::packFixed(charts, o);
    CheckResult cr = check(charts, r, 2);
    EXPECT_EQ(cr.outside, 0);
    EXPECT_EQ(cr.conflicts, 0);
    size_t under = 0, without = 0, grown = 0;
    for (size_t c = 0; c < charts.size(); ++c) {
      if (totalArea({charts[c]}) == 0) continue;
      const int64_t n = centresOf(charts[c], r, r.placements[c]);
      under += n < int64_t(need);
      without += n == 0;
      grown += r.placements[c].grow > 1.0f;
    }
    if (need == 0) {
      EXPECT_GT(without, 10u);  // the case needs the rule
    } else {
      EXPECT_EQ(under, 0u);
      EXPECT_GT(grown, 0u);
    }
    // The same with packScaled.
    const PackResult rs = radatlas::atlas::packScaled(charts, r.scale * 0.9f, o);
    EXPECT_EQ(check(charts, rs, 2).conflicts, 0);
    for (size_t c = 0; c < charts.size() && need; ++c)
      if (totalArea({charts[c]}) > 0) {
        EXPECT_GE(centresOf(charts[c], rs, rs.placements[c]), int64_t(need));
      }
  }
}

TEST(AtlasPack, EighthTurnsStayExactAndKeepTexelCentres) {
  // Random sets (rings, combs, L-shapes and triangles are irregular: they also try 45 degrees)
  // packed with eighth turns, square and odd pages: the independent checker finds no conflict,
  // every chart keeps its texel centres, and some charts do use an eighth turn.
  const uint32_t sizes[3][2] = {{512, 512}, {1000, 1537}, {317, 129}};
  size_t eighths = 0;
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    Gen g(40 + uint64_t(k));
    auto charts = g.charts(90, 0.3);
    PackOptions o;
    o.width = sizes[k][0];
    o.height = sizes[k][1];
    o.padding = 2;
    o.minChartTexels = 1;
    o.eighthTurns = true;
    const PackResult r = radatlas::atlas::packFixed(charts, o);
    const CheckResult cr = check(charts, r, 2);
    EXPECT_EQ(cr.outside, 0);
    EXPECT_EQ(cr.conflicts, 0);
    EXPECT_EQ(cr.chartsWithoutTexel, 0);
    for (size_t c = 0; c < charts.size(); ++c) {
      if (totalArea({charts[c]}) > 0) {
        EXPECT_GE(centresOf(charts[c], r, r.placements[c]), 1) << c;
      }
      // The angle a placement records is its chart's minimal-rectangle angle, or that plus 45 degrees.
      const float base = radatlas::atlas::minimalRectangleAngle(charts[c]);
      const float extra = r.placements[c].angle - base;
      EXPECT_TRUE(extra == 0.0f || std::abs(extra - 0.785398163f) < 1e-6f) << c << " " << extra;
      eighths += extra != 0.0f;
    }
    // The same with packScaled.
    const PackResult rs = radatlas::atlas::packScaled(charts, r.scale * 0.9f, o);
    EXPECT_EQ(check(charts, rs, 2).conflicts, 0);
  }
  EXPECT_GT(eighths, 0u);
}

TEST(AtlasPack, MinimumFootprintThickensSliversThatGrowingCannotReach) {
  // One-triangle slivers 40 texels long and a millionth of a texel high (a zero-area triangle's
  // chart): uniform growth would have to make them about a thousand times longer than the page
  // to cover a texel centre, so they are scaled across their thin axis only.
  std::vector<PackChart> charts;
  for (int i = 0; i < 6; ++i) {
    PackChart c;
    const float len = 40.0f + float(i), h = 1e-6f * float(1 + i);
    c.uv = {{0.0f, 0.0f}, {len, 0.0f}, {0.3f * len, h}};
    if (i % 2) for (glm::vec2& q : c.uv) q = glm::vec2(q.y, q.x);  // thin along x
    charts.push_back(c);
  }
  PackChart square;
  square.uv = {{0, 0}, {30, 0}, {30, 30}, {0, 0}, {30, 30}, {0, 30}};
  charts.push_back(square);
  PackOptions o;
  o.width = o.height = 128;
  o.padding = 2;
  o.minChartTexels = 1;
  const PackResult r = radatlas::atlas::packScaled(charts, 1.0f, o);
  EXPECT_EQ(check(charts, r, 2).conflicts, 0);
  EXPECT_EQ(check(charts, r, 2).outside, 0);
  for (size_t c = 0; c + 1 < charts.size(); ++c) {
    SCOPED_TRACE(c);
    EXPECT_GE(centresOf(charts[c], r, r.placements[c]), 1);
    EXPECT_EQ(r.placements[c].grow, 1.0f);
    const glm::vec2 t = r.placements[c].thicken;
    EXPECT_EQ(c % 2 ? t.y : t.x, 1.0f);  // only the thin axis
    EXPECT_GT(c % 2 ? t.x : t.y, 1.0f);
  }
  EXPECT_EQ(r.placements.back().thicken, glm::vec2(1.0f));
  // Without the minimum nothing is thickened and the slivers cover no centre.
  o.minChartTexels = 0;
  const PackResult r0 = radatlas::atlas::packScaled(charts, 1.0f, o);
  for (size_t c = 0; c + 1 < charts.size(); ++c) {
    EXPECT_EQ(r0.placements[c].thicken, glm::vec2(1.0f));
    EXPECT_EQ(centresOf(charts[c], r0, r0.placements[c]), 0);
  }
}

TEST(AtlasPack, ScaledSinglePageIsShrunk) {
  Gen g(12);
  auto charts = g.charts(60, 0.1);
  PackOptions o;
  o.width = o.height = 4096;
  double s = std::sqrt(0.3 * 256 * 256 / totalArea(charts));
  PackResult r = radatlas::atlas::packScaled(charts, float(s), o);
  EXPECT_EQ(r.pages, 1u);
  EXPECT_LE(r.width, 400u);
  EXPECT_LE(r.height, 400u);
  CheckResult cr = check(charts, r, 2);
  EXPECT_EQ(cr.outside, 0);
  EXPECT_EQ(cr.conflicts, 0);
}

TEST(AtlasPack, Deterministic) {
  Gen g(21);
  auto charts = g.charts(100, 0.2);
  PackOptions o;
  o.width = o.height = 512;
  PackResult a = radatlas::atlas::packFixed(charts, o), b = radatlas::atlas::packFixed(charts, o);
  EXPECT_TRUE(samePlacements(a, b));
  // The trial packings of a round run on two threads or one: the same result either way.
  PackOptions o1 = o, o2 = o;
  o1.threads = 1;
  o2.threads = 2;
  PackResult a1 = radatlas::atlas::packFixed(charts, o1), a2 = radatlas::atlas::packFixed(charts, o2);
  EXPECT_TRUE(samePlacements(a, a1));
  EXPECT_TRUE(samePlacements(a1, a2));
  EXPECT_EQ(a1.scale, a2.scale);
  EXPECT_EQ(a1.trials, a2.trials);
  PackResult c = radatlas::atlas::packScaled(charts, a.scale * 0.7f, o);
  PackResult d = radatlas::atlas::packScaled(charts, a.scale * 0.7f, o);
  EXPECT_TRUE(samePlacements(c, d));
}

TEST(AtlasPack, ManyTinyChartsStillPack) {
  // Sliver-heavy CAD meshes give hundreds of sub-texel charts: each still needs a texel + gutter.
  Gen g(31);
  auto charts = g.charts(400, 0.9);
  PackOptions o;
  o.width = o.height = 256;
  PackResult r = radatlas::atlas::packFixed(charts, o);
  CheckResult cr = check(charts, r, 2);
  EXPECT_EQ(cr.conflicts, 0);
  EXPECT_EQ(cr.outside, 0);
  EXPECT_EQ(cr.chartsWithoutTexel, 0);
}

TEST(AtlasPack, BadInputThrows) {
  PackChart sq;
  sq.uv = {{0, 0}, {1, 0}, {1, 1}};
  PackOptions o;
  o.width = 0;
  EXPECT_THROW(radatlas::atlas::packFixed({sq}, o), radatlas::Error);
  o.width = 64;
  o.padding = -1;
  EXPECT_THROW(radatlas::atlas::packFixed({sq}, o), radatlas::Error);
  o.padding = 2;
  EXPECT_THROW(radatlas::atlas::packScaled({sq}, 0.0f, o), radatlas::Error);
  EXPECT_THROW(radatlas::atlas::packScaled({sq}, 1000.0f, o), radatlas::Error);  // chart over a page
  PackChart bad;
  bad.uv = {{0, 0}, {NAN, 0}, {1, 1}};
  EXPECT_THROW(radatlas::atlas::packFixed({bad}, o), radatlas::Error);
  // 100 charts need at least 100 texels plus gutters: a 16x16 page cannot hold them.
  o.width = o.height = 16;
  std::vector<PackChart> many(100, sq);
  EXPECT_THROW(radatlas::atlas::packFixed(many, o), radatlas::Error);
  // Empty input: nothing to place.
  o.width = o.height = 64;
  PackResult e = radatlas::atlas::packFixed({}, o);
  EXPECT_EQ(e.pages, 1u);
  EXPECT_TRUE(e.placements.empty());
}

TEST(AtlasPack, CheckerSeesGutterViolations) {
  // The checker itself must be able to fail: two squares packed, then the second moved to leave
  // only padding - 1 empty texels (and then none) between their touched texels.
  PackChart sq;
  sq.uv = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  PackOptions o;
  o.width = o.height = 64;
  o.alignToMinimalRectangle = false;
  o.rotate90 = false;
  std::vector<PackChart> two(2, sq);
  PackResult r = radatlas::atlas::packScaled(two, 10.5f, o);
  ASSERT_EQ(check(two, r, 2).conflicts, 0);
  // Square at x in [X, X + 10.5] touches texels X .. X + 10 (X integer): put the second one so
  // that one (then zero) empty columns remain.
  r.width = r.height = 64;
  r.placements[0].offset = {2.0f, 2.0f};
  r.placements[1].offset = {2.0f + 12.0f, 2.0f};  // touched 2..12 and 14..24: one empty column
  EXPECT_GT(check(two, r, 2).conflicts, 0);
  r.placements[1].offset = {2.0f + 13.0f, 2.0f};  // two empty columns: distance 3, allowed
  EXPECT_EQ(check(two, r, 2).conflicts, 0);
  r.placements[1].offset = {2.0f + 5.0f, 2.0f};   // overlap
  EXPECT_GT(check(two, r, 2).conflicts, 0);
  r.placements[1].offset = {60.0f, 2.0f};         // sticks out of the page
  EXPECT_GT(check(two, r, 2).outside, 0);
}

TEST(AtlasPack, AcceleratedSearchFindsTheExhaustiveFirstFit) {
  // The row filters, band levels, skips and resume cache only prune positions that cannot fit:
  // the placements must be exactly those of trying every position in scanline order.
  struct Case {
    uint64_t seed;
    int n;
    uint32_t w, h;
    float pad, fill;
    double tiny;
  };
  const Case cases[] = {{41, 40, 160, 160, 2, 0.5f, 0.2}, {42, 60, 200, 120, 1, 0.55f, 0.3}, {43, 30, 128, 128, 0, 0.6f, 0.1},
                        {44, 25, 150, 150, 4, 0.35f, 0.2}, {46, 80, 256, 256, 2, 0.5f, 0.1}, {47, 80, 300, 200, 2, 0.45f, 0.1}};
  for (const Case& c : cases) {
    SCOPED_TRACE("seed " + std::to_string(c.seed));
    Gen g(c.seed);
    auto charts = g.charts(c.n, c.tiny);
    PackOptions o;
    o.width = c.w;
    o.height = c.h;
    o.padding = c.pad;
    const float s = float(std::sqrt(c.fill * c.w * c.h / totalArea(charts)));
    PackResult fast = radatlas::atlas::packScaled(charts, s, o);
    o.exhaustiveSearch = true;
    PackResult slow = radatlas::atlas::packScaled(charts, s, o);
    EXPECT_TRUE(samePlacements(fast, slow));
    EXPECT_EQ(check(charts, fast, int(std::ceil(c.pad))).conflicts, 0);
  }
  Gen g(45);
  auto charts = g.charts(20, 0.2);
  PackOptions o;
  o.width = o.height = 96;
  PackResult fast = radatlas::atlas::packFixed(charts, o);
  o.exhaustiveSearch = true;
  PackResult slow = radatlas::atlas::packFixed(charts, o);
  EXPECT_TRUE(samePlacements(fast, slow));
}

TEST(AtlasPack, ChartsFarFromTheOriginPackOrThrow) {
  // UVs a million texels from the origin still pack exactly (the offset is a float integer);
  // beyond 2^24 texels an integer offset would round, so the packer refuses with an Error.
  PackChart sq;
  sq.uv = {{1e4f, 1e4f}, {1e4f + 1, 1e4f}, {1e4f + 1, 1e4f + 1}, {1e4f, 1e4f}, {1e4f + 1, 1e4f + 1}, {1e4f, 1e4f + 1}};
  std::vector<PackChart> two(2, sq);
  two[1].uv[0].x -= 0.5f;  // not identical
  PackOptions o;
  o.width = o.height = 256;
  PackResult r = radatlas::atlas::packScaled(two, 100.0f, o);
  CheckResult cr = check(two, r, 2);
  EXPECT_EQ(cr.conflicts, 0);
  EXPECT_EQ(cr.outside, 0);
  EXPECT_EQ(cr.chartsWithoutTexel, 0);
  EXPECT_THROW(radatlas::atlas::packScaled(two, 5000.0f, o), radatlas::Error);  // over a page
  for (auto& c : two)
    for (auto& p : c.uv) p += glm::vec2(9e4f);  // 1e5 units * 200 texels = 2e7 texels out
  EXPECT_THROW(radatlas::atlas::packScaled(two, 200.0f, o), radatlas::Error);
  // packFixed shrinks the scale until the coordinates are exact again.
  PackResult f = radatlas::atlas::packFixed(two, o);
  EXPECT_LT(double(f.scale) * 1e5, 16777216.0);
  EXPECT_EQ(check(two, f, 2).conflicts, 0);
}
