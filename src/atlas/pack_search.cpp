// The packer's page and first-fit search (pack_search.h).
#include "atlas/pack_search.h"

#include <algorithm>
#include <bit>
#include <iterator>

namespace radatlas::atlas::packing {

void Page::init(int width, int height, int padding) {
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
    runs[k].resize(size_t(PH - (1 << k) + 1));
    for (std::vector<Run>& rr : runs[k]) rr.assign(1, Run{0, PW});  // an empty page: one run per row
    dirtyLo[k].assign(PH - (1 << k) + 1, PW);
    dirtyHi[k].assign(PH - (1 << k) + 1, -1);
  }
  usedW = usedH = 0;
  resume.clear();
}

const std::vector<Page::Run>& Page::rowRuns(int k, int R) const {
  std::vector<Run>& rr = runs[k][size_t(R)];
  int& lo = dirtyLo[k][size_t(R)];
  int& hi = dirtyHi[k][size_t(R)];
  if (lo > hi) return rr;
  // Occupancy only grows: the runs that meet lo..hi may shrink, split or go; the others stay.
  const auto first = std::partition_point(rr.begin(), rr.end(), [lo](const Run& r) { return r.end <= lo; });
  const auto last = std::partition_point(first, rr.end(), [hi](const Run& r) { return r.start <= hi; });
  if (first != last) {
    const int from = first->start, to = std::prev(last)->end;
    const uint64_t* row = blk[k].row(R);
    const int words = blk[k].wpr;
    runsTmp.clear();
    for (int c = from; c < to;) {
      const int a = nextClearBit(row, words, c);
      if (a >= to) break;
      const int b = std::min(to, nextSetBit(row, words, a));
      runsTmp.push_back({a, b});
      c = b;
    }
    const auto at = rr.erase(first, last);
    rr.insert(at, runsTmp.begin(), runsTmp.end());
  }
  lo = PW;
  hi = -1;
  return rr;
}

int Page::nextStart(const std::vector<Run>& rr, int len, int c, size_t& at) const {
  if (len <= 0) return c < PW ? c : PW;  // no core to place (only empty dilated rows): every X
  for (; at < rr.size(); ++at) {
    const Run& r = rr[at];
    const int from = std::max(c, r.start);
    if (r.end - from >= len) return from;
  }
  return PW;
}

bool Page::rowFits(const Shape& s, int r, int X, int Y, int& nextX) const {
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

bool Page::fits(const Shape& s, int X, int Y, int& nextX, int& hint) const {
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

bool Page::find(const Shape& s, int yMax, int& outX, int& outY) {
  const int wd = s.dil.w, hd = s.dil.h;
  if (wd > PW || hd > PH) return false;
  yMax = std::min(yMax, PH - hd);
  Resume* rs = nullptr;
  int startY = 0, startX = 0;
  if (s.dil.bits.size() <= kResumeMaxWords) {
    rs = &resume[dilHash(s.dil)];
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

bool Page::scanAll(const Shape& s, int yMax, int& outX, int& outY) const {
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

bool Page::scan(const Shape& s, int startY, int startX, int yMax, int& outX, int& outY) const {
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
  int Y = startY, hint = s.probe[0];
  while (Y <= yMax) {
    // Filter, coarse bands first: a page band whose longest free run is shorter than the
    // chart's core there rules out this Y, and the Ys just above whose bands of chart rows
    // have cores as long.
    int skip = 0;
    for (int k = top; k >= std::max(0, top - 2) && !skip; --k) {
      const std::vector<int>& core = s.core[k];
      for (int r : s.ticks[k]) {
        const int m = freeRun(k, Y + r);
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
    // i.e. the starts of free runs of at least the core's length, less the core's start.
    const std::vector<Run>& coreRuns = rowRuns(kc, Y + rc);
    int X = Y == startY ? startX : 0, nx = 0;  // every X' < X fails at this Y
    size_t at = 0;                             // the run of coreRuns nextStart stopped at
    while (X <= lastX) {
      const int c = nextStart(coreRuns, lenc, X + atc, at);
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

void Page::updateFree(int k, int R, int cx0, int cx1) {
  const int at = maxFreeAt[k][R], len = maxFree[k][R];
  if (len <= 0 || at > cx1 || at + len - 1 < cx0) return;  // stale already, full, or not cut
  maxFree[k][R] = kStale;
}

void Page::place(const Shape& s, int X, int Y) {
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
    updateFree(0, y0 + j, cx0, cx1);
    markDirty(0, y0 + j, cx0, cx1);
  }
  const int qa = q0, qb = std::min(blk[0].wpr - 1, q0 + s.fp.wpr);
  for (int k = 1; k < levels; ++k) {
    const int half = 1 << (k - 1), rows = blk[k].h;
    for (int R = std::max(0, y0 - (1 << k) + 1); R <= std::min(rows - 1, y1); ++R) {
      uint64_t* o = blk[k].row(R);
      const uint64_t *l0 = blk[k - 1].row(R), *l1 = blk[k - 1].row(R + half);
      for (int q = qa; q <= qb; ++q) o[q] = l0[q] | l1[q];
      updateFree(k, R, cx0, cx1);
      markDirty(k, R, cx0, cx1);
    }
  }
  usedW = std::max(usedW, X + s.w);
  usedH = std::max(usedH, Y + s.h);
}

}  // namespace radatlas::atlas::packing
