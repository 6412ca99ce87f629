// bakeLightmaps: per atlas page, the graphics pipeline splats every element's illumination
// triangle with conservative coverage (geometry-shader enlargement + exact per-texel test),
// a second draw sums covered area per texel (alpha), a compute pass dilates chart ids into the
// gutter, and the CPU builds push-pull mips. One submission per page, whatever the group count.
// With the final gather (the Scene overload), every page is splatted first (the coarse indirect
// light), then the gather replaces the value of every touched texel, then the pages are composed.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/timer.h"
#include "gpu/context.h"
#include "lightmap/gather.h"
#include "radatlas/lightmap.h"

namespace radatlas {

std::vector<SplatTriangle> splatTriangles(const Atlas& atlas, const RadiosityResult& radiosity, uint32_t page) {
  std::vector<SplatTriangle> out;
  const glm::vec2 size(float(atlas.width), float(atlas.height));
  const size_t triangles = atlas.cornerUV.size() / 3;
  for (size_t e = 0; e < radiosity.elements.size(); ++e) {
    const Element& el = radiosity.elements[e];
    if (el.triangle >= triangles)
      throw Error("bakeLightmaps: element " + std::to_string(e) + " refers to triangle " +
                  std::to_string(el.triangle) + ", the atlas has " + std::to_string(triangles));
    uint32_t tp = el.triangle < atlas.trianglePage.size() ? atlas.trianglePage[el.triangle] : 0;
    if (tp != page) continue;
    const glm::vec2* uv = &atlas.cornerUV[3 * size_t(el.triangle)];
    SplatTriangle s;
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 b = el.bary[k];
      s.texel[k] = ((1.0f - b.x - b.y) * uv[0] + b.x * uv[1] + b.y * uv[2]) * size;
      if (!std::isfinite(s.texel[k].x) || !std::isfinite(s.texel[k].y))
        throw Error("bakeLightmaps: element " + std::to_string(e) + " (triangle " + std::to_string(el.triangle) +
                    ") has a non-finite atlas position");
    }
    s.chart = el.triangle < atlas.triangleChart.size() ? atlas.triangleChart[el.triangle] : 0;
    s.element = uint32_t(e);
    out.push_back(s);
  }
  return out;
}

namespace {

struct Push {
  float width, height;
  uint32_t colorBase, pad;
};

struct DilatePush {
  uint32_t width, height;
};

}  // namespace

