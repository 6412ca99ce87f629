// Bit rows and bitmaps of the packer: 64-texel words, runs, mirror, transpose.
#pragma once
#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

namespace radatlas::atlas::packing {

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
int longestRun(const uint64_t* r, int nbits, int* start = nullptr);

// Longest run of clear bits among the first nbits bits of a row, and where one such run starts.
int longestFreeRun(const uint64_t* r, int nbits, int* at);

// 64x64 bit-matrix transpose in place: bit j of a[i] goes to bit i of a[j] (off-diagonal
// blocks swapped at halving sizes).
void transpose64(uint64_t* a);

inline uint64_t reverseBits(uint64_t v) {
  v = __builtin_bswap64(v);
  v = ((v >> 4) & 0x0F0F0F0F0F0F0F0Full) | ((v & 0x0F0F0F0F0F0F0F0Full) << 4);
  v = ((v >> 2) & 0x3333333333333333ull) | ((v & 0x3333333333333333ull) << 2);
  v = ((v >> 1) & 0x5555555555555555ull) | ((v & 0x5555555555555555ull) << 1);
  return v;
}


// out = in mirrored in x over a width of w bits (bit i -> bit w-1-i); both rows have `words` words.
void mirrorRow(const uint64_t* in, uint64_t* out, int words, int w);

// dst = transpose of src (dst is src.h wide and src.w tall).
void transposeBitmap(const Bitmap& src, Bitmap& dst);

// Shifts a row left (towards higher bit indices) by k < 64 bits in place.
void shiftRowUp(uint64_t* r, int words, int k);

}  // namespace radatlas::atlas::packing
