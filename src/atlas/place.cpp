// pack() and place(): the accepted charts are packed into pages, and their placements become the
// UVs of prepared and removed triangles.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "atlas/build.h"

namespace radatlas::atlas {

Packed pack(const std::vector<Accepted>& accepted, const AtlasOptions& options, double density, bool eighthTurns,
            double scaleHint, double scaleFloor) {
  const bool fixed = options.width != 0;
  Packed out;
  out.charts.resize(accepted.size());
  for (size_t c = 0; c < accepted.size(); ++c) {
    std::vector<glm::vec2>& uv = out.charts[c].uv;
    uv.reserve(accepted[c].tri.size() * 3);
    for (const glm::uvec3& f : accepted[c].tri)
      for (int k = 0; k < 3; ++k) uv.push_back(glm::vec2(accepted[c].uv[f[k]]));
  }
  PackOptions po;
  po.padding = options.padding;
  po.rotate90 = true;
  po.alignToMinimalRectangle = false;  // charts are already aligned (the fill test needed it)
  po.threads = options.threads;
  po.minChartTexels = options.minChartTexels;
  po.eighthTurns = eighthTurns;
  po.scaleHint = scaleHint;
  po.scaleFloor = scaleFloor;
  PackResult& pr = out.result;
  if (accepted.empty()) {
    pr.width = fixed ? options.width : 1, pr.height = fixed ? options.height : 1, pr.pages = 1;
    pr.scale = float(density);
  } else {
    // The packer's refusals name its own terms; the user changes the atlas options.
    try {
      if (fixed) {
        po.width = options.width, po.height = options.height;
        pr = packFixed(out.charts, po);
      } else {
        po.width = po.height = options.maxResolution;
        pr = packScaled(out.charts, options.texelsPerUnit, po);
      }
    } catch (const Error& e) {
      const std::string hint = fixed ? " (raise AtlasOptions::width/height or lower AtlasOptions::padding)"
                                     : " (lower AtlasOptions::texelsPerUnit or raise AtlasOptions::maxResolution)";
      const std::string what = e.what();
      // Once: a bake that lowers its density to fit its pages places again, and may fail again.
      if (what.find(hint) != std::string::npos) throw;
      throw Error(what + hint, e.kind());
    }
  }
  return out;
}

std::string pageChoice(const PackResult& pr, const AtlasOptions& o) {
  char b[400];
  if (o.width != 0)
    std::snprintf(b, sizeof b,
                  "%ux%u page as given; %.6g texels per unit, the largest uniform density at which every chart fits it",
                  pr.width, pr.height, double(pr.scale));
  else if (pr.pages > 1)
    std::snprintf(b, sizeof b,
                  "%u pages of %ux%u: the charts at %.6g texels per unit need more than one page of at most %u a side",
                  pr.pages, pr.width, pr.height, double(pr.scale), o.maxResolution);
  else
    std::snprintf(b, sizeof b,
                  "one %ux%u page: the charts at %.6g texels per unit fit one page of at most %u a side; packed into "
                  "the smallest near-square page found, then cut to the box the charts use",
                  pr.width, pr.height, double(pr.scale), o.maxResolution);
  return b;
}

namespace {

/// A zero-area sliver can be thinner than float UVs (and the evaluator's 1/65536-texel grid)
/// resolve: raise its apex to 1/1000 texel above the longest edge. It is alone in its chart and
/// the packer's 1/256-texel margin covers the move. `placed` holds its 3 texel-space corners.
void liftSliver(const std::vector<glm::vec2>& placed, uint32_t t, glm::vec2 inv, std::vector<glm::vec2>& allUV) {
  glm::dvec2 q[3];
  for (int k = 0; k < 3; ++k) q[k] = glm::dvec2(placed[k]);
  int base = 0;
  double best = -1;
  for (int k = 0; k < 3; ++k)
    if (double l = glm::length(q[(k + 1) % 3] - q[k]); l > best) best = l, base = k;
  const glm::dvec2 a = q[base], b = q[(base + 1) % 3];
  glm::dvec2& c = q[(base + 2) % 3];
  if (best > 0) {
    const glm::dvec2 d = (b - a) / best;
    glm::dvec2 n(-d.y, d.x);
    double h = glm::dot(c - a, n);
    if (h < 0) n = -n, h = -h;
    const double minH = 1e-3;
    if (h < minH) c += n * (minH - h);
    for (int k = 0; k < 3; ++k) allUV[3 * t + k] = glm::vec2(q[k]) * inv;
  }
}

}  // namespace

Placed place(std::vector<Accepted>& accepted, const Packed& packed, size_t ntPrepared,
             const std::vector<uint32_t>& removedOf, Atlas& atlas, std::vector<glm::vec2>& allUV) {
  const PackResult& pr = packed.result;
  AtlasReport& rep = atlas.report;
  atlas.width = pr.width, atlas.height = pr.height, atlas.pages = std::max(1u, pr.pages);
  rep.texelsPerUnit = pr.scale;
  const glm::vec2 inv(1.0f / float(atlas.width), 1.0f / float(atlas.height));
  Placed out;
  out.chartCorners.resize(accepted.size());
  out.chartPage.resize(accepted.size());
  for (size_t c = 0; c < accepted.size(); ++c) {
    const Placement& pl = pr.placements[c];
    const std::vector<glm::vec2> placed = placeChart(packed.charts[c], pr.scale, pl);
    if (pl.grow > 1.0f || pl.thicken != glm::vec2(1.0f)) ++rep.grownCharts;
    else if (pl.shift != glm::vec2(0.0f)) ++rep.shiftedCharts;
    const std::vector<uint32_t>& tris = accepted[c].triangles;
    for (size_t i = 0; i < tris.size(); ++i)
      for (int k = 0; k < 3; ++k) allUV[3 * tris[i] + k] = placed[3 * i + k] * inv;
    out.chartPage[c] = std::min(pl.page, atlas.pages - 1);
    out.chartCorners[c] = placed;
    if (tris.front() >= ntPrepared) {
      // A chart of removed triangles (extra triangles never join prepared ones).
      ++rep.removedCharts;
      if (tris.size() == 1) liftSliver(placed, tris[0], inv, allUV);
      for (uint32_t t : tris) {
        const uint32_t r = removedOf[t - ntPrepared];
        atlas.removedHasChart[r] = 1;
        atlas.removedPage[r] = pl.page;
        for (int k = 0; k < 3; ++k) atlas.removedUV[3 * r + k] = allUV[3 * t + k];
      }
      continue;
    }
    const uint32_t id = uint32_t(atlas.charts.size());
    AtlasChart& ch = atlas.charts.emplace_back();
    ch.triangles = accepted[c].triangles;
    ch.page = pl.page;
    ch.splits = accepted[c].depth;
    glm::vec2 lo(1e30f), hi(-1e30f);
    for (const glm::vec2& p : placed) lo = glm::min(lo, p), hi = glm::max(hi, p);
    ch.origin = glm::uvec2(glm::max(glm::floor(lo), glm::vec2(0.0f)));
    ch.size = glm::uvec2(glm::max(glm::ceil(hi) - glm::vec2(ch.origin), glm::vec2(0.0f)));
    for (uint32_t t : ch.triangles) {
      atlas.trianglePage[t] = pl.page;
      atlas.triangleChart[t] = id;
      for (int k = 0; k < 3; ++k) atlas.cornerUV[3 * t + k] = allUV[3 * t + k];
    }
  }
  return out;
}

}  // namespace radatlas::atlas
