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
//   X candidates are the starts of free runs long enough for the longest core (the free row eroded
//   by doubling shifts); a conflict skips X past the whole occupied run that the lowest
//   conflicting chart texel hit; 64-texel words throughout; and identical small footprints resume
//   where the last one was placed (occupancy only grows, so a first fit only moves forward).
// - The search on the scale needs several full packings, so the per-trial cost is what matters.
#include "atlas/pack.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <string>
#include <thread>
#include <exception>
#include <unordered_map>

#include "atlas/chart.h"
#include "radatlas/common.h"

namespace radatlas::atlas {
namespace {

// Safety margin (texels) of the conservative footprint: a texel is reserved when the chart comes
// within this distance of its square. It absorbs float rounding of the final UVs (float
// texel coordinates near 4096 have ulp 4.9e-4) and of their text form.
constexpr double kMargin = 1.0 / 256.0;
constexpr uint32_t kMaxSide = 32768;
// Footprints differing from their half turn in more than this share of texels also try half turns.
constexpr double kHalfTurnShare = 0.1;
// Up to this many charts, packFixed gives failures a second opinion (the other chart order) and
// probes a few scales inside and above its bracket.
constexpr size_t kProbeCharts = 128;
// packFixed's scale search stops when its bracket [lo, hi) is this narrow: up to kProbeCharts
// charts, and more.
constexpr double kBracketFew = 1.005, kBracketMany = 1.012;

// ------------------------------------------------------------------ transform shared with placeChart
struct Frame {
  double c = 1, s = 0, scale = 1;
  int rot = 0;
};

Frame makeFrame(float scale, float angle, int rot) {
  Frame f;
  f.scale = double(scale);
  if (angle != 0.0f) {
    f.c = std::cos(double(angle));
    f.s = std::sin(double(angle));
  }
  f.rot = rot & 3;
  return f;
}

inline glm::dvec2 applyFrame(glm::vec2 uv, const Frame& f) {
  const double ax = f.scale * double(uv.x), ay = f.scale * double(uv.y);
  const double bx = f.c * ax - f.s * ay, by = f.s * ax + f.c * ay;
  switch (f.rot) {  // quarter turns are exact: only swaps and negations
    case 1: return {-by, bx};
    case 2: return {-bx, -by};
    case 3: return {by, -bx};
    default: return {bx, by};
  }
}

// ------------------------------------------------------------------ bitmaps
struct Bitmap {
  int w = 0, h = 0, wpr = 0;  // size in bits, words per row
  std::vector<uint64_t> bits;

