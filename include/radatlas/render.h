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
  /// The view (default: Camera{}, eye at the origin looking down -z: set it, or take
  /// defaultCamera(scene)). Must not be degenerate (eye != target, up not along the view, fov in
  /// (0, 180) degrees).
  Camera camera;
  uint32_t width = 512, height = 512;   // image size in pixels, 1..16384 each
  float exposure = 1.0f;                // pixel = srgb(clamp(exposure * radiance)); finite, >= 0
  /// Light group -> weight (finite; may be negative or above 1). Groups not listed weigh 1; a
  /// name that is not a group of the input is an Error.
  std::vector<std::pair<std::string, float>> weights;
  /// Lightmap: sample the lightmaps through the lightmap UVs (default). Vertex: interpolate
  /// RenderInput::vertexColors instead (the same solution per vertex, for comparison).
  enum class Mode { Lightmap, Vertex } mode = Mode::Lightmap;
};

/// What the renderer draws: a scene with lightmap UVs and the lightmaps (or corner colours for
/// Mode::Vertex), as loadBake or renderInputFromBake (bake.h) make it.
struct RenderInput {
  Scene scene;
  std::vector<std::vector<glm::vec2>> lightmapUVs;          // per object, 3 per triangle
  /// One per (light group, atlas page), any order (Lightmap::group and ::page say which); every
  /// group on every page 0..max page. Groups in order of first appearance (vertexColors' order).
  std::vector<Lightmap> lightmaps;
  /// Atlas page of every triangle, [object][t], which selects that page's lightmaps; empty (or an
  /// object's list empty): page 0.
  std::vector<std::vector<uint32_t>> lightmapPages;
  std::vector<std::vector<std::vector<glm::vec3>>> vertexColors;  // [group][object][3*t+k], Mode::Vertex
};

/// The camera used when none is given: scene.camera when present (the published Cornell camera
/// for the built-in scene), else a view of the bounding box from +z (looking down -z, 40 degree
/// vertical field of view) at the distance that frames its bounding sphere. Cost: O(vertices).
Camera defaultCamera(const Scene& scene);

/// Renders base colour * sum_g(weight_g * lightmap_g) + emission, tone-mapped by exposure and
/// sRGB-encoded, into width*height RGBA8 (row-major, top row first). Base colour = material
/// albedo * TEXCOORD_0 texture (sRGB-decoded); lightmaps are sampled bilinearly with their mips
/// (trilinear); Mode::Vertex interpolates vertexColors instead. Pixel = srgb(clamp(exposure *
/// radiance)); no other tone mapping. Background is black, alpha 255 where geometry is drawn and
/// 0 elsewhere. Deterministic for given input, options and device. Preconditions: lightmapUVs has
/// 3 per triangle of every object; the lightmaps share one size and mip count. Throws Error
/// (Input) for missing lightmaps/colours/UVs, a (group, page) missing or given twice, a
/// triangle's page without lightmaps, lightmapPages of a wrong size, RenderOptions::width/height of 0 or above 16384, a
/// bad exposure, weights naming no group or not finite, a degenerate camera; System for Vulkan
/// failures. Cost: one GPU submission (upload of the lightmaps and the mesh, one draw per
/// (material, page)),
/// plus decoding the material textures.
std::vector<uint8_t> renderPreview(gpu::Context& gpu, const RenderInput& input, const RenderOptions& options);

/// Writes RGBA8 pixels (width*height*4 bytes, top row first) to PNG (temporary + rename). Throws
/// Error: a pixel count that does not match (Input), encoding or I/O (System). Cost: O(pixels).
void writePng(const std::string& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba);

}  // namespace radatlas