namespace {

// Corner values of group g that the splat draws: the whole irradiance, or its indirect part when
// the final gather follows.
const std::vector<glm::vec3>& splatValues(const LightGroupResult& g, bool indirect) {
  return indirect ? g.cornerIndirect : g.cornerIrradiance;
}

std::vector<Lightmap> bakeImpl(gpu::Context& gpu, const Scene* scene, const PreparedMesh& mesh, const Atlas& atlas,
                               const RadiosityResult& radiosity, const LightmapOptions& options,
                               const Progress& progress, LightmapReport& rep) {
  checkPreparedMesh(mesh, "bakeLightmaps", false);
  // Nothing emits: every texel is 0 whatever is gathered, so the gather is skipped too.
  const bool dark = scene != nullptr && lightGroups(*scene).empty();
  const bool gather = scene != nullptr && options.gather.enabled && !dark;
  rep.method = gather ? "final gather" : dark && options.gather.enabled ? "splat (nothing emits)" : "splat";
  const auto tSplat = Clock::now();
  const size_t nTri = mesh.triangles.size();
  if (atlas.width == 0 || atlas.height == 0) throw Error("bakeLightmaps: the atlas has no size");
  if (atlas.width > 16384 || atlas.height > 16384)
    throw Error("bakeLightmaps: atlas page " + std::to_string(atlas.width) + "x" + std::to_string(atlas.height) +
                " exceeds 16384 texels a side");
  if (atlas.cornerUV.size() != 3 * nTri)
    throw Error("bakeLightmaps: atlas has UVs for " + std::to_string(atlas.cornerUV.size() / 3) +
                " triangles, the mesh has " + std::to_string(nTri));
  for (const LightGroupResult& g : radiosity.groups)
    if (splatValues(g, gather).size() != 3 * radiosity.elements.size())
      throw Error("bakeLightmaps: light group '" + g.name + "' has " + std::to_string(splatValues(g, gather).size()) +
                  " " + (gather ? "indirect " : "") + "corner values, expected " +
                  std::to_string(3 * radiosity.elements.size()));
  if (radiosity.groups.empty()) return {};

  // 0: the default atlas padding (2 texels); callers that know the padding pass ceil(padding).
  uint32_t dilation = options.dilation ? options.dilation : 2u;
  dilation = std::min(dilation, std::max(atlas.width, atlas.height));

  const uint32_t W = atlas.width, H = atlas.height;
  const size_t texels = size_t(W) * H;
  const size_t groups = radiosity.groups.size();

  gpu::GraphicsDesc splatDesc;
  splatDesc.vertex = "lightmap_splat.vert";
  splatDesc.geometry = "lightmap_splat.geom";
  splatDesc.fragment = "lightmap_splat.frag";
  splatDesc.colorFormats = {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R32_UINT};
  splatDesc.blendAdd = {false, false};
  splatDesc.depthFormat = VK_FORMAT_D32_SFLOAT;
  splatDesc.depthCompare = VK_COMPARE_OP_LESS;
  splatDesc.bindings = {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                        VK_DESCRIPTOR_TYPE_STORAGE_BUFFER};
  splatDesc.bindingStages = VK_SHADER_STAGE_VERTEX_BIT;
  splatDesc.pushBytes = sizeof(Push);
  gpu::GraphicsPipeline splat(gpu, splatDesc);

  gpu::GraphicsDesc covDesc = splatDesc;
  covDesc.fragment = "lightmap_coverage.frag";
  covDesc.colorFormats = {VK_FORMAT_R32_SFLOAT};
  covDesc.blendAdd = {true};
  covDesc.depthFormat = VK_FORMAT_UNDEFINED;
  gpu::GraphicsPipeline coverage(gpu, covDesc);

  gpu::ComputePipeline dilate(gpu, "lightmap_dilate.comp",
                              {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                               VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                              sizeof(DilatePush));

  std::vector<lightmap::PageSplat> splats;
  for (uint32_t page = 0; page < atlas.pages; ++page) {
    report(progress, "lightmap", double(page) / atlas.pages);
    std::vector<SplatTriangle> tris = splatTriangles(atlas, radiosity, page);
    const size_t n = tris.size();

    // Inputs: corners (vec2), colours of every group (vec4, group after group), chart per triangle.
    std::vector<glm::vec2> corners(3 * n);
    std::vector<uint32_t> charts(n);
    std::vector<glm::vec4> colors(groups * 3 * n);
    for (size_t t = 0; t < n; ++t) {
      for (int k = 0; k < 3; ++k) corners[3 * t + k] = tris[t].texel[k];
      charts[t] = tris[t].chart;
      for (size_t g = 0; g < groups; ++g)
        for (int k = 0; k < 3; ++k) {
          glm::vec3 h = splatValues(radiosity.groups[g], gather)[3 * size_t(tris[t].element) + k];
          if (!std::isfinite(h.x) || !std::isfinite(h.y) || !std::isfinite(h.z))
            throw Error("bakeLightmaps: light group '" + radiosity.groups[g].name + "' has a non-finite value at element " +
                        std::to_string(tris[t].element));
          colors[g * 3 * n + 3 * t + k] = glm::vec4(lightmapValue(h), 1.0f);
        }
    }
    gpu::Buffer cornerBuf(gpu, corners.size() * sizeof(glm::vec2), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    cornerBuf.write(corners.data(), corners.size() * sizeof(glm::vec2));
    gpu::Buffer colorBuf(gpu, colors.size() * sizeof(glm::vec4), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    colorBuf.write(colors.data(), colors.size() * sizeof(glm::vec4));
    gpu::Buffer chartBuf(gpu, charts.size() * sizeof(uint32_t), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    chartBuf.write(charts.data(), charts.size() * sizeof(uint32_t));

    const VkImageUsageFlags att = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    gpu::Image colorImg(gpu, W, H, VK_FORMAT_R32G32B32A32_SFLOAT, att);
    gpu::Image chartImg(gpu, W, H, VK_FORMAT_R32_UINT, att);
    gpu::Image covImg(gpu, W, H, VK_FORMAT_R32_SFLOAT, att);
    gpu::Image depthImg(gpu, W, H, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);

    // Read-back buffers: colours per group, chart ids (also the dilation's input), coverage.
    std::vector<gpu::Buffer> colorOut;
    for (size_t g = 0; g < groups; ++g)
      colorOut.emplace_back(gpu, texels * sizeof(glm::vec4), VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    const VkBufferUsageFlags ssbo = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                                    VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
    gpu::Buffer chartOut(gpu, texels * 4, ssbo);
    gpu::Buffer covOut(gpu, texels * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    gpu::Buffer seedA(gpu, texels * 4, ssbo), seedB(gpu, texels * 4, ssbo);

    auto copyToBuffer = [&](VkCommandBuffer cmd, gpu::Image& img, VkImageAspectFlags aspect, const gpu::Buffer& dst) {
      gpu::imageBarrier(cmd, img.handle(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                        VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, aspect);
      VkBufferImageCopy c{};
      c.imageSubresource = {aspect, 0, 0, 1};
      c.imageExtent = {W, H, 1};
      vkCmdCopyImageToBuffer(cmd, img.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, dst.handle(), 1, &c);
      gpu::imageBarrier(cmd, img.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                        VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, aspect);
    };

    const std::vector<gpu::Binding> binds = {gpu::Binding::storage(cornerBuf), gpu::Binding::storage(colorBuf),
                                             gpu::Binding::storage(chartBuf)};
    gpu.submit([&](VkCommandBuffer cmd) {
      gpu::imageBarrier(cmd, colorImg.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
      gpu::imageBarrier(cmd, chartImg.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
      gpu::imageBarrier(cmd, covImg.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
      gpu::imageBarrier(cmd, depthImg.handle(), VK_IMAGE_LAYOUT_UNDEFINED,
                        VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, VK_IMAGE_ASPECT_DEPTH_BIT);
      for (size_t g = 0; g < groups; ++g) {
        gpu::RenderTarget rt;
        rt.colors = {colorImg.view(), chartImg.view()};
        VkClearValue c0{}, c1{};
        rt.clearColors = {c0, c1};
        rt.depth = depthImg.view();
        rt.clearDepth = 1.0f;
        rt.width = W;
        rt.height = H;
        gpu::beginRendering(gpu, cmd, rt);
        if (n) {
          splat.bind(cmd, binds, W, H);
          Push p{float(W), float(H), uint32_t(g * 3 * n), 0};
          splat.pushConstants(cmd, &p, sizeof p);
          vkCmdDraw(cmd, uint32_t(3 * n), 1, 0, 0);
        }
        gpu::endRendering(gpu, cmd);
        copyToBuffer(cmd, colorImg, VK_IMAGE_ASPECT_COLOR_BIT, colorOut[g]);
        if (g == 0) copyToBuffer(cmd, chartImg, VK_IMAGE_ASPECT_COLOR_BIT, chartOut);
      }
      {
        gpu::RenderTarget rt;
        rt.colors = {covImg.view()};
        VkClearValue c0{};
        rt.clearColors = {c0};
        rt.width = W;
        rt.height = H;
        gpu::beginRendering(gpu, cmd, rt);
        if (n) {
          coverage.bind(cmd, binds, W, H);
          Push p{float(W), float(H), 0, 0};
          coverage.pushConstants(cmd, &p, sizeof p);
          vkCmdDraw(cmd, uint32_t(3 * n), 1, 0, 0);
        }
        gpu::endRendering(gpu, cmd);
        copyToBuffer(cmd, covImg, VK_IMAGE_ASPECT_COLOR_BIT, covOut);
      }
    });

    // Seeds start as texel index + 1 where a chart touches: written by the host between
    // submissions (the chart ids were read back above), then grown on the GPU.
    {
      const uint32_t* ch = chartOut.as<uint32_t>();
      uint32_t* s = seedA.as<uint32_t>();
      for (size_t t = 0; t < texels; ++t) s[t] = ch[t] ? uint32_t(t + 1) : 0u;
    }
    gpu.submit([&](VkCommandBuffer cmd) {
      DilatePush dp{W, H};
      for (uint32_t i = 0; i < dilation; ++i) {
        const gpu::Buffer& in = (i % 2 == 0) ? seedA : seedB;
        const gpu::Buffer& out = (i % 2 == 0) ? seedB : seedA;
        dilate.dispatch(cmd, {gpu::Binding::storage(in), gpu::Binding::storage(out), gpu::Binding::storage(chartOut)},
                        &dp, (W + 15) / 16, (H + 15) / 16);
        gpu::memoryBarrier(cmd);
      }
    });
    const uint32_t* seeds = (dilation % 2 == 0 ? seedA : seedB).as<uint32_t>();
    const float* cov = covOut.as<float>();
    const uint32_t* chartIds = chartOut.as<uint32_t>();
    lightmap::PageSplat ps;
    ps.width = W;
    ps.height = H;
    ps.chart.assign(chartIds, chartIds + texels);
    ps.seed.assign(seeds, seeds + texels);
    ps.coverage.assign(cov, cov + texels);
    ps.indirect.resize(groups);
    for (size_t g = 0; g < groups; ++g) {
      const glm::vec4* col = colorOut[g].as<glm::vec4>();
      ps.indirect[g].resize(texels);
      for (size_t t = 0; t < texels; ++t) ps.indirect[g][t] = glm::vec3(col[t]);
    }
    splats.push_back(std::move(ps));
  }
  rep.secondsSplat += since(tSplat);

  // The gather's irradiance replaces the splat on every touched texel (lightmap value H / pi).
  if (gather) {
    auto values = lightmap::finalGather(gpu, *scene, mesh, atlas, radiosity, splats, options.gather, rep, progress);
    for (uint32_t page = 0; page < atlas.pages; ++page)
      for (size_t g = 0; g < groups; ++g)
        for (size_t t = 0; t < texels; ++t)
          if (splats[page].chart[t]) splats[page].indirect[g][t] = lightmapValue(values[page][g][t]);
  } else {
    for (const auto& ps : splats)
      for (size_t t = 0; t < texels; ++t) rep.texels += ps.chart[t] != 0;
  }

  std::vector<Lightmap> result;
  for (uint32_t page = 0; page < atlas.pages; ++page) {
    const lightmap::PageSplat& ps = splats[page];
    std::vector<uint8_t> defined(texels);
    for (size_t t = 0; t < texels; ++t) defined[t] = ps.seed[t] != 0;
    for (size_t g = 0; g < groups; ++g) {
      Lightmap lm;
      lm.group = radiosity.groups[g].name;
      lm.page = page;
      LightmapLevel l0;
      l0.width = W;
      l0.height = H;
      l0.texels.resize(texels);
      const std::vector<glm::vec3>& col = ps.indirect[g];
      for (size_t t = 0; t < texels; ++t) {
        glm::vec4 v(0.0f);
        if (ps.chart[t]) {
          // A touched texel has coverage > 0 in exact arithmetic; keep a floor so that it stays
          // "covered" for the mips even when float area rounds to 0.
          v = glm::vec4(col[t], std::clamp(ps.coverage[t], 1e-6f, 1.0f));
        } else if (ps.seed[t]) {
          v = glm::vec4(col[ps.seed[t] - 1], 0.0f);
        }
        l0.texels[t] = v;
      }
      lm.levels.push_back(std::move(l0));
      buildPushPullMips(lm, defined, options.mipmaps);
      result.push_back(std::move(lm));
    }
  }
  report(progress, "lightmap", 1.0);
  return result;
}

}  // namespace

std::vector<Lightmap> bakeLightmaps(gpu::Context& gpu, const PreparedMesh& mesh, const Atlas& atlas,
                                    const RadiosityResult& radiosity, const LightmapOptions& options,
                                    const Progress& progress) {
  LightmapReport rep;
  return bakeImpl(gpu, nullptr, mesh, atlas, radiosity, options, progress, rep);
}

std::vector<Lightmap> bakeLightmaps(gpu::Context& gpu, const Scene& scene, const PreparedMesh& mesh,
                                    const Atlas& atlas, const RadiosityResult& radiosity,
                                    const LightmapOptions& options, const Progress& progress,
                                    LightmapReport* report) {
  LightmapReport rep;
  auto out = bakeImpl(gpu, &scene, mesh, atlas, radiosity, options, progress, rep);
  if (report) *report = rep;
  return out;
}

}  // namespace radatlas