  void reset(int width, int height, int extraWords = 0) {
    w = width;
    h = height;
    wpr = (width + 63) / 64 + extraWords;
    bits.assign(size_t(wpr) * size_t(std::max(height, 0)), 0);
  }
  uint64_t* row(int y) { return bits.data() + size_t(y) * wpr; }
  const uint64_t* row(int y) const { return bits.data() + size_t(y) * wpr; }
  bool get(int x, int y) const { return (row(y)[x >> 6] >> (x & 63)) & 1u; }
  void set(int x, int y) { row(y)[x >> 6] |= uint64_t(1) << (x & 63); }
  // Sets bits [x0, x1] (inclusive) of row y.
  void setRange(int y, int x0, int x1) {
    uint64_t* r = row(y);
    int q0 = x0 >> 6, q1 = x1 >> 6;
    uint64_t m0 = ~uint64_t(0) << (x0 & 63);
    uint64_t m1 = ~uint64_t(0) >> (63 - (x1 & 63));
    if (q0 == q1) {
      r[q0] |= m0 & m1;
      return;
    }
    r[q0] |= m0;
    for (int q = q0 + 1; q < q1; ++q) r[q] = ~uint64_t(0);
    r[q1] |= m1;
  }
};

// SWAR popcount: std::popcount is a library call on the baseline x86-64 target.
inline int popcount64(uint64_t v) {
  v = v - ((v >> 1) & 0x5555555555555555ull);
  v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
  v = (v + (v >> 4)) & 0x0F0F0F0F0F0F0F0Full;
  return int((v * 0x0101010101010101ull) >> 56);
}

// First set (clear) bit at or after c in a row of `words` words; words * 64 when there is none.
inline int nextSetBit(const uint64_t* r, int words, int c) {
  int q = c >> 6;
  if (q >= words) return words * 64;
  uint64_t v = r[q] & (~uint64_t(0) << (c & 63));
  while (!v) {
    if (++q >= words) return words * 64;
    v = r[q];
  }
  return q * 64 + std::countr_zero(v);
}
inline int nextClearBit(const uint64_t* r, int words, int c) {
  int q = c >> 6;
  if (q >= words) return words * 64;
  uint64_t v = ~r[q] & (~uint64_t(0) << (c & 63));
  while (!v) {
    if (++q >= words) return words * 64;
    v = ~r[q];
  }
  return q * 64 + std::countr_zero(v);
}

// Longest run of set bits among the first nbits bits of a row, and where it starts.
int longestRun(const uint64_t* r, int nbits, int* start = nullptr) {
  const int words = (nbits + 63) / 64;
  int best = 0, bestAt = 0, c = 0;
  while (c < nbits) {
    int s = nextSetBit(r, words, c);
    if (s >= nbits) break;
    int e = std::min(nbits, nextClearBit(r, words, s));
    if (e - s > best) {
      best = e - s;
      bestAt = s;
    }
    c = e;
  }
  if (start) *start = bestAt;
  return best;
}

// Longest run of clear bits among the first nbits bits of a row, and where one such run starts.
// Word by word: full and empty words are one step, and a word's inner runs are only looked at
// when the word has more clear bits than the best run so far (page rows are mostly full or
// mostly empty words).
int longestFreeRun(const uint64_t* r, int nbits, int* at) {
  const int words = (nbits + 63) / 64;
  int best = 0, bestAt = 0, cur = 0, curAt = 0;
  auto offer = [&](int len, int start) {
    if (len > best) best = len, bestAt = start;
  };
  for (int q = 0; q < words; ++q) {
    uint64_t v = r[q];
    if (q == words - 1 && (nbits & 63)) v |= ~uint64_t(0) << (nbits & 63);  // past the row: occupied
    if (v == 0) {
      if (cur == 0) curAt = q * 64;
      cur += 64;
      continue;
    }
    if (v == ~uint64_t(0)) {
      offer(cur, curAt);
      cur = 0;
      continue;
    }
    const int low = std::countr_zero(v), high = std::countl_zero(v);
    if (cur == 0) curAt = q * 64;
    offer(cur + low, curAt);
    if (64 - popcount64(v) - low - high > best) {
      // Inner runs: between the lowest and the highest set bit.
      uint64_t inner = ~v & ~(~uint64_t(0) << (63 - high)) & (~uint64_t(0) << low);
      while (inner) {
        int s0 = std::countr_zero(inner);
        int n = std::countr_one(inner >> s0);
        offer(n, q * 64 + s0);
        inner &= ~uint64_t(0) << std::min(63, s0 + n);
        if (s0 + n >= 64) break;
      }
    }
    cur = high;
    curAt = q * 64 + 64 - high;
  }
  offer(cur, curAt);
  *at = bestAt;
  return best;
}

// ------------------------------------------------------------------ footprints
// Bands of 2^k consecutive rows, k < kLevels, give a 2D filter: a chart whose rows r..r+2^k-1 all
// cover some run of c columns needs a run of c columns free in all the page rows it lands on.
constexpr int kLevels = 5;

// One chart in one orientation at one scale.
struct Shape {
  bool empty = true;
  int w = 0, h = 0;               // box of touched texels
  glm::dvec2 origin{0.0};         // transformed-chart coordinates of the box's texel (0,0) corner
  Bitmap fp;                      // touched texels, w x h
  Bitmap dil;                     // fp dilated by the padding, (w+2p) x (h+2p)
  int levels = 0;                 // band levels present (2^k <= dil.h)
  std::vector<int> core[kLevels];   // per band start r: longest run set in every row of the band
  std::vector<int> coreAt[kLevels]; // where it starts
  std::vector<int> ticks[kLevels];  // band starts tiling the height, top first
  std::vector<int> probe;         // dil rows in collision-test order
  uint64_t hash = 0;              // of the dilated bitmap and its size
};

// Conservative rasterisation of transformed points (3 per triangle) into shape.fp: texel (i, j)
// is set when a closed triangle meets the closed square [i-m, i+1+m] x [j-m, j+1+m]. The
// triangle-slab intersection is convex, so its x-extent (from the edges clipped to the slab)
// decides the row exactly.
// Returns false (and rasterises nothing) when the footprint box exceeds maxSide texels on its
// longer side, or lies so far from the origin that an integer offset to it is not exact in float
// (Placement::offset is a float: beyond 2^24 texels it would round to a neighbouring texel).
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

// 64x64 bit-matrix transpose in place: bit j of a[i] goes to bit i of a[j] (off-diagonal
// blocks swapped at halving sizes).
void transpose64(uint64_t* a) {
  static constexpr uint64_t masks[6] = {0x00000000FFFFFFFFull, 0x0000FFFF0000FFFFull, 0x00FF00FF00FF00FFull,
                                        0x0F0F0F0F0F0F0F0Full, 0x3333333333333333ull, 0x5555555555555555ull};
  for (int l = 0, j = 32; j; j >>= 1, ++l) {
    const uint64_t m = masks[l];
    for (int k = 0; k < 64; ++k) {
      if (k & j) continue;
      uint64_t t = ((a[k] >> j) ^ a[k | j]) & m;
      a[k] ^= t << j;
      a[k | j] ^= t;
    }
  }
}

inline uint64_t reverseBits(uint64_t v) {
  v = __builtin_bswap64(v);
  v = ((v >> 4) & 0x0F0F0F0F0F0F0F0Full) | ((v & 0x0F0F0F0F0F0F0F0Full) << 4);
  v = ((v >> 2) & 0x3333333333333333ull) | ((v & 0x3333333333333333ull) << 2);
  v = ((v >> 1) & 0x5555555555555555ull) | ((v & 0x5555555555555555ull) << 1);
  return v;
}

// out = in mirrored in x over a width of w bits (bit i -> bit w-1-i); both rows have `words` words.
void mirrorRow(const uint64_t* in, uint64_t* out, int words, int w) {
  for (int q = 0; q < words; ++q) out[q] = reverseBits(in[words - 1 - q]);
  const int k = words * 64 - w;  // the mirrored row sits k bits too high
  if (k == 0) return;
  for (int q = 0; q < words; ++q) out[q] = (out[q] >> k) | (q + 1 < words ? out[q + 1] << (64 - k) : 0);
}

// dst = transpose of src (dst is src.h wide and src.w tall).
void transposeBitmap(const Bitmap& src, Bitmap& dst) {
  dst.reset(src.h, src.w);
  uint64_t blk[64];
  for (int by = 0; by < src.h; by += 64)
    for (int bx = 0; bx < src.wpr; ++bx) {
      for (int k = 0; k < 64; ++k) blk[k] = by + k < src.h ? src.row(by + k)[bx] : 0;
      transpose64(blk);
      for (int k = 0; k < 64 && bx * 64 + k < src.w; ++k) dst.row(bx * 64 + k)[by >> 6] = blk[k];
    }
}

// The footprint of the same chart turned by `rot` quarter turns, derived from the unturned one:
// a quarter turn maps the texel grid onto itself, so the touched set turns exactly.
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

// Shifts a row left (towards higher bit indices) by k < 64 bits in place.
void shiftRowUp(uint64_t* r, int words, int k) {
  if (k == 0) return;
  for (int q = words - 1; q >= 0; --q) r[q] = (r[q] << k) | (q > 0 ? r[q - 1] >> (64 - k) : 0);
}

// Builds dil (fp dilated by pad in Chebyshev distance) and the per-row runs.
// Scratch buffers of dilate(), reused from shape to shape.
struct DilateScratch {
  std::vector<uint64_t> tmp, hor, lev, next;
  std::vector<uint8_t> seen;
  std::vector<std::pair<int, int>> spans;
};

uint64_t dilHash(const Bitmap& dil) {
  uint64_t h = 1469598103934665603ull ^ (uint64_t(dil.w) << 32 | uint64_t(dil.h));
  for (uint64_t v : dil.bits) h = (h ^ v) * 1099511628211ull ^ (h >> 29);
  return h;
}

void dilate(Shape& s, int pad, DilateScratch& sc) {
  std::vector<uint64_t>& tmp = sc.tmp;
  if (s.empty) return;
  const int wd = s.w + 2 * pad, hd = s.h + 2 * pad;
  s.dil.reset(wd, hd);
  const int dw = s.dil.wpr;
  // Horizontal dilation of each fp row, written into dil at row j + pad.
  tmp.assign(dw, 0);
  for (int j = 0; j < s.h; ++j) {
    const uint64_t* r = s.fp.row(j);
    std::fill(tmp.begin(), tmp.end(), 0);
    std::copy(r, r + s.fp.wpr, tmp.begin());
    uint64_t* out = s.dil.row(j + pad);
    // Shift by pad to make room on the left, then OR shifted copies 0..2*pad.
    int rem = pad;
    while (rem > 0) {
      int k = std::min(rem, 63);
      shiftRowUp(tmp.data(), dw, k);
      rem -= k;
    }
    for (int q = 0; q < dw; ++q) out[q] = tmp[q];
    // out = OR_{d=-pad..pad} shift(tmp, d): do it as repeated one-bit spreads.
    for (int it = 0; it < pad; ++it) {
      uint64_t carryL = 0;
      for (int q = 0; q < dw; ++q) {
        uint64_t v = out[q];
        uint64_t nextLow = q + 1 < dw ? out[q + 1] : 0;
        uint64_t spread = v | (v << 1) | carryL | (v >> 1) | (nextLow << 63);
        carryL = v >> 63;
        tmp[q] = spread;
      }
      for (int q = 0; q < dw; ++q) out[q] = tmp[q];
    }
  }
  // Vertical dilation: row J = OR of horizontally dilated rows J-pad..J+pad (they sit at
  // dil rows pad..pad+h-1).
  std::vector<uint64_t>& hor = sc.hor;
  hor = s.dil.bits;
  for (int J = 0; J < hd; ++J) {
    uint64_t* out = s.dil.row(J);
    std::fill(out, out + dw, 0);
    int a = std::max(pad, J - pad), b = std::min(pad + s.h - 1, J + pad);
    for (int k = a; k <= b; ++k) {
      const uint64_t* in = hor.data() + size_t(k) * dw;
      for (int q = 0; q < dw; ++q) out[q] |= in[q];
    }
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
  s.hash = dilHash(s.dil);
}

// b (whose fp and origin turnShape(a, 2, b) already set) gets the rest from a: a half turn maps
// the dilated bitmap, its band cores and its probe rows onto themselves exactly (reversed rows,
// mirrored runs), so nothing needs dilating or scanning again. Ticks and probes only steer the
// search (any band or row order finds the same first fit), so mirrored ones serve.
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
  b.hash = dilHash(b.dil);
}

// ------------------------------------------------------------------ page
// Occupancy of one page, with a free border of pad texels on every side so that a dilated
// footprint may stick out of the page (the gutter needs no texels beyond the page edge).
struct Page {
  int W = 0, H = 0, pad = 0, PW = 0, PH = 0, levels = 1;
  // blk[0] is the occupancy (PW x PH, one spare word per row so windows never read past it);
  // row R of blk[k] is the OR of occupancy rows R .. R + 2^k - 1.
  Bitmap blk[kLevels];
  std::vector<int> maxFree[kLevels];  // longest free run per row of each level
  std::vector<int> maxFreeAt[kLevels];  // where it starts
  int usedW = 0, usedH = 0;           // box of placed footprints, page coordinates
  bool exhaustive = false;            // PackOptions::exhaustiveSearch
  // Occupancy only grows, so a shape's first fit in scanline order only moves forward: for small
  // shapes (sub-texel charts repeat the same few footprints by the hundred) remember where the
  // last search of the identical dilated bitmap ended and resume there.
  struct Resume {
    int w = 0, h = 0, Y = 0, X = 0;
    std::vector<uint64_t> bits;
  };
  std::unordered_map<uint64_t, Resume> resume;
  static constexpr size_t kResumeMaxWords = 256;

