// Bit-row helpers of the packer (pack_bitmap.h).
#include "atlas/pack_bitmap.h"

#include <algorithm>

namespace radatlas::atlas::packing {

int longestRun(const uint64_t* r, int nbits, int* start) {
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

void shiftRowUp(uint64_t* r, int words, int k) {
  if (k == 0) return;
  for (int q = words - 1; q >= 0; --q) r[q] = (r[q] << k) | (q > 0 ? r[q - 1] >> (64 - k) : 0);
}

// Builds dil (fp dilated by pad in Chebyshev distance) and the per-row runs.

}  // namespace radatlas::atlas::packing
