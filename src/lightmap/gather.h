// Per-texel final gather: every lightmap texel's irradiance computed at its own surface point from
// the solved radiosity (docs/RADIOSITY.md, "Final gather"). Internal to the lightmap stage.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "gpu/context.h"
#include "radatlas/lightmap.h"

namespace radatlas::lightmap {

/// What the splat of one page gave the gather: which chart touches each texel, where each gutter
/// texel takes its value from, and the coarse solution's indirect irradiance splatted there.
struct PageSplat {
  uint32_t width = 0, height = 0;
  std::vector<uint32_t> chart;                   // per texel: chart id + 1, 0 = no chart touches it
  std::vector<uint32_t> seed;                    // per texel: dilation source texel + 1, 0 = none
  std::vector<float> coverage;                   // per texel: covered fraction
  std::vector<std::vector<glm::vec3>> indirect;  // per group, per texel: lightmap value (H / pi)
};

/// Hemisphere rays of a texel gathered on the lattice of stride `stride` (Embree back end):
/// indirectRays, times stride / indirectRaysStride when that is more than 1 (at most 2^20).
/// Cost: O(1).
uint32_t indirectRaysAt(const GatherOptions& options, uint32_t stride);

/// Whether the indirect pass runs on the GPU back end: Gpu always, Cpu never, Auto on a device
/// that is not a CPU (gpu::DeviceInfo::type != "cpu") for at most options.gpuMaxTriangles
/// prepared triangles. Cost: O(1).
bool gatherOnGpu(const GatherOptions& options, const std::string& deviceType, size_t triangles);

/// Irradiance (W/m^2) per group and texel of every page: result[page][group][texel], defined on
/// texels a chart touches (0 elsewhere). Deterministic for given inputs, options and seed,
/// whatever the thread count, on either back end of the indirect pass (options.backend; `gpu`
/// is the device of the Gpu back end and decides Auto). Cost: docs/RADIOSITY.md (rays per
/// gathered texel, or one hemicube per gathered texel). Consumes `pages[p].indirect` on touched
/// texels and on untouched texels with a dilation seed: afterwards it holds the radiance pass 2
/// reads (direct + pi x the splat's value; an untouched texel its seed's).
std::vector<std::vector<std::vector<glm::vec3>>> finalGather(gpu::Context& gpu, const Scene& scene,
                                                             const PreparedMesh& mesh, const Atlas& atlas,
                                                             const RadiosityResult& radiosity,
                                                             std::vector<PageSplat>& pages,
                                                             const GatherOptions& options, LightmapReport& report,
                                                             const Progress& progress);

}  // namespace radatlas::lightmap
