// GPU counter raster: triangles -> R32_UINT counter image (graphics pass, imageAtomicAdd in the
// fragment shader, dynamic rendering without attachments), and the per-tile reduction (compute).
//
// Exactness: the vertex shaders snap corners to the sub-pixel grid themselves and map them to
// clip space as (p - centre) / S, S a power of two, with the viewport [centre - S, centre + S].
// For snapped corners within that range every float operation is exact (few significant bits,
// power-of-two scales), so the rasteriser's own snapping is the identity and its fill rule sees
// exactly the integer coordinates countTrianglesCpu uses.
#include "gpu/raster_count.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace radatlas::gpu {

namespace {

struct RasterPush {
  float centreX, centreY, invHalf, scale, invScale;
  int32_t bits, width, height;
};
static_assert(sizeof(RasterPush) == 32);

constexpr uint32_t kBlock = 64;  // tile_stats: texels per block side
/// The CPU-device path of countTiles: triangles per submission, and bytes per read-back band.
constexpr uint64_t kPassTriangles = uint64_t(1) << 16;
constexpr uint64_t kBandBytes = uint64_t(8) << 20;

bool usable(const glm::vec2* c) {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(c[k].x) || !std::isfinite(c[k].y) || std::fabs(c[k].x) > kMaxRasterCoordinate ||
        std::fabs(c[k].y) > kMaxRasterCoordinate)
      return false;
  return true;
}

}  // namespace

struct CounterRaster::Impl {
  Context& ctx;
  std::optional<GraphicsPipeline> centre, conservative, blend;
  std::optional<Image> counter32f;  // the blended counter
  std::optional<ComputePipeline> stats;
  std::optional<Image> counter;
  uint32_t bits = 8;
  bool hostReduce = false;  // a CPU device: counts are read back and reduced on the host
  bool blendOk = false;     // R32_SFLOAT attachments blend: the host path counts by blending
  float halfRange = 0;      // S
  uint32_t maxSize = 0;
  uint64_t chunkTriangles = 0;

  explicit Impl(Context& c) : ctx(c) {
    const VkPhysicalDeviceLimits& l = c.properties().limits;
    bits = std::min(l.subPixelPrecisionBits, 16u);
    const uint32_t vp = std::min(l.maxViewportDimensions[0], l.maxViewportDimensions[1]);
    uint32_t s = 1;
    while (s * 4 <= vp) s *= 2;  // largest power of two with 2S <= vp
    halfRange = float(s);
    maxSize = std::min({2 * s, l.maxFramebufferWidth, l.maxFramebufferHeight, l.maxImageDimension2D});
    // Each chunk is one storage-buffer binding: stay within maxStorageBufferRange (128 MiB on
    // lavapipe) and keep single allocations moderate.
    const uint64_t bytes = std::min<uint64_t>(l.maxStorageBufferRange, 64ull << 20);
    chunkTriangles = bytes / (3 * sizeof(glm::vec2));
    hostReduce = c.info().type == "cpu";
    VkFormatProperties fp{};
    vkGetPhysicalDeviceFormatProperties(c.physicalDevice(), VK_FORMAT_R32_SFLOAT, &fp);
    blendOk = (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT) != 0;
  }

  GraphicsPipeline& pipeline(Coverage cov) {
    std::optional<GraphicsPipeline>& p = cov == Coverage::Centre ? centre : conservative;
    if (!p) {
      if (cov == Coverage::Conservative && !ctx.hasInt64())
        throw Error("CounterRaster: conservative coverage needs shaderInt64, which " + ctx.info().name + " lacks",
                    Error::System);
      GraphicsDesc d;
      d.vertex = cov == Coverage::Centre ? "raster_count.vert" : "raster_conservative.vert";
      d.fragment = cov == Coverage::Centre ? "raster_count.frag" : "raster_conservative.frag";
      d.bindings = {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE};
      d.bindingStages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
      d.depthTest = d.depthWrite = false;
      d.pushBytes = sizeof(RasterPush);
      p.emplace(ctx, d);
    }
    return *p;
  }

