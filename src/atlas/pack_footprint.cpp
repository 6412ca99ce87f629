// Chart footprints of the packer (pack_footprint.h).
#include "atlas/pack_footprint.h"

#include <algorithm>
#include <limits>
#include <numeric>

namespace radatlas::atlas::packing {

bool rasterise(const std::vector<glm::dvec2>& pts, Shape& s, double maxSide) {
  s.empty = pts.size() < 3;
  if (s.empty) return true;
  glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const auto& p : pts) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const double m = kMargin;
  double x0 = std::ceil(lo.x - 1.0 - m), y0 = std::ceil(lo.y - 1.0 - m);
  double x1 = std::floor(hi.x + m), y1 = std::floor(hi.y + m);
  constexpr double kExact = 16777216.0 - 65536.0;  // 2^24 less a page: offsets stay integers in float
  if (!(std::max(x1 - x0, y1 - y0) < maxSide) || !(std::max(std::abs(x0), std::abs(y0)) < kExact) ||
      !(std::max(std::abs(x1), std::abs(y1)) < kExact))
    return false;
  s.origin = {x0, y0};
  s.w = int(x1 - x0) + 1;
  s.h = int(y1 - y0) + 1;
  s.fp.reset(s.w, s.h);
  for (size_t t = 0; t + 2 < pts.size(); t += 3) {
    const glm::dvec2 v[3] = {pts[t] - s.origin, pts[t + 1] - s.origin, pts[t + 2] - s.origin};
    double tlo = std::min(v[0].y, std::min(v[1].y, v[2].y)), thi = std::max(v[0].y, std::max(v[1].y, v[2].y));
    int j0 = std::max(0, int(std::ceil(tlo - 1.0 - m)));
    int j1 = std::min(s.h - 1, int(std::floor(thi + m)));
    if (j0 == j1) {
      // The whole triangle lies in this row's slab: its x-extent decides.
      double xmin = std::min(v[0].x, std::min(v[1].x, v[2].x)), xmax = std::max(v[0].x, std::max(v[1].x, v[2].x));
      int i0 = std::max(0, int(std::ceil(xmin - 1.0 - m)));
      int i1 = std::min(s.w - 1, int(std::floor(xmax + m)));
      if (i0 <= i1) s.fp.setRange(j0, i0, i1);
      continue;
    }
    // Per edge: y-range and x as a linear function of y (slope precomputed).
    double ey0[3], ey1[3], ex[3], ek[3], eyRef[3];
    bool flat[3];
    for (int e = 0; e < 3; ++e) {
      const glm::dvec2 p = v[e], q = v[(e + 1) % 3];
      ey0[e] = std::min(p.y, q.y);
      ey1[e] = std::max(p.y, q.y);
      flat[e] = p.y == q.y;
      ex[e] = p.x;
      eyRef[e] = p.y;
      ek[e] = flat[e] ? 0.0 : (q.x - p.x) / (q.y - p.y);
    }
    for (int j = j0; j <= j1; ++j) {
      const double sy0 = j - m, sy1 = j + 1.0 + m;
      double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
      for (int e = 0; e < 3; ++e) {
        const double ya = std::max(sy0, ey0[e]), yb = std::min(sy1, ey1[e]);
        if (ya > yb) continue;
        double xa, xb;
        if (flat[e]) {
          xa = v[e].x;
          xb = v[(e + 1) % 3].x;
        } else {
          xa = ex[e] + (ya - eyRef[e]) * ek[e];
          xb = ex[e] + (yb - eyRef[e]) * ek[e];
        }
        xmin = std::min(xmin, std::min(xa, xb));
        xmax = std::max(xmax, std::max(xa, xb));
      }
      if (!(xmin <= xmax)) continue;
      int i0 = std::max(0, int(std::ceil(xmin - 1.0 - m)));
      int i1 = std::min(s.w - 1, int(std::floor(xmax + m)));
      if (i0 <= i1) s.fp.setRange(j, i0, i1);
    }
  }
  return true;
}

void turnShape(const Shape& s0, int rot, Shape& s, Bitmap& tmp) {
  s.empty = s0.empty;
  if (s.empty) return;
  const int w0 = s0.w, h0 = s0.h;
  const double X0 = s0.origin.x, Y0 = s0.origin.y, X1 = X0 + w0 - 1, Y1 = Y0 + h0 - 1;
  if (rot == 2) {
    // (i, j) -> (w0-1-i, h0-1-j)
    s.w = w0;
    s.h = h0;
    s.origin = {-X1 - 1, -Y1 - 1};
    s.fp.reset(s.w, s.h);
    for (int j = 0; j < h0; ++j) mirrorRow(s0.fp.row(j), s.fp.row(h0 - 1 - j), s.fp.wpr, w0);
    return;
  }
  transposeBitmap(s0.fp, tmp);  // (i, j) -> (j, i)
  s.w = h0;
  s.h = w0;
  s.fp.reset(s.w, s.h);
  if (rot == 1) {
    // (i, j) -> (h0-1-j, i)
    s.origin = {-Y1 - 1, X0};
    for (int b = 0; b < w0; ++b) mirrorRow(tmp.row(b), s.fp.row(b), s.fp.wpr, h0);
  } else {
    // (i, j) -> (j, w0-1-i)
    s.origin = {Y0, -X1 - 1};
    for (int b = 0; b < w0; ++b) std::copy(tmp.row(w0 - 1 - b), tmp.row(w0 - 1 - b) + s.fp.wpr, s.fp.row(b));
  }
}