  void init(int width, int height, int padding) {
    W = width;
    H = height;
    pad = padding;
    PW = W + 2 * pad;
    PH = H + 2 * pad;
    // Levels cost one page bitmap each: keep them under about 64 MiB in all.
    const double levelBytes = double(PH) * ((PW + 63) / 64 + 1) * 8.0;
    levels = 1;
    while (levels < kLevels && (1 << levels) <= PH && (levels + 1) * levelBytes <= 64.0 * 1024 * 1024) ++levels;
    for (int k = 0; k < levels; ++k) {
      blk[k].reset(PW, PH - (1 << k) + 1, 1);
      maxFree[k].assign(PH - (1 << k) + 1, PW);
      maxFreeAt[k].assign(PH - (1 << k) + 1, 0);
    }
    usedW = usedH = 0;
    resume.clear();
  }

  const Bitmap& occ() const { return blk[0]; }

  // Bits c of a page row such that texels c .. c+len-1 are all free (and inside the padded
  // page): the free row eroded by doubling shifts, log2(len) word passes.
  mutable std::vector<uint64_t> eroded, erodeTmp;
  const uint64_t* freeStarts(const uint64_t* occRow, int len) const {
    const int words = blk[0].wpr;
    // Twice the words: the words past the row stay zero, so shifted reads need no bounds tests
    // (only the first `words` are ever written, so the zeros are set once).
    if (eroded.size() != size_t(2 * words)) {
      eroded.assign(2 * words, 0);
      erodeTmp.assign(2 * words, 0);
    }
    const int full = PW >> 6;
    for (int q = 0; q < full; ++q) eroded[q] = ~occRow[q];
    for (int q = full; q < words; ++q) eroded[q] = 0;
    if (PW & 63) eroded[full] = ~occRow[full] & ~(~uint64_t(0) << (PW & 63));  // past PW: not free
    if (len <= 0) {
      // No core to place (only empty dilated rows): every X is a candidate.
      for (int q = 0; q < full; ++q) eroded[q] = ~uint64_t(0);
      if (PW & 63) eroded[full] = ~(~uint64_t(0) << (PW & 63));
      return eroded.data();
    }
    // eroded holds "a run of >= have free texels starts here"; extend to len.
    int have = 1;
    while (have < len) {
      const int sh = std::min(have, len - have);  // runs of have+sh = AND with itself shifted by sh
      const int ws = sh >> 6, bs = sh & 63;
      const uint64_t* e = eroded.data();
      uint64_t* o = erodeTmp.data();
      uint64_t any = 0;
      if (bs == 0) {
        for (int q = 0; q < words; ++q) any |= o[q] = e[q] & e[q + ws];
      } else {
        for (int q = 0; q < words; ++q) any |= o[q] = e[q] & ((e[q + ws] >> bs) | (e[q + ws + 1] << (64 - bs)));
      }
      eroded.swap(erodeTmp);
      if (!any) break;  // no run that long: nothing to erode further
      have += sh;
    }
    return eroded.data();
  }

