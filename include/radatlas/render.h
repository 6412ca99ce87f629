// radatlas: the Vulkan preview renderer (offscreen, to PNG).
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/common.h"
#include "radatlas/gpu.h"
#include "radatlas/lightmap.h"
#include "radatlas/scene.h"

namespace radatlas {

struct RenderOptions {
  Camera camera;
  uint32_t width = 512, height = 512;
  float exposure = 1.0f;
  std::vector<std::pair<std::string, float>> weights;   // light group -> weight (missing: 1)
  enum class Mode { Lightmap, Vertex } mode = Mode::Lightmap;
};

/// What the renderer draws: a scene with lightmap UVs and the lightmaps (or corner colours for
/// Mode::Vertex), as loaded from a bake directory.
struct RenderInput {
  Scene scene;
  std::vector<std::vector<glm::vec2>> lightmapUVs;          // per object, 3 per triangle
  std::vector<Lightmap> lightmaps;                          // per group (page 0)
  std::vector<std::vector<std::vector<glm::vec3>>> vertexColors;  // [group][object][3*t+k], Mode::Vertex
};

/// The camera used when none is given: scene.camera when present (the published Cornell camera
/// for the built-in scene), else a view of the bounding box from +z (looking down -z, 40 degree
/// vertical field of view) at the distance that frames its bounding sphere.
Camera defaultCamera(const Scene& scene);

/// Renders base colour * sum_g(weight_g * lightmap_g) + emission, tone-mapped by exposure and
/// sRGB-encoded, into width*height RGBA8 (row-major, top row first). Base colour = material
/// albedo * TEXCOORD_0 texture (sRGB-decoded); lightmaps are sampled bilinearly with their mips
/// (trilinear); Mode::Vertex interpolates vertexColors instead. Pixel = srgb(clamp(exposure *
/// radiance)); no other tone mapping. Background is black, alpha 255 where geometry is drawn and
/// 0 elsewhere. One submission. Throws Error for missing lightmaps/colours, sizes of 0 or above
/// 16384, or weights naming no group.
std::vector<uint8_t> renderPreview(gpu::Context& gpu, const RenderInput& input, const RenderOptions& options);

/// Writes RGBA8 pixels to PNG (temporary + rename). Throws Error.
void writePng(const std::string& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba);

}  // namespace radatlas
