// The library names options by their API names (e.g. "BakeOptions::atlas.width/height"); the CLI
// shows its users the flag that sets them instead, and turns the error kind into an exit status.
#include <array>
#include <utility>

#include "cli/cli.h"

namespace radatlas::cli {

namespace {

// API option name -> flag. Longer names first where one is a prefix of another.
constexpr std::pair<std::string_view, std::string_view> kFlags[] = {
    {"RadiosityOptions::refineHemicubeResolution", "--refine-hemicube"},
    {"RadiosityOptions::hemicubeResolution", "--hemicube"},
    {"RadiosityOptions::elementTexels", "--element-texels"},
    {"RadiosityOptions::elementBudget", "--element-budget"},
    {"GatherOptions::indirectRays", "--gather-rays"},
    {"GatherOptions::enabled", "--no-gather"},
    {"ImportOptions::allowOutsidePaths", "--allow-outside-paths"},
    {"BakeOptions::atlas.width/height", "--res"},
    {"BakeOptions::memoryLimitBytes", "--memory-limit"},
    {"BakeOptions::atlas.texelsPerUnit", "--texels-per-unit"},
    {"BakeOptions::atlas.maxResolution", "--max-res"},
    {"BakeOptions::maxPages", "--max-pages"},
    {"BakeOptions::atlas.padding", "--padding"},
    {"BakeOptions::atlas.seed", "--seed"},
    {"BakeOptions::exposure", "--exposure"},
    {"BakeOptions::lightmap.dilation", "--dilation"},
    {"BakeOptions::radiosity.refineHemicubeResolution", "--refine-hemicube"},
    {"BakeOptions::radiosity.hemicubeResolution", "--hemicube"},
    {"BakeOptions::radiosity.tolerance", "--tolerance"},
    {"BakeOptions::radiosity.bounces", "--bounces"},
    {"BakeOptions::radiosity.elementTexels", "--element-texels"},
    {"BakeOptions::radiosity.elementBudget", "--element-budget"},
    {"RenderOptions::width/height", "--size"},
    {"RenderOptions::exposure", "--exposure"},
    {"RenderOptions::weights", "--weights"},
    {"RenderOptions::camera", "--camera"},
    {"PrepareOptions::weldTolerance", "--weld"},
    {"AtlasOptions::width/height", "--res"},
    {"AtlasOptions::texelsPerUnit", "--texels-per-unit"},
    {"AtlasOptions::maxResolution", "--max-res"},
    {"AtlasOptions::padding", "--padding"},
    {"AtlasOptions::creaseAngleDegrees", "--crease-angle"},
    {"AtlasOptions::maxDistortion", "--max-distortion"},
    {"AtlasOptions::maxStretch", "--max-stretch"},
    {"AtlasOptions::minFill", "--min-fill"},
    {"AtlasOptions::minChartTexels", "--min-chart-texels"},
    {"AtlasOptions::longChartShare", "--long-chart-share"},
};

}  // namespace

std::string flagMessage(std::string message) {
  // The library's function names ("renderPreview: ...") mean nothing to a CLI user.
  for (const std::string_view fn : {"renderPreview: ", "bakeScene: ", "bakeLightmaps: ", "buildAtlas: ", "solveRadiosity: "})
    if (message.rfind(fn, 0) == 0) message.erase(0, fn.size());
  for (const auto& [api, flag] : kFlags)
    for (size_t at = message.find(api); at != std::string::npos; at = message.find(api, at + flag.size()))
      message.replace(at, api.size(), flag);
  return message;
}

int exitStatus(const Error& e) { return e.kind() == Error::Input ? 2 : 3; }

}  // namespace radatlas::cli