  // Does row r of the dilated shape at padded (X, Y) miss every occupied texel? If not, nextX
  // is a position such that every X' in (X, nextX) fails on this row too: the lowest conflicting
  // chart texel must get past the whole occupied run it hit.
  bool rowFits(const Shape& s, int r, int X, int Y, int& nextX) const {
    const int dw = s.dil.wpr, sh = X & 63, q0 = X >> 6;
    const uint64_t* a = blk[0].row(Y + r);
    const uint64_t* d = s.dil.row(r);
    for (int k = 0; k < dw; ++k) {
      uint64_t dv = d[k];
      if (!dv) continue;
      int q = q0 + k;
      uint64_t win = sh ? (a[q] >> sh) | (a[q + 1] << (64 - sh)) : a[q];
      uint64_t hit = dv & win;
      if (!hit) continue;
      int kb = k * 64 + std::countr_zero(hit);
      nextX = nextClearBit(a, blk[0].wpr, X + kb) - kb;
      return false;
    }
    return true;
  }

  // Does the whole dilated shape fit at padded (X, Y)? The row that failed last is tried first:
  // consecutive candidates tend to fail on the same row.
  bool fits(const Shape& s, int X, int Y, int& nextX, int& hint) const {
    if (!rowFits(s, hint, X, Y, nextX)) return false;
    for (int r : s.probe) {
      if (r == hint) continue;
      if (!rowFits(s, r, X, Y, nextX)) {
        hint = r;
        return false;
      }
    }
    return true;
  }

  // First fit in scanline order with Y <= yMax (padded coordinates).
  bool find(const Shape& s, int yMax, int& outX, int& outY) {
    const int wd = s.dil.w, hd = s.dil.h;
    if (wd > PW || hd > PH) return false;
    yMax = std::min(yMax, PH - hd);
    Resume* rs = nullptr;
    int startY = 0, startX = 0;
    if (s.dil.bits.size() <= kResumeMaxWords) {
      rs = &resume[s.hash];
      if (rs->w == wd && rs->h == hd && rs->bits == s.dil.bits) {
        startY = rs->Y;
        startX = rs->X;
      } else {
        rs->w = wd;
        rs->h = hd;
        rs->bits = s.dil.bits;
        rs->Y = rs->X = 0;
      }
    }
    bool found = exhaustive ? scanAll(s, yMax, outX, outY) : scan(s, startY, startX, yMax, outX, outY);
    if (rs) {
      if (found) {
        rs->Y = outY;
        rs->X = outX;
      } else if (yMax + 1 > rs->Y) {
        rs->Y = yMax + 1;
        rs->X = 0;
      }
    }
    return found;
  }

