// Chart packer: conservative footprint bitmaps, Chebyshev gutters, first-fit in scanline order.
// See pack.h for the contract. Design notes (why, not what):
// - Footprints are rasterised at an integer texel offset, so moving a chart by whole texels moves
//   its footprint exactly: what the packer tested is what the evaluator sees.
// - The page stores undilated footprints; the chart being placed is tested with its footprint
//   dilated by the padding. A conflict then is exactly "two charts' touched texels closer than
//   padding + 1" (Chebyshev).
// - First-fit in scanline order is sped up without changing its result (a test compares it with
//   the exhaustive scan): band levels (row R of level k = OR of 2^k page rows) with their longest
//   free runs, against the chart's "cores" (longest run common to 2^k consecutive rows): a band
//   that cannot host its core rules out this Y and the Ys above it whose bands have cores as long;
//   X candidates are the starts of free runs long enough for the longest core (found by walking the
//   row's free runs); a conflict skips X past the whole occupied run that the lowest
//   conflicting chart texel hit; 64-texel words throughout; and identical small footprints resume
//   where the last one was placed (occupancy only grows, so a first fit only moves forward).
#include "atlas/pack.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <span>
#include <string>

#include "atlas/chart.h"
#include "atlas/pack_packer.h"
#include "radatlas/common.h"

namespace radatlas::atlas {

namespace {

/// A density for a message: as many digits as it needs (1e+09, 40.8789), not to_string's six decimals.
std::string densityText(float scale) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", double(scale));
  return b;
}

}  // namespace

namespace packing {

Packer::Packer(const std::vector<PackChart>& c, const PackOptions& o) : charts(c), opt(o) {
  if (o.width == 0 || o.height == 0 || o.width > kMaxSide || o.height > kMaxSide)
    throw Error("atlas packing: page size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                " out of range (1..32768)");
  if (!std::isfinite(o.padding) || o.padding < 0.0f || o.padding > 4096.0f)
    throw Error("atlas packing: padding " + std::to_string(o.padding) + " out of range (0..4096)");
  pad = int(std::ceil(double(o.padding)));
  maxSide = int(std::max(o.width, o.height)) + 2;
  prep.resize(c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    Prepared& p = prep[i];
    p.chart = &c[i];
    const auto& uv = c[i].uv;
    for (const auto& q : uv)
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || std::abs(q.x) > 1e30f || std::abs(q.y) > 1e30f)
        throw Error("atlas packing: chart " + std::to_string(i) + " has a non-finite UV");
    p.empty = uv.size() < 3;
    if (p.empty) continue;
    p.angle = o.alignToMinimalRectangle ? minimalRectangleAngle(c[i]) : 0.0f;
    Frame f = makeFrame(1.0f, p.angle, 0);
    glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-lo);
    double area = 0;
    for (size_t t = 0; t + 2 < uv.size(); t += 3) {
      glm::dvec2 a = applyFrame(uv[t], f), b = applyFrame(uv[t + 1], f), cc = applyFrame(uv[t + 2], f);
      area += std::abs((b.x - a.x) * (cc.y - a.y) - (b.y - a.y) * (cc.x - a.x)) * 0.5;
      lo = glm::min(lo, glm::min(a, glm::min(b, cc)));
      hi = glm::max(hi, glm::max(a, glm::max(b, cc)));
    }
    p.area = area;
    p.box = hi - lo;
  }
  for (uint32_t i = 0; i < prep.size(); ++i)
    if (!prep[i].empty) order.push_back(i);
  // Big charts first; small ones then fill the holes left between them. "Big" by the
  // perimeter of the aligned box: on the bench it packs 1-2% denser than by area or by the
  // longer side (long thin charts go early, while there is still room along a side).
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const Prepared &pa = prep[a], &pb = prep[b];
    double ma = pa.box.x + pa.box.y, mb = pb.box.x + pb.box.y;
    if (ma != mb) return ma > mb;
    if (pa.area != pb.area) return pa.area > pb.area;
    return a < b;
  });
  orderAlt = order;
  std::stable_sort(orderAlt.begin(), orderAlt.end(), [&](uint32_t a, uint32_t b) {
    const Prepared &pa = prep[a], &pb = prep[b];
    if (pa.area != pb.area) return pa.area > pb.area;
    double ma = pa.box.x + pa.box.y, mb = pb.box.x + pb.box.y;
    if (ma != mb) return ma > mb;
    return a < b;
  });
}

