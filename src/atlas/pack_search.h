// The packer's page: occupancy bitmap with band levels, and the exact first-fit search in
// scanline order (bottom-left) with its accelerations (see pack.cpp's design notes).
#pragma once
#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "atlas/pack_footprint.h"

namespace radatlas::atlas::packing {

// Occupancy of one page, with a free border of pad texels on every side so that a dilated
// footprint may stick out of the page (the gutter needs no texels beyond the page edge).
struct Page {
  int W = 0, H = 0, pad = 0, PW = 0, PH = 0, levels = 1;
  // blk[0] is the occupancy (PW x PH, one spare word per row so windows never read past it);
  // row R of blk[k] is the OR of occupancy rows R .. R + 2^k - 1.
  Bitmap blk[kLevels];
  // Longest free run per row of each level and where it starts, computed when the search reads
  // it: kStale marks a row whose run a placement may have cut (most rows a placement touches are
  // touched again before any search reads them). A cache, hence mutable.
  static constexpr int kStale = -1;
  mutable std::vector<int> maxFree[kLevels];
  mutable std::vector<int> maxFreeAt[kLevels];
  int freeRun(int k, int R) const {
    int& m = maxFree[k][size_t(R)];
    if (m == kStale) m = longestFreeRun(blk[k].row(R), PW, &maxFreeAt[k][size_t(R)]);
    return m;
  }
  // Free runs [start, end) of each row of each level, in order, clipped to the padded page. A
  // placement marks the columns it filled in each row it touched (dirtyLo..dirtyHi); the search
  // lists again only the runs those columns cut, when it next reads the row (every chart's search
  // reads the same rows over and over; tiny charts add a few texels to a row of hundreds of runs).
  // A cache, hence mutable. maxFree stays beside it: the band filter reads many rows it never
  // lists, and the longest run taken from these lists instead was 10-25% slower on the bench.
  struct Run {
    int start, end;
  };
  mutable std::vector<std::vector<Run>> runs[kLevels];
  mutable std::vector<int> dirtyLo[kLevels], dirtyHi[kLevels];  // dirtyLo > dirtyHi: up to date
  mutable std::vector<Run> runsTmp;                             // rowRuns' scratch
  const std::vector<Run>& rowRuns(int k, int R) const;
  void markDirty(int k, int R, int cx0, int cx1) {
    dirtyLo[k][size_t(R)] = std::min(dirtyLo[k][size_t(R)], cx0);
    dirtyHi[k][size_t(R)] = std::max(dirtyHi[k][size_t(R)], cx1);
  }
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

  void init(int width, int height, int padding);

  const Bitmap& occ() const { return blk[0]; }

  // The first c' >= c such that texels c' .. c'+len-1 of a row's free runs `rr` are all free,
  // PW when there is none: walks the runs from index `at` (0 for a new row; calls on one row with
  // growing c continue where the last one stopped).
  int nextStart(const std::vector<Run>& rr, int len, int c, size_t& at) const;

  // Does row r of the dilated shape at padded (X, Y) miss every occupied texel? If not, nextX
  // is a position such that every X' in (X, nextX) fails on this row too: the lowest conflicting
  // chart texel must get past the whole occupied run it hit.
  bool rowFits(const Shape& s, int r, int X, int Y, int& nextX) const;

  // Does the whole dilated shape fit at padded (X, Y)? The row that failed last is tried first:
  // consecutive candidates tend to fail on the same row.
  bool fits(const Shape& s, int X, int Y, int& nextX, int& hint) const;

  // First fit in scanline order with Y <= yMax (padded coordinates).
  bool find(const Shape& s, int yMax, int& outX, int& outY);

  // Reference for tests: every position in scanline order, no filter, no skip, no resume.
  bool scanAll(const Shape& s, int yMax, int& outX, int& outY) const;

  bool scan(const Shape& s, int startY, int startX, int yMax, int& outX, int& outY) const;

  // Marks a row's longest free run stale only when the new texels, all in columns cx0..cx1, may
  // have cut it: runs only shrink, so an untouched longest run stays the longest.
  void updateFree(int k, int R, int cx0, int cx1);

  // Marks the footprint placed with its dilated box at padded (X, Y); the undilated box then sits
  // at page texel (X, Y).
  void place(const Shape& s, int X, int Y);
};

}  // namespace radatlas::atlas::packing