  // Reference for tests: every position in scanline order, no filter, no skip, no resume.
  bool scanAll(const Shape& s, int yMax, int& outX, int& outY) const {
    int nx = 0, hint = s.probe[0];
    for (int Y = 0; Y <= yMax; ++Y)
      for (int X = 0; X <= PW - s.dil.w; ++X)
        if (fits(s, X, Y, nx, hint)) {
          outX = X;
          outY = Y;
          return true;
        }
    return false;
  }

  bool scan(const Shape& s, int startY, int startX, int yMax, int& outX, int& outY) const {
    const int wd = s.dil.w;
    if (startY > yMax) return false;
    const int lastX = PW - wd;
    const int top = std::min(levels, s.levels) - 1;
    // X candidates come from the band whose core is the largest rectangle (core length x band
    // height): the most selective. A sparse or slanted chart can have an empty core at the top
    // level: then a lower level decides.
    int kc = top, rc = 0;
    for (int k = top; k >= 0; --k)
      for (int r : s.ticks[k])
        if ((long(s.core[k][r]) << k) > (long(s.core[kc][rc]) << kc)) kc = k, rc = r;
    const int lenc = s.core[kc][rc], atc = s.coreAt[kc][rc];
    const Bitmap& cb = blk[kc];
    int Y = startY, hint = s.probe[0];
    while (Y <= yMax) {
      // Filter, coarse bands first: a page band whose longest free run is shorter than the
      // chart's core there rules out this Y, and the Ys just above whose bands of chart rows
      // have cores as long.
      int skip = 0;
      for (int k = top; k >= std::max(0, top - 2) && !skip; --k) {
        const std::vector<int>& mf = maxFree[k];
        const std::vector<int>& core = s.core[k];
        for (int r : s.ticks[k]) {
          const int m = mf[Y + r];
          if (m < core[r]) {
            int j0 = r;
            while (j0 > 0 && core[j0 - 1] > m) --j0;
            skip = r - j0 + 1;
            break;
          }
        }
      }
      if (skip) {
        Y += skip;
        continue;
      }
      // Candidates: X where the core of band rc lies in free texels of the page band at Y + rc,
      // i.e. the set bits of the free row eroded by the core length, shifted by its start.
      const uint64_t* starts = freeStarts(cb.row(Y + rc), lenc);
      int X = Y == startY ? startX : 0, nx = 0;  // every X' < X fails at this Y
      while (X <= lastX) {
        const int c = nextSetBit(starts, cb.wpr, X + atc);
        if (c >= PW) break;
        X = c - atc;
        if (X > lastX) break;
        if (fits(s, X, Y, nx, hint)) {
          outX = X;
          outY = Y;
          return true;
        }
        X = nx;
      }
      ++Y;
    }
    return false;
  }

  // Marks the footprint placed with its dilated box at padded (X, Y); the undilated box then sits
  // at page texel (X, Y).
  // Recomputes a row's longest free run only when the new texels, all in columns cx0..cx1, may
  // have cut it: runs only shrink, so an untouched longest run stays the longest.
  void updateFree(int k, int R, const uint64_t* row, int cx0, int cx1) {
    const int at = maxFreeAt[k][R], len = maxFree[k][R];
    if (len == 0 || at > cx1 || at + len - 1 < cx0) return;
    maxFree[k][R] = longestFreeRun(row, PW, &maxFreeAt[k][R]);
  }

  void place(const Shape& s, int X, int Y) {
    const int px = X + pad, sh = px & 63, q0 = px >> 6;
    const int y0 = Y + pad, y1 = Y + pad + s.h - 1;
    const int cx0 = px, cx1 = px + s.w - 1;
    for (int j = 0; j < s.h; ++j) {
      uint64_t* a = blk[0].row(y0 + j);
      const uint64_t* f = s.fp.row(j);
      for (int k = 0; k < s.fp.wpr; ++k) {
        uint64_t v = f[k];
        if (!v) continue;
        a[q0 + k] |= v << sh;
        if (sh) a[q0 + k + 1] |= v >> (64 - sh);
      }
      updateFree(0, y0 + j, a, cx0, cx1);
    }
    const int qa = q0, qb = std::min(blk[0].wpr - 1, q0 + s.fp.wpr);
    for (int k = 1; k < levels; ++k) {
      const int half = 1 << (k - 1), rows = blk[k].h;
      for (int R = std::max(0, y0 - (1 << k) + 1); R <= std::min(rows - 1, y1); ++R) {
        uint64_t* o = blk[k].row(R);
        const uint64_t *l0 = blk[k - 1].row(R), *l1 = blk[k - 1].row(R + half);
        for (int q = qa; q <= qb; ++q) o[q] = l0[q] | l1[q];
        updateFree(k, R, o, cx0, cx1);
      }
    }
    usedW = std::max(usedW, X + s.w);
    usedH = std::max(usedH, Y + s.h);
  }
};

// ------------------------------------------------------------------ charts prepared once
struct Prepared {
  const PackChart* chart = nullptr;
  float angle = 0.0f;
  double area = 0;          // |uv area| at scale 1
  glm::dvec2 box{0.0};      // aligned bounding-box size at scale 1
  bool empty = true;
};

struct Packer {
  const std::vector<PackChart>& charts;
  PackOptions opt;
  int pad = 0;
  std::vector<Prepared> prep;
  std::vector<uint32_t> order;     // packing order: by aligned box perimeter
  std::vector<uint32_t> orderAlt;  // the second opinion: by area
  std::vector<glm::dvec2> pts;
  DilateScratch scratch;
  Shape shapes[4];
  int maxSide = 0;       // longest footprint side that can fit a page
  bool tooBig = false;   // the last buildShapes refused the chart (too big or too far out)
  Bitmap turnTmp;