uint64_t dilHash(const Bitmap& dil) {
  uint64_t h = 1469598103934665603ull ^ (uint64_t(dil.w) << 32 | uint64_t(dil.h));
  for (uint64_t v : dil.bits) h = (h ^ v) * 1099511628211ull ^ (h >> 29);
  return h;
}

namespace {

// r |= r shifted up by sh bits (towards higher bit indices), in place: words high to low, so
// every word read is still unchanged.
void orShiftedUp(uint64_t* r, int words, int sh) {
  const int ws = sh >> 6, bs = sh & 63;
  for (int q = words - 1; q >= ws; --q) {
    uint64_t v = r[q - ws] << bs;
    if (bs && q - ws >= 1) v |= r[q - ws - 1] >> (64 - bs);
    r[q] |= v;
  }
}

}  // namespace

void dilate(Shape& s, int pad, DilateScratch& sc) {
  if (s.empty) return;
  const int wd = s.w + 2 * pad, hd = s.h + 2 * pad, n = 2 * pad + 1;
  s.dil.reset(wd, hd);
  const int dw = s.dil.wpr;
  // Chebyshev dilation as two 1D window ORs of n = 2 pad + 1, each by doubling (a window of c
  // ORed with itself shifted by c' <= c is a window of c + c'): log2(n) passes, not n.
  // Horizontal: dil bit x covers fp bits x - 2 pad .. x. Fp row j goes to dil row j + 2 pad, so
  // that the vertical window below is the rows J .. J + 2 pad, read from above only.
  for (int j = 0; j < s.h; ++j) {
    uint64_t* out = s.dil.row(j + 2 * pad);
    std::copy(s.fp.row(j), s.fp.row(j) + s.fp.wpr, out);
    for (int cover = 1; cover < n;) {
      const int step = std::min(cover, n - cover);
      orShiftedUp(out, dw, step);
      cover += step;
    }
  }
  // Vertical: row J = OR of rows J .. J + 2 pad (fp rows J - 2 pad .. J), rows low to high so
  // every row read is still unchanged.
  for (int cover = 1; cover < n;) {
    const int step = std::min(cover, n - cover);
    for (int J = 0; J + step < hd; ++J) {
      uint64_t* out = s.dil.row(J);
      const uint64_t* in = s.dil.row(J + step);
      for (int q = 0; q < dw; ++q) out[q] |= in[q];
    }
    cover += step;
  }
  // Band cores, level by level: the rows of a band of 2^(k+1) are the AND of two bands of 2^k.
  std::vector<uint64_t>&lev = sc.lev, &next = sc.next;
  lev = s.dil.bits;
  s.levels = 0;
  int levelsOf = 0;
  while (levelsOf < kLevels && (1 << levelsOf) <= hd) ++levelsOf;
  for (int k = 0; k < kLevels; ++k) {
    const int band = 1 << k;
    if (band > hd) break;
    s.levels = k + 1;
    const int nb = hd - band + 1;
    // The row filter reads the three top levels; lower ones only offer X-candidate cores, at
    // their ticks: there, every 4th row is enough (a core of 0 means "unknown" and filters
    // nothing, so this only costs selectivity).
    const bool sparse = k + 3 < levelsOf;
    const int step = sparse ? std::max(band, 4) : band;
    auto& t = s.ticks[k];
    t.clear();
    if (step == 1) {
      t.resize(nb);
      std::iota(t.begin(), t.end(), 0);
    } else {
      for (int r = 0; r < nb; r += step) t.push_back(r);
      if (t.back() != nb - 1) t.push_back(nb - 1);
    }
    s.core[k].assign(nb, 0);
    s.coreAt[k].assign(nb, 0);
    if (sparse) {
      for (int r : t) s.core[k][r] = longestRun(lev.data() + size_t(r) * dw, wd, &s.coreAt[k][r]);
    } else {
      for (int r = 0; r < nb; ++r) s.core[k][r] = longestRun(lev.data() + size_t(r) * dw, wd, &s.coreAt[k][r]);
    }
    // Top bands first: a failing band at start r rules out up to r + 1 values of Y at once.
    std::reverse(t.begin(), t.end());
    if (2 * band <= hd && k + 1 < kLevels) {
      const int nn = hd - 2 * band + 1;
      next.resize(size_t(nn) * dw);
      for (int r = 0; r < nn; ++r)
        for (int q = 0; q < dw; ++q) next[size_t(r) * dw + q] = lev[size_t(r) * dw + q] & lev[size_t(r + band) * dw + q];
      lev.swap(next);
    }
  }
  // Collision probes spread over the height (ends first, then midpoints): an obstacle usually
  // covers a band of rows, and a spread order hits any band early.
  s.probe.clear();
  std::vector<uint8_t>& seen = sc.seen;
  seen.assign(hd, 0);
  std::vector<std::pair<int, int>>& spans = sc.spans;
  spans.assign(1, {0, hd - 1});
  auto take = [&](int r) {
    if (!seen[r]) {
      seen[r] = 1;
      s.probe.push_back(r);
    }
  };
  take(0);
  take(hd - 1);
  for (size_t k = 0; k < spans.size(); ++k) {
    auto [lo, hi] = spans[k];
    if (hi - lo < 2) continue;
    int mid = (lo + hi) / 2;
    take(mid);
    spans.push_back({lo, mid});
    spans.push_back({mid, hi});
  }
  for (int r = 0; r < hd; ++r) take(r);
}