int Packer::buildShapes(uint32_t i, float scale) {
  const Prepared& p = prep[i];
  const auto& uv = p.chart->uv;
  Frame f = makeFrame(scale, p.angle, 0);
  pts.resize(uv.size() / 3 * 3);
  for (size_t k = 0; k < pts.size(); ++k) pts[k] = applyFrame(uv[k], f);
  grow = 1.0f, shift = glm::vec2(0.0f), thicken = glm::vec2(1.0f);
  if (opt.minChartTexels) meetMinimumFootprint(p, scale);
  tooBig = !rasterise(pts, shapes[0], double(maxSide));
  if (tooBig) return 0;
  dilate(shapes[0], pad, scratch);
  if (!opt.rotate90) return 1;
  // Half turns only help charts whose footprint differs from its own half turn (concave parts
  // that can interlock in one way and not the other); for near-symmetric footprints they cost a
  // search for nothing.
  turnShape(shapes[0], 2, shapes[2], turnTmp);
  size_t differ = 0, cells = 0;
  for (size_t q = 0; q < shapes[0].fp.bits.size(); ++q) {
    differ += popcount64(shapes[0].fp.bits[q] ^ shapes[2].fp.bits[q]);
    cells += popcount64(shapes[0].fp.bits[q]);
  }
  const bool halfTurns = double(differ) > kHalfTurnShare * double(cells);
  deriveTurns(0, halfTurns, true);
  int n = halfTurns ? 4 : 2;
  for (int k = 0; k < 8; ++k) shapeIdx[k] = k;
  if (!halfTurns) shapeIdx[2] = 4, shapeIdx[3] = 5;
  // Eighth turns (PackOptions::eighthTurns): only for charts the minimum footprint left alone, and
  // only when the turned footprint still covers the texel centres it asks for (an eighth turn,
  // unlike a quarter turn, moves the texel grid under the chart).
  const bool irregular = p.area < kEighthTurnBoxFill * p.box.x * p.box.y;
  if (opt.eighthTurns && irregular && grow == 1.0f && shift == glm::vec2(0.0f) && thicken == glm::vec2(1.0f)) {
    const Frame f45 = makeFrame(scale, p.angle + kEighthTurn, 0);
    for (size_t k = 0; k < pts.size(); ++k) pts[k] = applyFrame(uv[k], f45);
    const bool centres = !opt.minChartTexels || centresCovered(pts, opt.minChartTexels, kCentreMargin) >= opt.minChartTexels;
    if (centres && rasterise(pts, shapes[4], double(maxSide))) {
      dilate(shapes[4], pad, scratch);
      deriveTurns(4, halfTurns, false);
      n *= 2;
    }
  }
  return n;
}

void Packer::deriveTurns(int b, bool halfTurns, bool halfFootprintDone) {
  turnShape(shapes[b], 1, shapes[b + 1], turnTmp);
  dilate(shapes[b + 1], pad, scratch);
  if (!halfTurns) return;
  if (!halfFootprintDone) turnShape(shapes[b], 2, shapes[b + 2], turnTmp);
  halfTurnDerived(shapes[b], shapes[b + 2]);
  turnShape(shapes[b + 1], 2, shapes[b + 3], turnTmp);  // three quarter turns = one, then a half
  halfTurnDerived(shapes[b + 1], shapes[b + 3]);
}

