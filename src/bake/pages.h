// The bake's atlas in either page mode (BakeOptions::atlas): a fixed page, or a density on as many
// pages as the charts need, within BakeOptions::maxPages.
#pragma once
#include <string>
#include <vector>

#include "radatlas/bake.h"

namespace radatlas::bake {

/// Throws Error (Input) when BakeOptions::atlas is in neither mode or maxPages is 0.
void checkPageOptions(const BakeOptions& options);

/// buildAtlas(gpu, mesh, options.atlas); in density mode, when the charts need more than
/// options.maxPages pages, again at a density lowered by the square root of the page ratio (the
/// pages' area goes with the density squared), at most 4 times, and one line in `warnings` naming
/// the asked and the used density. Throws Error when even that does not fit (and as buildAtlas).
Atlas buildBakeAtlas(gpu::Context& gpu, const PreparedMesh& mesh, const BakeOptions& options, const Progress& progress,
                     std::vector<std::string>& warnings);

}  // namespace radatlas::bake
