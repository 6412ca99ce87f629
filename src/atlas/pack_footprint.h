// Chart footprints of the packer: the transform shared with placeChart, conservative
// rasterisation at an integer texel offset, quarter turns, Chebyshev dilation and band cores.
#pragma once
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "atlas/pack_bitmap.h"

namespace radatlas::atlas::packing {

// Safety margin (texels) of the conservative footprint: a texel is reserved when the chart comes
// within this distance of its square. It absorbs float rounding of the final UVs (float
// texel coordinates near 4096 have ulp 4.9e-4) and of their text form.
constexpr double kMargin = 1.0 / 256.0;

// ------------------------------------------------------------------ transform shared with placeChart
struct Frame {
  double c = 1, s = 0, scale = 1;
  int rot = 0;
  bool shifted = false, thickened = false;
  double sx = 0, sy = 0;  // sub-texel shift before the quarter turn (minimum footprint)
  double tx = 1, ty = 1;  // per-axis factors after the angle, before the shift (minimum footprint)
};

inline Frame makeFrame(float scale, float angle, int rot, float grow = 1.0f, glm::vec2 shift = glm::vec2(0.0f),
                       glm::vec2 thicken = glm::vec2(1.0f)) {
  Frame f;
  f.scale = grow == 1.0f ? double(scale) : double(scale) * double(grow);
  if (shift != glm::vec2(0.0f)) f.shifted = true, f.sx = double(shift.x), f.sy = double(shift.y);
  if (thicken != glm::vec2(1.0f)) f.thickened = true, f.tx = double(thicken.x), f.ty = double(thicken.y);
  if (angle != 0.0f) {
    f.c = std::cos(double(angle));
    f.s = std::sin(double(angle));
  }
  f.rot = rot & 3;
  return f;
}

inline glm::dvec2 applyFrame(glm::vec2 uv, const Frame& f) {
  const double ax = f.scale * double(uv.x), ay = f.scale * double(uv.y);
  double bx = f.c * ax - f.s * ay, by = f.s * ax + f.c * ay;
  if (f.thickened) bx *= f.tx, by *= f.ty;
  if (f.shifted) bx += f.sx, by += f.sy;
  switch (f.rot) {  // quarter turns are exact: only swaps and negations
    case 1: return {-by, bx};
    case 2: return {-bx, -by};
    case 3: return {by, -bx};
    default: return {bx, by};
  }
}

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
};

// Conservative rasterisation of transformed points (3 per triangle) into shape.fp: texel (i, j)
// is set when a closed triangle meets the closed square [i-m, i+1+m] x [j-m, j+1+m]. The
// triangle-slab intersection is convex, so its x-extent (from the edges clipped to the slab)
// decides the row exactly.
// Returns false (and rasterises nothing) when the footprint box exceeds maxSide texels on its
// longer side, or lies so far from the origin that an integer offset to it is not exact in float
// (Placement::offset is a float: beyond 2^24 texels it would round to a neighbouring texel).
bool rasterise(const std::vector<glm::dvec2>& pts, Shape& s, double maxSide);

// The footprint of the same chart turned by `rot` quarter turns, derived from the unturned one:
// a quarter turn maps the texel grid onto itself, so the touched set turns exactly.
void turnShape(const Shape& s0, int rot, Shape& s, Bitmap& tmp);

// Texel centres that the triangles of pts (texel space) cover with a margin of `margin` texels
// (so that float UVs and the evaluator's 1/65536-texel snapping keep them covered), counted up to
// `need`. Integer translations and quarter turns keep the count.
uint32_t centresCovered(const std::vector<glm::dvec2>& pts, uint32_t need, double margin);

// The sub-texel shift that puts the incentre of the triangle with the largest inradius on a texel
// centre, and that inradius (0 when every triangle is degenerate).
glm::vec2 centreShift(const std::vector<glm::dvec2>& pts, double& inradius);

struct DilateScratch {
  std::vector<uint64_t> lev, next;
  std::vector<uint8_t> seen;
  std::vector<std::pair<int, int>> spans;
};

// Hash of a dilated bitmap and its size (keys the search resume points).
uint64_t dilHash(const Bitmap& dil);

// Builds s.dil (s.fp dilated by pad in Chebyshev distance), its band cores, ticks and probe rows.
void dilate(Shape& s, int pad, DilateScratch& sc);

// b (whose fp and origin turnShape(a, 2, b) already set) gets the rest from a: a half turn maps
// the dilated bitmap, its band cores and its probe rows onto themselves exactly (reversed rows,
// mirrored runs), so nothing needs dilating or scanning again. Ticks and probes only steer the
// search (any band or row order finds the same first fit), so mirrored ones serve.
void halfTurnDerived(const Shape& a, Shape& b);

}  // namespace radatlas::atlas::packing
