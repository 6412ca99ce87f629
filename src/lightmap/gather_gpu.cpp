// The final gather's GPU back end (gather_gpu.h). One submission per batch of hemicubes: for each
// pass of up to 4 light groups, every hemicube's 5 faces are drawn (each face one draw of all
// prepared triangles into its viewport of the batch image), then one reduction dispatch per group
// sums every tile by the delta form factors.
#include "lightmap/gather_gpu.h"

#include <algorithm>
#include <chrono>

namespace radatlas::lightmap {

namespace {

// C++ twins of shaders/gather_hemicube.glsl's block and struct (std430 / push-constant layout).
struct GatherRasterPush {
  rad::HemicubeFaceView view;   // the face's projection (hemicube_project.glsl)
  glm::uvec4 groups;  // first group of this pass, groups in the scene, 0, 0
};
static_assert(sizeof(GatherRasterPush) == 96, "matches the GLSL push block");
struct GatherTriangle {
  glm::vec4 normal, albedo;
  glm::uvec4 page;
};
static_assert(sizeof(GatherTriangle) == 48, "matches the GLSL std430 struct");
// shaders/gather_reduce.comp's push block.
struct ReducePush {
  uint32_t R, tilesX, hemicubes, stride, slot;
};

// Groups one render pass writes: the attachments of gather_hemicube4.frag (4: the least
// maxColorAttachments any Vulkan device has), or 1 for a single group so that lavapipe does not
// fill 3 attachments nobody reads.
constexpr uint32_t kSlotsWide = 4;
// Hemicubes per submission: enough to amortise a submission (256 at R = 32), few enough that a
// batch image holds at most 2^22 pixels (64 MiB per RGBA32F attachment) at larger resolutions.
constexpr uint32_t kMaxBatch = 256;
constexpr uint64_t kMaxBatchPixels = uint64_t(1) << 22;

}  // namespace

struct GpuGather::Impl {
  gpu::Context& ctx;
  size_t n = 0, G = 0;
  uint32_t slots = 1, batch = 1, tilesX = 1, tilesY = 1, layers = 1, maxW = 1, maxH = 1;
  std::vector<glm::uvec2> pageSize;
  rad::HemicubeLayout L;
  float nearPlane, farPlane;
  gpu::Buffer pos, tri, uv, weight, result;
  gpu::Image radiance, depth;
  std::vector<gpu::Image> strip;   // one per slot
  gpu::Sampler nearest;
  gpu::GraphicsPipeline raster;
  gpu::ComputePipeline reduce;
  double seconds = 0;

  static uint32_t checkedResolution(uint32_t r) {
    if (r < 8 || r > 1024 || r % 2)
      throw Error("GatherOptions::hemicubeResolution must be even in 8..1024 (got " + std::to_string(r) + ")");
    return r;
  }

