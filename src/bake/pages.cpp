// The bake's atlas: a fixed page, or a density on as many pages as needed (up to maxPages).
#include "bake/pages.h"

#include <cmath>
#include <cstdio>

namespace radatlas::bake {

void checkPageOptions(const BakeOptions& o) {
  const AtlasOptions& a = o.atlas;
  if ((a.width == 0) != (a.height == 0))
    throw Error("bakeScene: BakeOptions::atlas.width/height must both be > 0 (a fixed page) or both 0 (density mode)");
  if (a.width == 0 && !(a.texelsPerUnit > 0 && std::isfinite(a.texelsPerUnit)))
    throw Error("bakeScene: BakeOptions::atlas.texelsPerUnit must be positive and finite when "
                "BakeOptions::atlas.width/height are 0 (density mode)");
  if (o.maxPages == 0) throw Error("bakeScene: BakeOptions::maxPages must be >= 1");
}

Atlas buildBakeAtlas(gpu::Context& gpu, const PreparedMesh& mesh, const BakeOptions& o, const Progress& progress,
                     std::vector<std::string>& warnings) {
  Atlas atlas = buildAtlas(gpu, mesh, o.atlas, progress);
  if (o.atlas.width != 0 || atlas.pages <= o.maxPages) return atlas;
  const uint32_t asked = atlas.pages;
  AtlasOptions ao = o.atlas;
  // Pages are packed, not continuous: the first guess can still need one page too many, so a few
  // rounds, each a little below the ratio.
  for (int round = 0; round < 4 && atlas.pages > o.maxPages; ++round) {
    ao.texelsPerUnit *= float(0.97 * std::sqrt(double(o.maxPages) / double(atlas.pages)));
    atlas = buildAtlas(gpu, mesh, ao, progress);
  }
  char b[400];
  if (atlas.pages > o.maxPages) {
    std::snprintf(b, sizeof b,
                  "bakeScene: the charts need %u pages of at most %ux%u at BakeOptions::atlas.texelsPerUnit %.6g, "
                  "more than BakeOptions::maxPages %u, and still %u at %.6g",
                  asked, o.atlas.maxResolution, o.atlas.maxResolution, double(o.atlas.texelsPerUnit), o.maxPages,
                  atlas.pages, double(ao.texelsPerUnit));
    throw Error(b);
  }
  std::snprintf(b, sizeof b,
                "BakeOptions::atlas.texelsPerUnit %.6g needs %u pages of at most %ux%u, more than "
                "BakeOptions::maxPages %u: baked at %.6g texels per unit on %u page%s",
                double(o.atlas.texelsPerUnit), asked, o.atlas.maxResolution, o.atlas.maxResolution, o.maxPages,
                double(ao.texelsPerUnit), atlas.pages, atlas.pages == 1 ? "" : "s");
  warnings.emplace_back(b);
  atlas.report.pageChoice += std::string(" (") + b + ")";
  return atlas;
}

}  // namespace radatlas::bake