bool Packer::placeOn(Page& page, uint32_t i, int nShapes, Placement& out) {
  int bestO = -1, bestX = 0, bestY = 0;
  long bestKey = std::numeric_limits<long>::max();
  // Flattest orientation first: it tends to give the lowest top, and a low best key prunes the
  // searches of the other orientations (they stop at that height).
  int idx[8];
  for (int k = 0; k < nShapes; ++k) idx[k] = shapeIdx[k];
  std::stable_sort(idx, idx + nShapes, [&](int a, int b) { return shapes[a].dil.h < shapes[b].dil.h; });
  for (int oi = 0; oi < nShapes; ++oi) {
    const int o = idx[oi];
    const Shape& s = shapes[o];
    // Key: the top of the placed box, then x: keeps the filled region low and compact.
    int yMax = bestO < 0 ? std::numeric_limits<int>::max() : int(bestKey / (1L << 20)) - s.dil.h;
    if (yMax < 0) continue;
    int X, Y;
    if (!page.find(s, yMax, X, Y)) continue;
    long key = long(Y + s.dil.h) * (1L << 20) + X;
    if (key < bestKey || (key == bestKey && o < bestO)) {
      bestKey = key;
      bestO = o;
      bestX = X;
      bestY = Y;
    }
  }
  if (bestO < 0) return false;
  const Shape& s = shapes[bestO];
  page.place(s, bestX, bestY);
  out.rotation = uint8_t(bestO & 3);
  out.grow = grow;
  out.shift = shift;
  out.thicken = thicken;
  out.angle = prep[i].angle + (bestO >= 4 ? kEighthTurn : 0.0f);
  out.offset = glm::vec2(float(double(bestX) - s.origin.x), float(double(bestY) - s.origin.y));
  return true;
}

bool Packer::packOne(int W, int H, float scale, std::vector<Placement>& out, Page& page, bool alt) {
  page.init(W, H, pad);
  page.exhaustive = opt.exhaustiveSearch;
  out.assign(charts.size(), Placement{});
  placedArea = 0;
  for (uint32_t i : alt ? orderAlt : order) {
    int n = buildShapes(i, scale);
    if (!placeOn(page, i, n, out[i])) return false;
    placedArea += prep[i].area;
  }
  return true;
}

void Packer::meetMinimumFootprint(const Prepared& p, float scale) {
  const uint32_t need = opt.minChartTexels;
  if (centresCovered(pts, need, kCentreMargin) >= need) return;
  const auto& uv = p.chart->uv;
  auto transform = [&](float g, glm::vec2 sh) {
    const Frame f = makeFrame(scale, p.angle, 0, g, sh);
    for (size_t k = 0; k < pts.size(); ++k) pts[k] = applyFrame(uv[k], f);
  };
  // Shift first (the density stays uniform), then grow step by step (capped so that a chart
  // never outgrows a page because of this rule).
  const double texelArea = p.area * double(scale) * double(scale);
  for (int it = 0; it < 40; ++it) {
    double r;
    const glm::vec2 sh = centreShift(pts, r);
    if (!(r > 0)) break;  // only degenerate triangles: no centre can be covered
    transform(grow, sh);
    if (centresCovered(pts, need, kCentreMargin) >= need) {
      shift = sh;
      return;
    }
    // By the area the count needs, but at most doubling per step: slivers need width, not area,
    // and an area estimate would blow them up.
    const double g = std::clamp(std::sqrt(1.5 * double(need) / std::max(texelArea * grow * grow, 1e-12)), 1.125, 2.0);
    // 40 steps of at most 2 reach 1e12: a chart of 1e-9 texels per unit still gets its centre
    // (the half-page bound below is what limits real growth).
    const float next = float(std::min(double(grow) * g, 1e12));
    if (!(next > grow) || std::max(p.box.x, p.box.y) * double(scale) * next > 0.5 * maxSide) break;
    grow = next;
    transform(grow, glm::vec2(0.0f));
  }
  // A sliver (inradius far under its length): uniform growth hits the half-page cap long before
  // it is wide enough. Scale its box's shorter axis only, from the original scale, step by step,
  // at most until that side is as long as the longer one.
  {
    grow = 1.0f;
    const bool alongY = p.box.y <= p.box.x;
    const double thin = std::min(p.box.x, p.box.y) * double(scale), thick = std::max(p.box.x, p.box.y) * double(scale);
    double f = 1.0;
    for (int it = 0; it < 64 && thin > 0; ++it) {
      const double next = std::min(f * 2.0, thick / thin);
      if (!(next > f) || !std::isfinite(next)) break;
      f = next;
      const glm::vec2 tk = alongY ? glm::vec2(1.0f, float(f)) : glm::vec2(float(f), 1.0f);
      const Frame fr = makeFrame(scale, p.angle, 0, 1.0f, glm::vec2(0.0f), tk);
      for (size_t k = 0; k < pts.size(); ++k) pts[k] = applyFrame(uv[k], fr);
      double r;
      const glm::vec2 sh = centreShift(pts, r);
      if (!(r > 0)) break;
      const Frame fs = makeFrame(scale, p.angle, 0, 1.0f, sh, tk);
      for (size_t k = 0; k < pts.size(); ++k) pts[k] = applyFrame(uv[k], fs);
      if (centresCovered(pts, need, kCentreMargin) >= need) {
        // The sliver's stretch grows with f^2: bisect down towards the smallest factor that does.
        double lo = f / 2, hi = f;
        glm::vec2 best = sh;
        for (int b = 0; b < 6 && lo >= 1.0; ++b) {
          const double mid = 0.5 * (lo + hi);
          const glm::vec2 tm = alongY ? glm::vec2(1.0f, float(mid)) : glm::vec2(float(mid), 1.0f);
          const Frame fm = makeFrame(scale, p.angle, 0, 1.0f, glm::vec2(0.0f), tm);
          for (size_t k = 0; k < pts.size(); ++k) pts[k] = applyFrame(uv[k], fm);
          double rm;
          const glm::vec2 shm = centreShift(pts, rm);
          const Frame fms = makeFrame(scale, p.angle, 0, 1.0f, shm, tm);
          for (size_t k = 0; k < pts.size(); ++k) pts[k] = applyFrame(uv[k], fms);
          if (rm > 0 && centresCovered(pts, need, kCentreMargin) >= need) hi = mid, best = shm;
          else lo = mid;
        }
        thicken = alongY ? glm::vec2(1.0f, float(hi)) : glm::vec2(float(hi), 1.0f), shift = best;
        const Frame ff = makeFrame(scale, p.angle, 0, 1.0f, shift, thicken);
        for (size_t k = 0; k < pts.size(); ++k) pts[k] = applyFrame(uv[k], ff);
        return;
      }
    }
  }
  if (std::getenv("RADATLAS_PACK_TRACE")) {
    transform(grow, glm::vec2(0.0f));
    double r;
    centreShift(pts, r);
    std::fprintf(stderr, "min footprint not met: %zu triangles, inradius %g, box %g x %g texels\n", pts.size() / 3, r,
                 p.box.x * scale, p.box.y * scale);
  }
  // Could not meet it (degenerate or capped): pack as it is.
  grow = 1.0f, shift = glm::vec2(0.0f), thicken = glm::vec2(1.0f);
  transform(grow, shift);
}

}  // namespace packing