  void checkSize(uint32_t w, uint32_t h) const {
    if (w == 0 || h == 0 || w > maxSize || h > maxSize)
      throw Error("CounterRaster: image " + std::to_string(w) + "x" + std::to_string(h) + " outside 1.." +
                  std::to_string(maxSize) + " on " + ctx.info().name, Error::System);
  }

  // Uploads the triangles (unusable ones replaced by a point outside the image, which neither
  // mode counts), chunked.
  std::vector<Buffer> upload(std::span<const glm::vec2> corners) {
    if (corners.size() % 3 != 0)
      throw Error("CounterRaster: " + std::to_string(corners.size()) + " corners is not a multiple of 3");
    const uint64_t n = corners.size() / 3;
    std::vector<Buffer> chunks;
    for (uint64_t first = 0; first < n; first += chunkTriangles) {
      const uint64_t count = std::min(chunkTriangles, n - first);
      Buffer b(ctx, count * 3 * sizeof(glm::vec2), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
      glm::vec2* dst = b.as<glm::vec2>();
      const glm::vec2* src = corners.data() + first * 3;
      std::memcpy(dst, src, count * 3 * sizeof(glm::vec2));
      for (uint64_t t = 0; t < count; ++t)
        if (!usable(src + 3 * t)) dst[3 * t] = dst[3 * t + 1] = dst[3 * t + 2] = glm::vec2(-1.0f);
      chunks.push_back(std::move(b));
    }
    return chunks;
  }

  Image& image(uint32_t w, uint32_t h) {
    if (!counter || counter->width() != w || counter->height() != h) {
      counter.reset();
      counter.emplace(ctx, w, h, VK_FORMAT_R32_UINT,
                      VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
    }
    return *counter;
  }

  // Inside rendering of a w x h target: every chunk drawn with `pipe` (the corner buffer at
  // binding 0, then `extra`), the exact viewport of the file comment, verticesPerTriangle each.
  void drawChunks(VkCommandBuffer cmd, GraphicsPipeline& pipe, const std::vector<Buffer>& chunks, uint32_t w,
                  uint32_t h, const Binding* extra, uint32_t verticesPerTriangle) {
    const RasterPush push{float(w / 2), float(h / 2), 1.0f / halfRange, float(1u << bits),
                          1.0f / float(1u << bits), int32_t(bits), int32_t(w), int32_t(h)};
    const float S = halfRange;
    const VkViewport vp{push.centreX - S, push.centreY - S, 2 * S, 2 * S, 0.0f, 1.0f};
    const VkRect2D scissor{{0, 0}, {w, h}};
    for (const Buffer& chunk : chunks) {
      if (extra) pipe.bind(cmd, {Binding::storage(chunk), *extra}, w, h);
      else pipe.bind(cmd, {Binding::storage(chunk)}, w, h);
      vkCmdSetViewport(cmd, 0, 1, &vp);
      vkCmdSetScissor(cmd, 0, 1, &scissor);
      pipe.pushConstants(cmd, &push, sizeof push);
      const uint64_t triangles = chunk.size() / (3 * sizeof(glm::vec2));
      vkCmdDraw(cmd, uint32_t(triangles * verticesPerTriangle), 1, 0, 0);
    }
  }

  // Records: clear, raster every chunk, barrier. The image ends in GENERAL.
  void record(VkCommandBuffer cmd, const std::vector<Buffer>& chunks, Image& img, Coverage cov) {
    GraphicsPipeline& pipe = pipeline(cov);
    const uint32_t w = img.width(), h = img.height();
    imageBarrier(cmd, img.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    VkClearColorValue zero{};
    VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdClearColorImage(cmd, img.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &zero, 1, &range);
    imageBarrier(cmd, img.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL);
    if (chunks.empty()) return;
    RenderTarget rt;
    rt.width = w;
    rt.height = h;
    beginRendering(ctx, cmd, rt);
    const Binding counterBinding = Binding::storageImage(img.view());
    drawChunks(cmd, pipe, chunks, w, h, &counterBinding, cov == Coverage::Centre ? 3 : 6);
    endRendering(ctx, cmd);
    memoryBarrier(cmd);
  }

  // Whether `coverage` counts by blending (the CPU-device path for centre coverage).
  bool blended(Coverage coverage) const { return hostReduce && blendOk && coverage == Coverage::Centre; }

  GraphicsPipeline& blendPipeline() {
    if (!blend) {
      GraphicsDesc d;
      d.vertex = "raster_blend.vert";
      d.fragment = "raster_blend.frag";
      d.colorFormats = {VK_FORMAT_R32_SFLOAT};
      d.blendAdd = {true};
      d.bindings = {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER};
      d.bindingStages = VK_SHADER_STAGE_VERTEX_BIT;
      d.depthTest = d.depthWrite = false;
      d.pushBytes = sizeof(RasterPush);
      blend.emplace(ctx, d);
    }
    return *blend;
  }

  // The R32_SFLOAT attachment the blended counts go to, kept while the page size stays.
  Image& blendTarget(uint32_t width, uint32_t height) {
    if (!counter32f || counter32f->width() != width || counter32f->height() != height) {
      counter32f.reset();
      counter32f.emplace(ctx, width, height, VK_FORMAT_R32_SFLOAT,
                         VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
    }
    return *counter32f;
  }

  // Centre coverage by additive blending into an R32_SFLOAT attachment (cleared on load), copied
  // into a host-visible buffer: whole-number floats, row-major, mapped (as<float>()).
  Buffer countBlended(std::span<const glm::vec2> corners, uint32_t width, uint32_t height) {
    checkSize(width, height);
    std::vector<Buffer> chunks = upload(corners);
    GraphicsPipeline& pipe = blendPipeline();
    Image& img = blendTarget(width, height);
    Buffer readback(ctx, uint64_t(width) * height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    ctx.submit([&](VkCommandBuffer cmd) {
      imageBarrier(cmd, img.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
      RenderTarget rt;
      rt.colors = {img.view()};
      rt.clearColors = {VkClearValue{}};
      rt.width = width;
      rt.height = height;
      beginRendering(ctx, cmd, rt);
      drawChunks(cmd, pipe, chunks, width, height, nullptr, 3);
      endRendering(ctx, cmd);
      imageBarrier(cmd, img.handle(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
      VkBufferImageCopy c{};
      c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      c.imageExtent = {width, height, 1};
      vkCmdCopyImageToBuffer(cmd, img.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.handle(), 1, &c);
    });
    return readback;
  }

  // countTiles for blended centre coverage with bounded memory: the triangles are drawn in passes
  // of at most kPassTriangles, one submission each (the first clears, later ones load and add:
  // whole-number float sums, so the counts are those of one pass), so the driver's binned
  // triangles (llvmpipe keeps about 140 bytes per triangle until the submission ends) and the
  // upload buffer stay small; the counts are then read back in bands of at most kBandBytes, each
  // reduced into the tile stats before the next. Same results as countBlended + tileStatsCpu.
  std::vector<TileStats> countTilesBlended(std::span<const glm::vec2> corners, uint32_t width, uint32_t height,
                                           std::span<const Tile> tiles) {
    checkSize(width, height);
    if (corners.size() % 3 != 0)
      throw Error("CounterRaster: " + std::to_string(corners.size()) + " corners is not a multiple of 3");
    GraphicsPipeline& pipe = blendPipeline();
    Image& img = blendTarget(width, height);
    const uint64_t n = corners.size() / 3;
    for (uint64_t first = 0, pass = 0; first < n || pass == 0; first += kPassTriangles, ++pass) {
      const uint64_t count = std::min<uint64_t>(kPassTriangles, n - std::min(n, first));
      const std::vector<Buffer> chunks = upload(corners.subspan(size_t(first * 3), size_t(count * 3)));
      ctx.submit([&](VkCommandBuffer cmd) {
        RenderTarget rt;
        if (pass == 0) {
          imageBarrier(cmd, img.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
          rt.clearColors = {VkClearValue{}};
        } else {
          imageBarrier(cmd, img.handle(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                       VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
        }
        rt.colors = {img.view()};
        rt.width = width;
        rt.height = height;
        beginRendering(ctx, cmd, rt);
        drawChunks(cmd, pipe, chunks, width, height, nullptr, 3);
        endRendering(ctx, cmd);
      });
    }
    const uint32_t bandRows = uint32_t(std::clamp<uint64_t>(kBandBytes / (uint64_t(width) * 4), 1, height));
    Buffer readback(ctx, uint64_t(width) * bandRows * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    std::vector<TileStats> out(tiles.size());
    for (uint32_t y0 = 0; y0 < height; y0 += bandRows) {
      const uint32_t rows = std::min(bandRows, height - y0);
      ctx.submit([&](VkCommandBuffer cmd) {
        if (y0 == 0)
          imageBarrier(cmd, img.handle(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
        VkBufferImageCopy c{};
        c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        c.imageOffset = {0, int32_t(y0), 0};
        c.imageExtent = {width, rows, 1};
        vkCmdCopyImageToBuffer(cmd, img.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.handle(), 1, &c);
      });
      const float* band = readback.as<float>();
      const uint64_t y1 = uint64_t(y0) + rows;
      for (size_t t = 0; t < tiles.size(); ++t) {
        const Tile& tile = tiles[t];
        const uint32_t x1 = uint32_t(std::min<uint64_t>(uint64_t(tile.x) + tile.width, width));
        const uint32_t ty0 = std::max(tile.y, y0);
        const uint32_t ty1 = uint32_t(std::min<uint64_t>(uint64_t(tile.y) + tile.height, y1));
        for (uint32_t y = ty0; y < ty1; ++y)
          for (uint32_t x = tile.x; x < x1; ++x) {
            const float c = band[size_t(y - y0) * width + x];
            out[t].used += c >= 1.0f;
            out[t].overlap += c >= 2.0f;
          }
      }
    }
    return out;
  }

  // The raster of count(), read back into a host-visible buffer (mapped: its as<uint32_t>()).
  Buffer countToBuffer(std::span<const glm::vec2> corners, uint32_t width, uint32_t height, Coverage coverage) {
    checkSize(width, height);
    std::vector<Buffer> chunks = upload(corners);
    Image& img = image(width, height);
    Buffer readback(ctx, uint64_t(width) * height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    ctx.submit([&](VkCommandBuffer cmd) {
      record(cmd, chunks, img, coverage);
      VkBufferImageCopy c{};
      c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      c.imageExtent = {width, height, 1};
      imageBarrier(cmd, img.handle(), VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
      vkCmdCopyImageToBuffer(cmd, img.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.handle(), 1, &c);
    });
    return readback;
  }
};

CounterRaster::CounterRaster(Context& ctx) : impl_(new Impl(ctx)) {}

CounterRaster::~CounterRaster() { delete impl_; }

void CounterRaster::prepare(Coverage coverage) {
  if (impl_->blended(coverage)) {
    impl_->blendPipeline();
    return;
  }
  impl_->pipeline(coverage);
  if (!impl_->stats && !impl_->hostReduce)
    impl_->stats.emplace(impl_->ctx, "tile_stats.comp",
                         std::vector<VkDescriptorType>{VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                                       VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                         4);
}

void CounterRaster::warmUp(Coverage coverage) {
  prepare(coverage);
  // A CPU driver (llvmpipe) compiles its rasteriser and fragment code at the first draw, not at
  // pipeline creation: one tiny submission does it here.
  const glm::vec2 tri[3] = {{0.25f, 0.25f}, {1.75f, 0.25f}, {0.25f, 1.75f}};
  const Tile tile{0, 0, 2, 2};
  countTiles(std::span<const glm::vec2>(tri, 3), 2, 2, coverage, std::span<const Tile>(&tile, 1));
}

uint32_t CounterRaster::subPixelBits() const { return impl_->bits; }

void CounterRaster::setHostReduction(bool host) { impl_->hostReduce = host; }

void CounterRaster::setChunkTriangles(uint64_t triangles) {
  const VkPhysicalDeviceLimits& l = impl_->ctx.properties().limits;
  const uint64_t most = std::min<uint64_t>(l.maxStorageBufferRange, 64ull << 20) / (3 * sizeof(glm::vec2));
  impl_->chunkTriangles = std::clamp<uint64_t>(triangles, 1, most);
}

std::vector<uint32_t> CounterRaster::count(std::span<const glm::vec2> corners, uint32_t width, uint32_t height,
                                           Coverage coverage) {
  if (impl_->blended(coverage)) {
    const Buffer b = impl_->countBlended(corners, width, height);
    const float* f = b.as<float>();
    std::vector<uint32_t> out(size_t(width) * height);
    for (size_t i = 0; i < out.size(); ++i) out[i] = uint32_t(f[i] + 0.5f);
    return out;
  }
  return impl_->countToBuffer(corners, width, height, coverage).read<uint32_t>(size_t(width) * height);
}

std::vector<TileStats> CounterRaster::countTiles(std::span<const glm::vec2> corners, uint32_t width, uint32_t height,
                                                 Coverage coverage, std::span<const Tile> tiles) {
  impl_->checkSize(width, height);
  if (impl_->hostReduce) {
    // A CPU device's memory is the host's: reading the counts back is a copy, and a loop over
    // them beats the compute pass (whose image loads go through the driver's generic texel
    // path), by about 40% of the whole call on lavapipe.
    if (impl_->blended(coverage)) return impl_->countTilesBlended(corners, width, height, tiles);
    const Buffer counts = impl_->countToBuffer(corners, width, height, coverage);
    return tileStatsCpu(std::span<const uint32_t>(counts.as<uint32_t>(), size_t(width) * height), width, height, tiles);
  }
  std::vector<Buffer> chunks = impl_->upload(corners);
  Image& img = impl_->image(width, height);
  // The work list: every tile (clipped to the image) cut into blocks of at most 64x64 texels.
  std::vector<uint32_t> blocks;
  for (uint32_t t = 0; t < tiles.size(); ++t) {
    const Tile& tile = tiles[t];
    const uint32_t x1 = uint32_t(std::min<uint64_t>(uint64_t(tile.x) + tile.width, width));
    const uint32_t y1 = uint32_t(std::min<uint64_t>(uint64_t(tile.y) + tile.height, height));
    for (uint32_t y = tile.y; y < y1; y += kBlock)
      for (uint32_t x = tile.x; x < x1; x += kBlock) {
        const uint32_t bw = std::min(kBlock, x1 - x), bh = std::min(kBlock, y1 - y);
        blocks.insert(blocks.end(), {t, x, y, bw | (bh << 16)});
      }
  }
  const uint32_t nblocks = uint32_t(blocks.size() / 4);
  Buffer blockBuf(impl_->ctx, blocks.size() * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  blockBuf.write(blocks.data(), blocks.size() * 4);
  Buffer stats(impl_->ctx, tiles.size() * sizeof(TileStats), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  stats.zero();
  prepare(coverage);
  const uint32_t maxGroups = impl_->ctx.properties().limits.maxComputeWorkGroupCount[0];
  impl_->ctx.submit([&](VkCommandBuffer cmd) {
    impl_->record(cmd, chunks, img, coverage);
    for (uint32_t base = 0; base < nblocks; base += maxGroups)
      impl_->stats->dispatch(cmd, {Binding::storageImage(img.view()), Binding::storage(blockBuf), Binding::storage(stats)},
                             &base, std::min(maxGroups, nblocks - base));
  });
  static_assert(sizeof(TileStats) == 8);
  return stats.read<TileStats>(tiles.size());
}

}  // namespace radatlas::gpu
