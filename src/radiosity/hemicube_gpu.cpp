// GPU visibility back end: a batch of hemicubes per submission. Each hemicube is a tile (R wide,
// 3R high) of one big R32_UINT item image with a D32 depth buffer; every face is one draw of all
// element triangles into its viewport. A compute pass then reduces the whole batch image into
// per-hemicube sparse rows (integer atomics + first-seen lists), read back and sorted on the host.
#include <algorithm>
#include <chrono>

#include "radiosity/internal.h"

namespace radatlas::rad {

struct GpuHemicubes::Impl {
  gpu::Context& ctx;
  const ElementSet& set;
  HemicubeParams p;
  HemicubeLayout L;
  uint32_t batch = 1, tilesX = 1, tilesY = 1;
  gpu::Buffer pos, nrm, dff, acc, count, list, sky, self;
  gpu::Image item, depth;
  gpu::GraphicsPipeline raster;
  gpu::ComputePipeline reduce;
  double seconds = 0;

  Impl(gpu::Context& c, const ElementSet& s, const HemicubeParams& params)
      : ctx(c), set(s), p(params), L(params.resolution) {
    const size_t n = set.size();
    const VkDeviceSize maxRange = ctx.properties().limits.maxStorageBufferRange;
    const uint32_t maxDim = std::min<uint32_t>(ctx.properties().limits.maxImageDimension2D, 8192);
    // The accumulator holds one dense row per hemicube of the batch: bounded by the storage
    // buffer range; more than 64 per batch gains nothing (draw count grows, memory too).
    const uint64_t byRange = std::max<uint64_t>(1, maxRange / (4 * std::max<size_t>(n, 1)));
    batch = uint32_t(std::min<uint64_t>({64, byRange}));
    tilesX = std::max<uint32_t>(1, std::min<uint32_t>(batch, maxDim / L.width));
    tilesY = std::max<uint32_t>(1, std::min<uint32_t>((batch + tilesX - 1) / tilesX, maxDim / L.height));
    batch = std::min(batch, tilesX * tilesY);
    if (3 * n > maxRange / 16) throw Error("radiosity: too many elements for one GPU vertex buffer", Error::System);
    const VkBufferUsageFlags su = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    pos = gpu::Buffer(ctx, std::max<size_t>(1, 3 * n) * sizeof(glm::vec4), su);
    nrm = gpu::Buffer(ctx, std::max<size_t>(1, n) * sizeof(glm::vec4), su);
    auto* pp = pos.as<glm::vec4>();
    auto* np = nrm.as<glm::vec4>();
    for (size_t i = 0; i < n; ++i) {
      // A see-through element is drawn as a point: no pixel sees it, so it neither occludes nor
      // is seen, as in the CPU back end's ray scene (item ids stay element ids).
      for (int k = 0; k < 3; ++k) pp[3 * i + k] = glm::vec4(set.corners[i][set.seeThrough(i) ? 0 : k], 1);
      np[i] = glm::vec4(set.normal[i], 0);
    }
    dff = gpu::Buffer(ctx, L.pixels() * 4, su);
    dff.write(L.dff.data(), L.pixels() * 4);
    acc = gpu::Buffer(ctx, VkDeviceSize(batch) * std::max<size_t>(n, 1) * 4, su);
    acc.zero();
    count = gpu::Buffer(ctx, batch * 4, su);
    list = gpu::Buffer(ctx, VkDeviceSize(batch) * L.pixels() * 4, su);
    sky = gpu::Buffer(ctx, batch * 4, su);
    self = gpu::Buffer(ctx, batch * 4, su);
    item = gpu::Image(ctx, tilesX * L.width, tilesY * L.height, VK_FORMAT_R32_UINT,
                      VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_STORAGE_BIT);
    depth = gpu::Image(ctx, tilesX * L.width, tilesY * L.height, VK_FORMAT_D32_SFLOAT,
                       VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);
    gpu::GraphicsDesc d;
    d.vertex = "hemicube_item.vert";
    d.fragment = "hemicube_item.frag";
    d.colorFormats = {VK_FORMAT_R32_UINT};
    d.blendAdd = {false};
    d.depthFormat = VK_FORMAT_D32_SFLOAT;
    d.depthTest = d.depthWrite = true;
    d.depthCompare = VK_COMPARE_OP_GREATER;   // reversed depth (see hemicube_item.vert)
    d.bindings = {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER};
    d.bindingStages = VK_SHADER_STAGE_VERTEX_BIT;
    d.pushBytes = 80;
    raster = gpu::GraphicsPipeline(ctx, d);
    reduce = gpu::ComputePipeline(ctx, "hemicube_reduce.comp",
                                  {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                   VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                   VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                   VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                  16);
  }

  void runBatch(const uint32_t* ids, uint32_t k, FormFactorRows& out) {
    const uint32_t n = uint32_t(set.size());
    count.zero();
    sky.zero();
    self.write(ids, k * 4);
    const uint32_t W = tilesX * L.width, Hh = tilesY * L.height;
    const auto t0 = std::chrono::steady_clock::now();
    ctx.submit([&](VkCommandBuffer cmd) {
      gpu::imageBarrier(cmd, item.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
      gpu::imageBarrier(cmd, depth.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                        VK_IMAGE_ASPECT_DEPTH_BIT);
      gpu::RenderTarget rt;
      rt.colors = {item.view()};
      VkClearValue cv{};
      cv.color.uint32[0] = 0xFFFFFFFFu;
      rt.clearColors = {cv};
      rt.depth = depth.view();
      rt.clearDepth = 0.0f;
      rt.depthLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
      rt.width = W;
      rt.height = Hh;
      gpu::beginRendering(ctx, cmd, rt);
      raster.bind(cmd, {gpu::Binding::storage(pos), gpu::Binding::storage(nrm)}, W, Hh);
      for (uint32_t h = 0; h < k; ++h) {
        const uint32_t i = ids[h];
        if (!(set.area[i] > 0)) continue;
        const Frame f = frameOf(set, i, p.eyeOffset);
        const uint32_t tx = h % tilesX, ty = h / tilesX;
        for (int face = 0; face < 5; ++face) {
          const HemicubeFaceView pc = hemicubeFaceView(f, face, p.nearPlane, p.farPlane);
          setHemicubeFaceViewport(cmd, L, tx, ty, face);
          raster.pushConstants(cmd, &pc, sizeof(pc));
          vkCmdDraw(cmd, 3 * n, 1, 0, 0);
        }
      }
      gpu::endRendering(ctx, cmd);
      gpu::imageBarrier(cmd, item.handle(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL);
      const uint32_t push[4] = {L.R, tilesX, k, n};
      reduce.dispatch(cmd,
                      {gpu::Binding::storageImage(item.view()), gpu::Binding::storage(dff), gpu::Binding::storage(acc),
                       gpu::Binding::storage(count), gpu::Binding::storage(list), gpu::Binding::storage(sky),
                       gpu::Binding::storage(self)},
                      push, (W + 15) / 16, (Hh + 15) / 16);
    });
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const uint32_t* cnt = count.as<uint32_t>();
    const uint32_t* lst = list.as<uint32_t>();
    uint32_t* a = acc.as<uint32_t>();
    const uint32_t* sk = sky.as<uint32_t>();
    std::vector<uint32_t> ids2;
    std::vector<std::pair<uint32_t, uint32_t>> row;
    for (uint32_t h = 0; h < k; ++h) {
      ids2.assign(lst + size_t(h) * L.pixels(), lst + size_t(h) * L.pixels() + cnt[h]);
      std::sort(ids2.begin(), ids2.end());
      row.clear();
      for (uint32_t j : ids2) {
        uint32_t& v = a[size_t(h) * n + j];
        row.emplace_back(j, v);
        v = 0;   // the accumulator is left zeroed for the next batch
      }
      out.append(row, set.area[ids[h]] > 0 ? sk[h] : 0);
    }
  }
};

HemicubeFaceView hemicubeFaceView(const Frame& f, int face, float nearPlane, float farPlane) {
  glm::vec3 fw, r, up;
  hemicubeFaceAxes(f, face, fw, r, up);
  HemicubeFaceView v;
  v.eye = glm::vec4(f.eye, 1);
  v.right = glm::vec4(r, 0);
  v.up = glm::vec4(up, 0);
  v.fwd = glm::vec4(fw, 0);
  v.params = face == 0 ? glm::vec4(1, 0, nearPlane, farPlane) : glm::vec4(2, -1, nearPlane, farPlane);
  return v;
}

void setHemicubeFaceViewport(VkCommandBuffer cmd, const HemicubeLayout& L, uint32_t tx, uint32_t ty, int face) {
  const float x = float(tx * L.width);
  const float y = float(ty * L.height + (face == 0 ? 0 : L.R + (face - 1) * (L.R / 2)));
  const uint32_t vh = face == 0 ? L.R : L.R / 2;
  VkViewport vp{x, y, float(L.R), float(vh), 0.0f, 1.0f};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  VkRect2D sc{{int32_t(x), int32_t(y)}, {L.R, vh}};
  vkCmdSetScissor(cmd, 0, 1, &sc);
}

GpuHemicubes::GpuHemicubes(gpu::Context& ctx, const ElementSet& set, const HemicubeParams& p)
    : impl_(std::make_unique<Impl>(ctx, set, p)) {}
GpuHemicubes::~GpuHemicubes() = default;

FormFactorRows GpuHemicubes::rows(const std::vector<uint32_t>& which) {
  FormFactorRows out;
  for (size_t b = 0; b < which.size(); b += impl_->batch) {
    const uint32_t k = uint32_t(std::min<size_t>(impl_->batch, which.size() - b));
    impl_->runBatch(which.data() + b, k, out);
  }
  return out;
}

double GpuHemicubes::gpuSeconds() const { return impl_->seconds; }

}  // namespace radatlas::rad
