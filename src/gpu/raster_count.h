// Rasterising 2D triangles into an R32_UINT counter image with atomics (graphics pass), and the
// compute pass that reduces a counter image per tile. The atlas validator uses both to measure
// many charts in one submission; tests compare them with countTrianglesCpu, which applies the
// same fill rule exactly.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "gpu/context.h"

namespace radatlas::gpu {

// Both modes first snap every corner to the sub-pixel grid: X = roundEven(x * 2^bits) / 2^bits
// (bits = the device's subPixelPrecisionBits, 8 on lavapipe and most GPUs), and all decisions
// are exact integer arithmetic on the snapped corners, so GPU and CPU agree texel for texel.
// Triangles with a corner that is not finite or has |coordinate| > kMaxRasterCoordinate are
// ignored by both. Centre mode is the hardware rasteriser: it is exact as long as the triangle
// lies within the viewport's clip range (the image plus at least (maxViewportDimensions - size)/2
// texels around it: 8192 - size/2 on lavapipe); further out the GPU clips in floating point.
enum class Coverage {
  /// A texel counts when its centre is inside the triangle, with the Vulkan top-left rule in
  /// framebuffer coordinates (y down): centres on a top or left edge count, others on an edge
  /// do not, so triangles sharing an edge count each texel once. Zero-area triangles count nothing.
  Centre,
  /// A texel counts when the closed (snapped) triangle meets the open texel square: for a
  /// triangle of positive area this is positive-area overlap; a zero-area triangle (a segment or
  /// a point) counts the open squares it passes through. Touching a texel's edge or corner only
  /// does not count.
  Conservative,
};

/// Corners beyond this many texels from the origin make a triangle ignored (keeps the exact
/// integer arithmetic within 64 bits).
constexpr float kMaxRasterCoordinate = 1048576.0f;

/// A rectangle of the counter image, in texels.
struct Tile { uint32_t x = 0, y = 0, width = 0, height = 0; };

/// Per tile: texels with count >= 1 ("used") and texels with count >= 2 ("overlap").
struct TileStats { uint32_t used = 0, overlap = 0; };

/// GPU counter raster. Pipelines are built on first use of each mode; the counter image is kept
/// between calls of the same size. Not thread-safe (one CounterRaster per thread).
/// Size limits: width, height >= 1 and <= min(maxViewportDimensions, maxFramebufferWidth/Height,
/// maxImageDimension2D) (16384 on lavapipe); Error otherwise. Conservative mode needs shaderInt64.
class CounterRaster {
 public:
  explicit CounterRaster(Context& ctx);
  ~CounterRaster();
  CounterRaster(const CounterRaster&) = delete;
  CounterRaster& operator=(const CounterRaster&) = delete;
  /// Sub-pixel bits used for snapping (the device's subPixelPrecisionBits, at most 16): pass it to
  /// countTrianglesCpu to get the same results.
  uint32_t subPixelBits() const;
  /// Triangles per storage-buffer chunk (default: as many as fit in min(maxStorageBufferRange,
  /// 64 MiB)). Smaller values only exist so tests can exercise chunking cheaply.
  void setChunkTriangles(uint64_t triangles);
  /// The CPU-device path (centre coverage counted by additive blending into an R32_SFLOAT
  /// attachment, read back; countTiles reduces on the host) or the GPU path (imageAtomicAdd into
  /// the counter image; countTiles reduces in its compute pass). The default is the first on a CPU
  /// device (lavapipe: blending needs no atomics, the read-back is a copy) and the second
  /// elsewhere; both give the same results, so this exists for tests (and for measuring either).
  /// Conservative coverage always counts with atomics (read back and reduced on the host on the
  /// CPU-device path).
  void setHostReduction(bool host);
  /// Creates the pipelines countTiles needs for `coverage` now rather than at its first call (on a
  /// CPU device that is a shader compile of some milliseconds): lets a caller do it on another
  /// thread while it has CPU work of its own. Not thread-safe with the other calls.
  void prepare(Coverage coverage);
  /// prepare(), then one tiny countTiles: a CPU driver compiles its raster code at the first draw.
  void warmUp(Coverage coverage);

  /// Rasterises triangles (3 corners each, in texel units of a width x height image; texel (i,j)
  /// is the square [i,i+1]x[j,j+1]) into a zeroed counter image, adding 1 per covered texel per
  /// triangle. Returns the counts, row-major (j*width + i). One submission, whatever the count.
  std::vector<uint32_t> count(std::span<const glm::vec2> corners, uint32_t width, uint32_t height,
                              Coverage coverage);

  /// Same raster, then the compute pass reduces the image per tile, all in one submission; the
  /// image is not read back. On a CPU device (lavapipe) the counts are read back and reduced on
  /// the host instead (a copy there, and cheaper than the driver's image loads); the result is the
  /// same. There, centre coverage is drawn in submissions of at most 65536 triangles and read back
  /// in bands of at most 8 MiB, so that the driver's binned triangles and the read-back buffer
  /// stay small whatever the triangle count and image size. Used by atlas validation (each chart
  /// drawn in its own tile).
  std::vector<TileStats> countTiles(std::span<const glm::vec2> corners, uint32_t width, uint32_t height,
                                    Coverage coverage, std::span<const Tile> tiles);

 private:
  struct Impl;
  Impl* impl_;
};

/// Exact CPU reference for CounterRaster::count with the same rules (including sub-pixel snapping).
/// Fast enough as a fallback: each triangle is walked row by row over exact spans, so the cost
/// is O(rows of its bounding box + texels covered), single-threaded. corners.size() must be a
/// multiple of 3 (else Error). subPixelBits in [0, 16].
std::vector<uint32_t> countTrianglesCpu(std::span<const glm::vec2> corners, uint32_t width, uint32_t height,
                                        Coverage coverage, uint32_t subPixelBits = 8);

/// countTrianglesCpu adding into `counts` (width x height, row-major) instead of a new zeroed
/// image: several calls on one image give the counts of one call on all their triangles.
void addTrianglesCpu(std::span<const glm::vec2> corners, uint32_t width, uint32_t height, Coverage coverage,
                     std::span<uint32_t> counts, uint32_t subPixelBits = 8);

/// addTrianglesCpu restricted to `window` of a larger image: corners are in that image's texel
/// units and snapped there, so the counts are exactly those of the window's texels in the whole
/// image's raster; `counts` holds window.width x window.height entries (row-major). Cost:
/// O(rows of each triangle's box within the window + texels covered).
void addTrianglesCpuWindow(std::span<const glm::vec2> corners, const Tile& window, Coverage coverage,
                           std::span<uint32_t> counts, uint32_t subPixelBits = 8);

/// Per-tile stats of a counter image (row-major, width x height) as countTiles computes them;
/// tiles are clipped to the image.
std::vector<TileStats> tileStatsCpu(std::span<const uint32_t> counts, uint32_t width, uint32_t height,
                                    std::span<const Tile> tiles);
/// Same for whole-number float counts (the blended counter of a CPU device).
std::vector<TileStats> tileStatsCpu(std::span<const float> counts, uint32_t width, uint32_t height,
                                    std::span<const Tile> tiles);

}  // namespace radatlas::gpu
