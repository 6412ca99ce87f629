// The final gather's GPU back end for the indirect pass: raster hemicubes per texel that read a
// radiance atlas (docs/RADIOSITY.md, "Final gather"). Internal to the lightmap stage.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "gpu/context.h"
#include "radatlas/atlas.h"
#include "radiosity/internal.h"

namespace radatlas::lightmap {

/// Hemicubes of every prepared triangle seen from texel points, on the GPU. Each hemicube is a
/// tile (R wide, 3R high: top face, then the upper halves of the 4 sides, rad::HemicubeLayout) of
/// one RGBA32F attachment per light group (up to 4 per render pass, the minimum every device
/// has; more groups take more passes) with a reversed D32 depth buffer, as the form-factor
/// hemicubes (src/radiosity/hemicube_gpu.cpp) are drawn. A fragment is albedo(triangle) times
/// the radiance atlas at the texel its point falls in; a compute pass sums each tile weighted by
/// the delta form factors in a fixed order. Deterministic: the same frames in the same order
/// give the same bits. Not thread-safe.
class GpuGather {
 public:
  /// triangles: one element per prepared triangle (ids = triangles, as the CPU back end's ray
  /// scene); albedo per prepared triangle; pageSize per atlas page (width, height).
  /// Throws Error(Input) for a resolution that is not even in 8..1024, Error(System) when
  /// pages * groups layers or a page exceed the device's image limits.
  GpuGather(gpu::Context& ctx, const rad::ElementSet& triangles, const Atlas& atlas,
            const std::vector<glm::vec3>& albedo, const std::vector<glm::uvec2>& pageSize, size_t groups,
            uint32_t resolution, float nearPlane, float farPlane);
  ~GpuGather();
  GpuGather(const GpuGather&) = delete;
  GpuGather& operator=(const GpuGather&) = delete;

  /// The irradiance (W/m^2) a hit on the texel reads, before albedo: irradiance[page][group][texel],
  /// texels row-major in pageSize. One upload; call before gather.
  void setRadiance(const std::vector<std::vector<std::vector<glm::vec3>>>& irradiance);

  /// Per frame (its eye, normal n and tangents t, b) and group: rgb = irradiance reflected onto the
  /// eye by the surfaces it sees, a = the share of its hemisphere that sees nothing (the sky).
  /// result[frame * groups + group]. Batches of many hemicubes per submission.
  std::vector<glm::vec4> gather(const std::vector<rad::Frame>& frames);

  /// Seconds spent in submissions so far (host wall clock around them).
  double seconds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace radatlas::lightmap