  Impl(gpu::Context& c, const rad::ElementSet& set, const Atlas& atlas, const std::vector<glm::vec3>& albedo,
       const std::vector<glm::uvec2>& sizes, size_t groups, uint32_t res,
       float nearP, float farP)
      : ctx(c), n(set.size()), G(groups), pageSize(sizes), L(checkedResolution(res)), nearPlane(nearP),
        farPlane(farP), nearest(c, false, false) {
    const VkPhysicalDeviceLimits& lim = ctx.properties().limits;
    slots = G > 1 ? kSlotsWide : 1;
    for (const glm::uvec2& s : pageSize) maxW = std::max(maxW, s.x), maxH = std::max(maxH, s.y);
    // A 2D-array view needs 2 layers at least (one layer would get a plain 2D view).
    layers = uint32_t(std::max<size_t>(2, pageSize.size() * G));
    if (layers > lim.maxImageArrayLayers || maxW > lim.maxImageDimension2D || maxH > lim.maxImageDimension2D)
      throw Error("lightmap: the GPU final gather's radiance atlas (" + std::to_string(maxW) + " x " +
                      std::to_string(maxH) + " x " + std::to_string(layers) +
                      " layers) exceeds this device's image limits; use --gather-backend cpu",
                  Error::System);
    if (3 * n * sizeof(glm::vec4) > lim.maxStorageBufferRange)
      throw Error("lightmap: too many triangles for the GPU final gather's vertex buffer; use --gather-backend cpu",
                  Error::System);
    const uint32_t maxDim = std::min<uint32_t>(lim.maxImageDimension2D, 8192);
    const uint32_t want = uint32_t(std::clamp<uint64_t>(kMaxBatchPixels / L.pixels(), 1, kMaxBatch));
    tilesX = std::max<uint32_t>(1, std::min<uint32_t>(want, maxDim / L.width));
    tilesY = std::max<uint32_t>(1, std::min<uint32_t>((want + tilesX - 1) / tilesX, maxDim / L.height));
    batch = std::min(want, tilesX * tilesY);
    tilesY = (batch + tilesX - 1) / tilesX;

    const VkBufferUsageFlags su = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    pos = gpu::Buffer(ctx, std::max<size_t>(1, 3 * n) * sizeof(glm::vec4), su);
    tri = gpu::Buffer(ctx, std::max<size_t>(1, n) * sizeof(GatherTriangle), su);
    uv = gpu::Buffer(ctx, std::max<size_t>(1, 3 * n) * sizeof(glm::vec2), su);
    auto* pp = pos.as<glm::vec4>();
    auto* tp = tri.as<GatherTriangle>();
    auto* up = uv.as<glm::vec2>();
    for (size_t t = 0; t < n; ++t) {
      const uint32_t page = t < atlas.trianglePage.size() ? atlas.trianglePage[t] : 0;
      const glm::uvec2 s = page < pageSize.size() ? pageSize[page] : glm::uvec2(1);
      for (int k = 0; k < 3; ++k) {
        // See-through triangles as points: no hemicube pixel sees them (rad::RayScene leaves
        // them out the same way).
        pp[3 * t + k] = glm::vec4(set.corners[t][set.seeThrough(t) ? 0 : k], 1.0f);
        up[3 * t + k] = atlas.cornerUV[3 * t + k] * glm::vec2(s);
      }
      tp[t] = {glm::vec4(set.normal[t], 0.0f), glm::vec4(albedo[t], 0.0f), glm::uvec4(page, s.x, s.y, 0)};
    }
    weight = gpu::Buffer(ctx, L.pixels() * sizeof(float), su);
    auto* wp = weight.as<float>();
    for (size_t i = 0; i < L.pixels(); ++i) wp[i] = float(double(L.dff[i]) / rad::HemicubeLayout::kFixedOne);
    result = gpu::Buffer(ctx, size_t(batch) * std::max<size_t>(G, 1) * sizeof(glm::vec4), su);

    radiance = gpu::Image(ctx, maxW, maxH, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT, layers);
    const uint32_t W = tilesX * L.width, H = tilesY * L.height;
    for (uint32_t s = 0; s < slots; ++s)
      strip.emplace_back(ctx, W, H, VK_FORMAT_R32G32B32A32_SFLOAT,
                         VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_STORAGE_BIT);
    depth = gpu::Image(ctx, W, H, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);

    gpu::GraphicsDesc d;
    d.vertex = "gather_hemicube.vert";
    d.fragment = slots == 1 ? "gather_hemicube1.frag" : "gather_hemicube4.frag";
    d.colorFormats.assign(slots, VK_FORMAT_R32G32B32A32_SFLOAT);
    d.blendAdd.assign(slots, false);
    d.depthFormat = VK_FORMAT_D32_SFLOAT;
    d.depthTest = d.depthWrite = true;
    d.depthCompare = VK_COMPARE_OP_GREATER;   // reversed depth (hemicube_project.glsl)
    d.bindings = {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                  VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER};
    d.pushBytes = sizeof(GatherRasterPush);
    raster = gpu::GraphicsPipeline(ctx, d);
    reduce = gpu::ComputePipeline(ctx, "gather_reduce.comp",
                                  {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                   VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                  sizeof(ReducePush));
  }

  void setRadiance(const std::vector<std::vector<std::vector<glm::vec3>>>& irr) {
    const size_t layerTexels = size_t(maxW) * maxH;
    std::vector<glm::vec4> texels(layerTexels * layers, glm::vec4(0.0f));
    for (size_t p = 0; p < irr.size() && p < pageSize.size(); ++p)
      for (size_t g = 0; g < G && g < irr[p].size(); ++g) {
        const uint32_t w = pageSize[p].x, h = pageSize[p].y;
        glm::vec4* dst = texels.data() + (p * G + g) * layerTexels;
        for (uint32_t y = 0; y < h; ++y)
          for (uint32_t x = 0; x < w; ++x) dst[size_t(y) * maxW + x] = glm::vec4(irr[p][g][size_t(y) * w + x], 0.0f);
      }
    radiance.upload(ctx, texels.data(), texels.size() * sizeof(glm::vec4), VK_IMAGE_LAYOUT_UNDEFINED);
  }

  void runBatch(const rad::Frame* frames, uint32_t k, glm::vec4* out) {
    const uint32_t W = tilesX * L.width, H = tilesY * L.height;
    const auto t0 = std::chrono::steady_clock::now();
    ctx.submit([&](VkCommandBuffer cmd) {
      for (uint32_t g0 = 0; g0 < G; g0 += slots) {
        for (const gpu::Image& s : strip)
          gpu::imageBarrier(cmd, s.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
        gpu::imageBarrier(cmd, depth.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                          VK_IMAGE_ASPECT_DEPTH_BIT);
        gpu::RenderTarget rt;
        VkClearValue sky{};
        sky.color.float32[3] = 1.0f;   // alpha 1: this pixel sees nothing
        for (const gpu::Image& s : strip) rt.colors.push_back(s.view()), rt.clearColors.push_back(sky);
        rt.depth = depth.view();
        rt.clearDepth = 0.0f;
        rt.depthLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
        rt.width = W;
        rt.height = H;
        gpu::beginRendering(ctx, cmd, rt);
        raster.bind(cmd,
                    {gpu::Binding::storage(pos), gpu::Binding::storage(tri), gpu::Binding::storage(uv),
                     gpu::Binding::sampled(radiance.view(), nearest.handle(), VK_IMAGE_LAYOUT_GENERAL)},
                    W, H);
        for (uint32_t h = 0; h < k; ++h) {
          const rad::Frame& f = frames[h];
          const uint32_t tx = h % tilesX, ty = h / tilesX;
          for (int face = 0; face < 5; ++face) {
            GatherRasterPush pc;
            pc.view = rad::hemicubeFaceView(f, face, nearPlane, farPlane);
            pc.groups = glm::uvec4(g0, uint32_t(G), 0, 0);
            rad::setHemicubeFaceViewport(cmd, L, tx, ty, face);
            raster.pushConstants(cmd, &pc, sizeof(pc));
            vkCmdDraw(cmd, uint32_t(3 * n), 1, 0, 0);
          }
        }
        gpu::endRendering(ctx, cmd);
        for (uint32_t s = 0; s < slots && g0 + s < G; ++s) {
          gpu::imageBarrier(cmd, strip[s].handle(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL);
          const ReducePush rp{L.R, tilesX, k, uint32_t(G), g0 + s};
          reduce.dispatch(cmd,
                          {gpu::Binding::storageImage(strip[s].view()), gpu::Binding::storage(weight),
                           gpu::Binding::storage(result)},
                          &rp, k);
        }
        // The next pass clears the attachments again; its reads of them wait for the reductions.
        gpu::memoryBarrier(cmd);
      }
    });
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const glm::vec4* res = result.as<glm::vec4>();
    std::copy(res, res + size_t(k) * G, out);
  }
};

GpuGather::GpuGather(gpu::Context& ctx, const rad::ElementSet& triangles, const Atlas& atlas,
                     const std::vector<glm::vec3>& albedo, const std::vector<glm::uvec2>& pageSize, size_t groups, uint32_t resolution, float nearPlane,
                     float farPlane)
    : impl_(std::make_unique<Impl>(ctx, triangles, atlas, albedo, pageSize, groups, resolution, nearPlane,
                                   farPlane)) {}
GpuGather::~GpuGather() = default;

void GpuGather::setRadiance(const std::vector<std::vector<std::vector<glm::vec3>>>& irradiance) {
  impl_->setRadiance(irradiance);
}

std::vector<glm::vec4> GpuGather::gather(const std::vector<rad::Frame>& frames) {
  std::vector<glm::vec4> out(frames.size() * impl_->G);
  for (size_t b = 0; b < frames.size(); b += impl_->batch) {
    const uint32_t k = uint32_t(std::min<size_t>(impl_->batch, frames.size() - b));
    impl_->runBatch(frames.data() + b, k, out.data() + b * impl_->G);
  }
  return out;
}

double GpuGather::seconds() const { return impl_->seconds; }

}  // namespace radatlas::lightmap
