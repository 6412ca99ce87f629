// The packer proper: charts prepared once (angle, area, box, orders), their footprints at a
// scale, and placing them on pages. packFixed (pack_scale.cpp) and packScaled (pack.cpp) drive it.
#pragma once
#include <cstdint>
#include <vector>

#include "atlas/pack.h"
#include "atlas/pack_search.h"

namespace radatlas::atlas::packing {

constexpr uint32_t kMaxSide = 32768;

// Footprints differing from their half turn in more than this share of texels also try half turns.
constexpr double kHalfTurnShare = 0.1;
// PackOptions::eighthTurns: the angle, and the charts that try it (area under this share of the
// aligned box: near-rectangles gain nothing from it).
constexpr float kEighthTurn = 0.785398163f;
constexpr double kEighthTurnBoxFill = 0.8;
// A 1/1024-texel margin keeps a counted centre covered through float UVs (ulp 4.9e-4 near 4096
// at worst, half of it in rounding) and the evaluator's 1/65536-texel snapping.
constexpr double kCentreMargin = 1.0 / 1024.0;

// A chart prepared once: alignment angle, area and box at scale 1.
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
  Shape shapes[8];  // 0-3: quarter turns; 4-7: the same after an eighth turn (eighthTurns)
  int shapeIdx[8] = {0, 1, 2, 3, 4, 5, 6, 7};  // the first buildShapes() of these are in use
  int maxSide = 0;       // longest footprint side that can fit a page
  bool tooBig = false;   // the last buildShapes refused the chart (too big or too far out)
  float grow = 1.0f;     // the last buildShapes' minimum-footprint growth, thickening and shift
  glm::vec2 thicken{1.0f};
  glm::vec2 shift{0.0f};
  Bitmap turnTmp;

  Packer(const std::vector<PackChart>& c, const PackOptions& o);

  // Footprints of chart i at `scale` in every allowed orientation; returns how many (shapeIdx).
  int buildShapes(uint32_t i, float scale);

  // shapes[b + 1] (a quarter turn) and, with halfTurns, shapes[b + 2], shapes[b + 3] (half turns)
  // from shapes[b], rasterised and dilated; halfFootprintDone: shapes[b + 2].fp is already turned.
  void deriveTurns(int b, bool halfTurns, bool halfFootprintDone);

  // PackOptions::minChartTexels: shifts / grows pts (chart p at `scale`) and sets grow, shift.
  void meetMinimumFootprint(const Prepared& p, float scale);

  // Places chart i on `page` if it fits; fills the placement.
  bool placeOn(Page& page, uint32_t i, int nShapes, Placement& out);

  double placedArea = 0;  // chart area placed by the last packOne

  // One page of W x H at `scale`: true when every chart fits.
  bool packOne(int W, int H, float scale, std::vector<Placement>& out, Page& page, bool alt = false);
};

}  // namespace radatlas::atlas::packing