using namespace packing;

// ------------------------------------------------------------------ public
float minimalRectangleAngle(const PackChart& chart) {
  std::vector<glm::dvec2> p;
  p.reserve(chart.uv.size());
  for (const auto& q : chart.uv)
    if (std::isfinite(q.x) && std::isfinite(q.y)) p.emplace_back(q.x, q.y);
  // The atlas stage's one minimal-rectangle algorithm (atlas/geometry.cpp): it rotates by -angle.
  // A rectangle is unchanged by quarter turns, so fold the angle into (-pi/4, pi/4].
  double a = -minimalRectangle(p).angle;
  const double q = M_PI / 2;
  a -= q * std::round(a / q);
  if (a <= -M_PI / 4) a += q;
  if (std::abs(a) < 1e-9) a = 0;
  return float(a);
}

std::vector<glm::vec2> placeChart(const PackChart& chart, float scale, const Placement& placement) {
  Frame f = makeFrame(scale, placement.angle, placement.rotation, placement.grow, placement.shift, placement.thicken);
  std::vector<glm::vec2> out(chart.uv.size());
  for (size_t i = 0; i < chart.uv.size(); ++i) {
    glm::dvec2 p = applyFrame(chart.uv[i], f) + glm::dvec2(placement.offset);
    out[i] = glm::vec2(float(p.x), float(p.y));
  }
  return out;
}