  Packer(const std::vector<PackChart>& c, const PackOptions& o) : charts(c), opt(o) {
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

  // Footprints of chart i at `scale` in every allowed orientation; returns how many.
  int buildShapes(uint32_t i, float scale) {
    const Prepared& p = prep[i];
    const auto& uv = p.chart->uv;
    Frame f = makeFrame(scale, p.angle, 0);
    pts.resize(uv.size() / 3 * 3);
    for (size_t k = 0; k < pts.size(); ++k) pts[k] = applyFrame(uv[k], f);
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
    turnShape(shapes[0], 1, shapes[1], turnTmp);
    dilate(shapes[1], pad, scratch);
    if (!halfTurns) return 2;
    halfTurnDerived(shapes[0], shapes[2]);
    turnShape(shapes[1], 2, shapes[3], turnTmp);  // three quarter turns = one, then a half
    halfTurnDerived(shapes[1], shapes[3]);
    return 4;
  }

  // Places chart i on `page` if it fits; fills the placement.
  bool placeOn(Page& page, uint32_t i, int nShapes, Placement& out) {
    int bestO = -1, bestX = 0, bestY = 0;
    long bestKey = std::numeric_limits<long>::max();
    // Flattest orientation first: it tends to give the lowest top, and a low best key prunes the
    // searches of the other orientations (they stop at that height).
    int idx[4] = {0, 1, 2, 3};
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
    out.rotation = uint8_t(bestO);
    out.angle = prep[i].angle;
    out.offset = glm::vec2(float(double(bestX) - s.origin.x), float(double(bestY) - s.origin.y));
    return true;
  }

  // One page of W x H at `scale`: true when every chart fits.
  double placedArea = 0;  // chart area placed by the last packOne

  bool packOne(int W, int H, float scale, std::vector<Placement>& out, Page& page, bool alt = false) {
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
};

}  // namespace

// ------------------------------------------------------------------ public
float minimalRectangleAngle(const PackChart& chart) {
  std::vector<glm::dvec2> p;
  p.reserve(chart.uv.size());
  for (const auto& q : chart.uv)
    if (std::isfinite(q.x) && std::isfinite(q.y)) p.emplace_back(q.x, q.y);
  // Counter-clockwise, collinear points dropped (atlas/geometry.cpp).
  const std::vector<glm::dvec2> h = convexHull(std::move(p));
  const size_t n = h.size();
  if (n < 3) return 0.0f;
  // Rotating calipers: for each hull edge, the extreme vertices along the edge and along its
  // inward normal move monotonically counter-clockwise.
  auto dotv = [](glm::dvec2 a, glm::dvec2 b) { return a.x * b.x + a.y * b.y; };
  size_t jr = 0, jt = 0, jl = 0;
  double bestArea = std::numeric_limits<double>::infinity();
  glm::dvec2 bestDir(1, 0);
  for (size_t i = 0; i < n; ++i) {
    glm::dvec2 e = h[(i + 1) % n] - h[i];
    double len = std::sqrt(dotv(e, e));
    if (len == 0) continue;
    e /= len;
    glm::dvec2 nrm(-e.y, e.x);
    if (i == 0) {
      for (size_t j = 0; j < n; ++j) {
        if (dotv(e, h[j]) > dotv(e, h[jr])) jr = j;
        if (dotv(nrm, h[j]) > dotv(nrm, h[jt])) jt = j;
        if (dotv(e, h[j]) < dotv(e, h[jl])) jl = j;
      }
    } else {
      for (size_t s = 0; s < n && dotv(e, h[(jr + 1) % n]) > dotv(e, h[jr]); ++s) jr = (jr + 1) % n;
      for (size_t s = 0; s < n && dotv(nrm, h[(jt + 1) % n]) > dotv(nrm, h[jt]); ++s) jt = (jt + 1) % n;
      for (size_t s = 0; s < n && dotv(e, h[(jl + 1) % n]) < dotv(e, h[jl]); ++s) jl = (jl + 1) % n;
    }
    double wdt = dotv(e, h[jr]) - dotv(e, h[jl]);
    double hgt = dotv(nrm, h[jt]) - dotv(nrm, h[i]);
    double area = wdt * hgt;
    if (area < bestArea * (1.0 - 1e-12)) {
      bestArea = area;
      bestDir = e;
    }
  }
  // Rotate so the best edge lies along +x; a rectangle is unchanged by quarter turns, so fold
  // the angle into (-pi/4, pi/4].
  double a = -std::atan2(bestDir.y, bestDir.x);
  const double q = M_PI / 2;
  a -= q * std::round(a / q);
  if (a <= -M_PI / 4) a += q;
  if (std::abs(a) < 1e-9) a = 0;
  return float(a);
}

std::vector<glm::vec2> placeChart(const PackChart& chart, float scale, const Placement& placement) {
  Frame f = makeFrame(scale, placement.angle, placement.rotation);
  std::vector<glm::vec2> out(chart.uv.size());
  for (size_t i = 0; i < chart.uv.size(); ++i) {
    glm::dvec2 p = applyFrame(chart.uv[i], f) + glm::dvec2(placement.offset);
    out[i] = glm::vec2(float(p.x), float(p.y));
  }
  return out;
}

PackResult packFixed(const std::vector<PackChart>& charts, const PackOptions& options) {
  Packer pk(charts, options);
  PackResult res;
  res.width = options.width;
  res.height = options.height;
  res.pages = 1;
  const int W = int(options.width), H = int(options.height);
  res.placements.assign(charts.size(), Placement{});
  if (pk.order.empty()) {
    res.scale = 1.0f;
    return res;
  }
  // Upper bounds on the scale: total area, and each chart's box in its better quarter turn.
  double totalArea = 0, sMax = std::numeric_limits<double>::infinity(), maxBox = 0;
  for (uint32_t i : pk.order) {
    const Prepared& p = pk.prep[i];
    totalArea += p.area;
    maxBox = std::max(maxBox, std::max(p.box.x, p.box.y));
    auto capFor = [&](double bw, double bh) {
      double c = std::numeric_limits<double>::infinity();
      if (bw > 0) c = std::min(c, W / bw);
      if (bh > 0) c = std::min(c, H / bh);
      return c;
    };
    double cap = capFor(p.box.x, p.box.y);
    if (options.rotate90) cap = std::max(cap, capFor(p.box.y, p.box.x));
    sMax = std::min(sMax, cap);
  }
  const double sFull = totalArea > 0 ? std::sqrt(double(W) * H / totalArea) : sMax;  // 100% fill
  sMax = std::min(sMax, sFull);
  if (!std::isfinite(sMax)) {
    // Every chart is a point: the scale changes nothing.
    sMax = 1.0;
  }

  // Trials run in rounds of up to two, on two threads when the machine has them. The scales of a
  // round depend only on earlier rounds, so the result does not depend on the thread count.
  struct Job {
    double s = 0;
    bool alt = false, ok = false;
    double placed = 0;  // share of the chart area placed
    int usedH = 0;
    std::vector<Placement> pl;
    Page page;
  };
  Packer pk2(pk);  // the second worker: same prepared charts, its own scratch
  Job jobs[2];
  const unsigned hw = options.threads ? options.threads : std::thread::hardware_concurrency();
  const bool twoThreads = hw >= 2;
  auto runJob = [&](Job& j, Packer& p) {
    const float fs = float(j.s);
    j.ok = fs > 0.0f && p.packOne(W, H, fs, j.pl, j.page, j.alt);
    j.placed = totalArea > 0 ? p.placedArea / totalArea : 1.0;
    j.usedH = j.page.usedH;
  };
  auto runRound = [&](int n) {
    res.trials += uint32_t(n);
    if (n == 2 && twoThreads) {
      std::exception_ptr err;
      std::thread t([&] {
        try {
          runJob(jobs[1], pk2);
        } catch (...) {
          err = std::current_exception();
        }
      });
      try {
        runJob(jobs[0], pk);
      } catch (...) {
        t.join();
        throw;
      }
      t.join();
      if (err) std::rethrow_exception(err);
    } else {
      for (int k = 0; k < n; ++k) runJob(jobs[k], k ? pk2 : pk);
    }
    if (std::getenv("RADATLAS_PACK_TRACE"))
      for (int k = 0; k < n; ++k)
        std::fprintf(stderr, "trial s %.5f alt %d ok %d placed %.3f usedH %d\n", jobs[k].s, int(jobs[k].alt), int(jobs[k].ok), jobs[k].placed, jobs[k].usedH);
    for (int k = 0; k < n; ++k)
      if (jobs[k].ok && float(jobs[k].s) > res.scale) {
        res.scale = float(jobs[k].s);
        res.placements = jobs[k].pl;
      }
  };

  // Search on the scale. What a trial leaves tells where to go next: a success that used only the
  // lower usedH rows can grow by about sqrt(H / usedH); a failure that placed a share f of the
  // area must shrink by about sqrt(f). Each round tries two scales: before a bracket exists, the
  // estimate and a step beyond it; inside a bracket [lo, hi), points near the estimate or the
  // thirds (log scale), or for few charts a second opinion on hi. Stops when hi / lo is under
  // kBracketFew (few charts: cheap trials) or kBracketMany (each trial is a full packing of many
  // charts, and the last 1% of scale is worth at most 2% of utilization). Success is not monotone
  // in the scale (a slightly larger scale can pack where a smaller one did not): hi is the
  // lowest failure above the best success.
  double lo = 0, predLo = 0, loPlacedFail = 1.0;
  struct Failure {
    double s;
    bool altTried;  // failed with both chart orders
  };
  std::vector<Failure> failures;
  auto lowestFailureAbove = [&]() -> const Failure* {
    const Failure* h = nullptr;
    for (const Failure& f : failures)
      if (f.s > lo && (!h || f.s < h->s)) h = &f;
    return h;
  };
  auto hiAbove = [&] {
    const Failure* f = lowestFailureAbove();
    return f ? f->s : std::numeric_limits<double>::infinity();
  };
  // Few charts: success is least monotone (one big chart decides) and trials are cheap, so a
  // failure in the bracket gets a second opinion from the other chart order.
  const bool secondOpinions = pk.order.size() <= kProbeCharts;
  for (int round = 0;; ++round) {
    const Failure* hf = lowestFailureAbove();
    const double hi = hf ? hf->s : std::numeric_limits<double>::infinity();
    double c0, c1;
    bool alt0 = false;
    if (lo == 0 && !std::isfinite(hi)) {
      c0 = std::min(sMax, sFull * std::sqrt(0.70));
      c1 = std::min(sMax, sFull * std::sqrt(0.78));
    } else if (lo == 0) {
      // Below this every chart is a sub-texel speck: smaller scales pack the same footprints.
      if (hi * maxBox < 0.05 || !(float(hi) > 0.0f))
        throw Error("atlas packing: " + std::to_string(pk.order.size()) + " charts do not fit in one " +
                    std::to_string(W) + "x" + std::to_string(H) + " page with padding " + std::to_string(pk.pad) +
                    " at any scale");
      c1 = hi * std::clamp(std::sqrt(loPlacedFail) * 0.99, 0.85, 0.97);
      c0 = c1 * 0.92;
    } else if (!std::isfinite(hi)) {
      c0 = std::min(sMax, lo * std::clamp(predLo / lo * 0.995, 1.004, 1.3));
      c1 = std::min(sMax, c0 * 1.01);
    } else if (!hf->altTried && secondOpinions) {
      // The lowest failure gets a second opinion from the other chart order (one big chart that
      // did not fit often fits when placed earlier), beside a point under it.
      c0 = hi;
      alt0 = true;
      c1 = std::sqrt(lo * hi);
      if (predLo > lo * 1.002 && predLo < hi) c1 = std::max(lo * 1.002, std::min(predLo * 0.997, hi / 1.002));
    } else {
      const double r = std::cbrt(hi / lo);
      c0 = lo * r;
      c1 = lo * r * r;
      // A wide bracket with an estimate inside: try just under and just over the estimate.
      if (hi > lo * 1.012 && predLo > lo * 1.002 && predLo < hi) {
        const double a = std::max(lo * 1.002, predLo * 0.997), b = std::min(hi / 1.002, a * 1.007);
        if (b > a) c0 = a, c1 = b;
      }
    }
    jobs[0].s = c0;
    jobs[1].s = c1;
    jobs[0].alt = alt0;
    jobs[1].alt = false;
    const int n = alt0 || c1 > c0 * (1.0 + 1e-7) ? 2 : 1;
    runRound(n);
    for (int k = 0; k < n; ++k) {
      const Job& j = jobs[k];
      if (j.ok) {
        if (j.s > lo) {
          lo = j.s;
          predLo = j.s * std::sqrt(double(H) / std::max(1, j.usedH));
        }
      } else if (j.alt) {
        for (Failure& f : failures)
          if (f.s == j.s) f.altTried = true;
      } else {
        failures.push_back({j.s, false});
      }
    }
    if (lo == 0) {
      // The lowest failure's placed share guides the next shrink.
      double fmin = std::numeric_limits<double>::infinity();
      for (int k = 0; k < n; ++k)
        if (!jobs[k].ok && jobs[k].s < fmin) fmin = jobs[k].s, loPlacedFail = jobs[k].placed;
    }
    const double h2 = hiAbove();
    if (lo > 0 && (h2 <= lo * (secondOpinions ? kBracketFew : kBracketMany) || lo >= sMax * (1 - 1e-9))) break;
    if (round >= 20) break;  // non-monotone corner cases: keep the best found
  }
  // Few charts: trials are cheap and success is least monotone (one big chart decides), so probe
  // inside the bracket and a little above it with both orders.
  const double hi = hiAbove();
  if (secondOpinions && lo > 0 && std::isfinite(hi)) {
    for (int k = 1; k <= 5; ++k) {
      const double sp = std::min(sMax, k <= 3 ? lo * std::pow(hi / lo, 0.25 * k) : hi * (1.0 + 0.006 * (k - 3)));
      if (!(float(sp) > res.scale)) continue;
      jobs[0].s = jobs[1].s = sp;
      jobs[0].alt = false;
      jobs[1].alt = true;
      runRound(2);
    }
  }
  return res;
}

PackResult packScaled(const std::vector<PackChart>& charts, float scale, const PackOptions& options) {
  if (!std::isfinite(scale) || !(scale > 0.0f))
    throw Error("atlas packing: scale " + std::to_string(scale) + " must be positive and finite");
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
    if (pk.tooBig)
      throw Error("atlas packing: chart " + std::to_string(i) + " is larger than a " + std::to_string(W) + "x" +
                  std::to_string(H) + " page at " + std::to_string(scale) +
                  " texels per unit, or its UVs lie over 16M texels from the origin");
    if (!pk.placeOn(pages.back(), i, n, res.placements[i]))
      throw Error("atlas packing: chart " + std::to_string(i) + " (" + std::to_string(pk.shapes[0].w) + "x" +
                  std::to_string(pk.shapes[0].h) + " texels) does not fit a " + std::to_string(W) + "x" +
                  std::to_string(H) + " page at " + std::to_string(scale) + " texels per unit");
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