void halfTurnDerived(const Shape& a, Shape& b) {
  if (b.empty) return;
  const int wd = a.dil.w, hd = a.dil.h;
  b.dil.reset(wd, hd);
  for (int j = 0; j < hd; ++j) mirrorRow(a.dil.row(j), b.dil.row(hd - 1 - j), a.dil.wpr, wd);
  b.levels = a.levels;
  for (int k = 0; k < a.levels; ++k) {
    const int nb = int(a.core[k].size());
    b.core[k].resize(nb);
    b.coreAt[k].resize(nb);
    for (int r = 0; r < nb; ++r) {
      const int len = a.core[k][nb - 1 - r];
      b.core[k][r] = len;
      b.coreAt[k][r] = len ? wd - a.coreAt[k][nb - 1 - r] - len : 0;
    }
    b.ticks[k].resize(a.ticks[k].size());
    // a's ticks run top first (descending): mirrored and reversed they do too.
    for (size_t i = 0; i < a.ticks[k].size(); ++i) b.ticks[k][a.ticks[k].size() - 1 - i] = nb - 1 - a.ticks[k][i];
  }
  b.probe.resize(a.probe.size());
  for (size_t i = 0; i < a.probe.size(); ++i) b.probe[i] = hd - 1 - a.probe[i];
}

uint32_t centresCovered(const std::vector<glm::dvec2>& pts, uint32_t need, double margin) {
  uint32_t n = 0;
  for (size_t t = 0; t + 2 < pts.size() && n < need; t += 3) {
    const glm::dvec2 a = pts[t], b = pts[t + 1], c = pts[t + 2];
    const double area2 = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (area2 == 0) continue;
    const double sg = area2 > 0 ? 1.0 : -1.0;
    const glm::dvec2 lo = glm::min(a, glm::min(b, c)), hi = glm::max(a, glm::max(b, c));
    const glm::dvec2 e[3] = {b - a, c - b, a - c}, o[3] = {a, b, c};
    double len[3];
    for (int k = 0; k < 3; ++k) len[k] = glm::length(e[k]);
    for (double y = std::ceil(lo.y - 0.5) + 0.5; y <= hi.y && n < need; y += 1.0)
      for (double x = std::ceil(lo.x - 0.5) + 0.5; x <= hi.x && n < need; x += 1.0) {
        bool inside = true;
        for (int k = 0; k < 3 && inside; ++k)
          inside = sg * (e[k].x * (y - o[k].y) - e[k].y * (x - o[k].x)) > margin * len[k];
        n += inside;
      }
  }
  return n;
}

glm::vec2 centreShift(const std::vector<glm::dvec2>& pts, double& inradius) {
  inradius = 0;
  glm::dvec2 best(0.5);
  for (size_t t = 0; t + 2 < pts.size(); t += 3) {
    const glm::dvec2 a = pts[t], b = pts[t + 1], c = pts[t + 2];
    const double la = glm::length(c - b), lb = glm::length(a - c), lc = glm::length(b - a), per = la + lb + lc;
    const double area = 0.5 * std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
    if (!(per > 0) || !(area > 0)) continue;
    const double r = 2.0 * area / per;
    if (r > inradius) inradius = r, best = (la * a + lb * b + lc * c) / per;
  }
  return glm::vec2(float(std::floor(best.x) + 0.5 - best.x), float(std::floor(best.y) + 0.5 - best.y));
}

}  // namespace radatlas::atlas::packing