PackResult packScaled(const std::vector<PackChart>& charts, float scale, const PackOptions& options) {
  if (!std::isfinite(scale) || !(scale > 0.0f))
    throw Error("atlas packing: scale " + densityText(scale) + " must be positive and finite");
  Packer pk(charts, options);
  const int W = int(options.width), H = int(options.height);
  PackResult res;
  res.scale = scale;
  res.placements.assign(charts.size(), Placement{});
  if (pk.order.empty()) {
    res.width = res.height = 1;
    res.pages = 1;
    return res;
  }
  // Several pages, first-fit over the last few pages (older pages are closed and their bitmaps
  // freed: a 4096^2 page with its band levels takes about 11 MB, and trying every page would
  // make the cost grow with the square of the page count).
  constexpr size_t kOpenPages = 4;
  std::vector<Page> pages;
  size_t firstOpen = 0;
  double needArea = 0;
  for (uint32_t i : pk.order) {
    int n = pk.buildShapes(i, scale);
    needArea += double(pk.shapes[0].w + pk.pad) * double(pk.shapes[0].h + pk.pad);
    bool done = false;
    for (size_t pg = firstOpen; pg < pages.size() && !done; ++pg) {
      if (pk.placeOn(pages[pg], i, n, res.placements[i])) {
        res.placements[i].page = uint32_t(pg);
        done = true;
      }
    }
    if (done) continue;
    pages.emplace_back();
    pages.back().init(W, H, pk.pad);
    pages.back().exhaustive = options.exhaustiveSearch;
    ++res.trials;
    if (pk.tooBig) {
      // Say which chart in the user's terms (its size) and the density at which it would fit:
      // its aligned box, in its better quarter turn, within the page less a texel of raster.
      const Prepared& p = pk.prep[i];
      const double lo = std::min(p.box.x, p.box.y), hi = std::max(p.box.x, p.box.y);
      const double fit = std::min(hi > 0 ? (std::max(W, H) - 2.0 - 2.0 * pk.pad) / hi : 1e30,
                                  lo > 0 ? (std::min(W, H) - 2.0 - 2.0 * pk.pad) / lo : 1e30);
      const size_t tris = charts[i].uv.size() / 3;
      char b[160];
      std::snprintf(b, sizeof b, "%.4g x %.4g texels", hi * double(scale), lo * double(scale));
      std::string msg = "atlas packing: a chart of " + std::to_string(tris) + (tris == 1 ? " triangle (" : " triangles (") +
                        b + ") is larger than a " + std::to_string(W) + "x" + std::to_string(H) + " page at " +
                        densityText(scale) + " texels per unit";
      if (fit > 0 && fit < double(scale)) msg += "; it fits at " + densityText(float(fit)) + " texels per unit or less";
      else msg += ", or its UVs lie over 16M texels from the origin";
      throw Error(msg);
    }
    if (!pk.placeOn(pages.back(), i, n, res.placements[i]))
      throw Error("atlas packing: a chart of " + std::to_string(charts[i].uv.size() / 3) + " triangles (" +
                  std::to_string(pk.shapes[0].w) + "x" + std::to_string(pk.shapes[0].h) +
                  " texels with its margin) does not fit a " + std::to_string(W) + "x" +
                  std::to_string(H) + " page at " + densityText(scale) + " texels per unit");
    res.placements[i].page = uint32_t(pages.size() - 1);
    if (pages.size() - firstOpen > kOpenPages) {
      Page closed;
      closed.usedW = pages[firstOpen].usedW;
      closed.usedH = pages[firstOpen].usedH;
      pages[firstOpen++] = std::move(closed);
    }
  }
  res.pages = uint32_t(pages.size());
  res.width = uint32_t(W);
  res.height = uint32_t(H);
  if (pages.size() > 1) return res;
  // One page: pack again into near-square pages of growing size, keep the first that fits, and
  // shrink it to what is used.
  std::vector<Placement> cur;
  Page page;
  double side = std::sqrt(0.55 * needArea);  // box areas overestimate what interlocked charts need
  for (int it = 0; it < 64; ++it) {
    int w = std::min(W, std::max(1, int(std::ceil(side))));
    int h = std::min(H, std::max(1, int(std::ceil(side))));
    if (w == W && h == H) break;
    ++res.trials;
    if (pk.packOne(w, h, scale, cur, page)) {
      res.placements = cur;
      res.width = uint32_t(std::max(1, page.usedW));
      res.height = uint32_t(std::max(1, page.usedH));
      return res;
    }
    side *= 1.03;
  }
  res.width = uint32_t(std::max(1, pages[0].usedW));
  res.height = uint32_t(std::max(1, pages[0].usedH));
  return res;
}

}  // namespace radatlas::atlas
