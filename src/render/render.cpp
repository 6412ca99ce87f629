// The Vulkan preview renderer: offscreen colour + depth, one draw per (material, page), read back
// to RGBA8. Light groups of every atlas page are layers of one mipmapped RGBA16F array texture,
// page after page, mixed in the shader.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <unistd.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/packing.hpp>
#include <stb/stb_image.h>
#include "core/png.h"

#include "core/file.h"
#include "gpu/context.h"
#include "radatlas/render.h"

namespace radatlas {

namespace {

struct Vertex {
  glm::vec4 position, uv, color;
};

struct Push {
  glm::mat4 viewProj;
  glm::vec4 albedo, emission;
  uint32_t layers, mode;
  float exposure;
  uint32_t textures;
  uint32_t firstLayer;
};
static_assert(sizeof(Push) == 116);

struct Rgba8 {
  uint32_t width = 1, height = 1;
  std::vector<uint8_t> pixels{255, 255, 255, 255};
};

std::vector<uint8_t> readAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return {};
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// Decodes a scene texture (embedded bytes, else its file). Returns false when it has no data.
bool decodeTexture(const Texture& t, size_t index, Rgba8& out) {
  std::vector<uint8_t> bytes = !t.encoded.empty() ? t.encoded : (t.uri.empty() ? std::vector<uint8_t>{} : readAll(t.uri));
  if (bytes.empty()) return false;
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load_from_memory(bytes.data(), int(bytes.size()), &w, &h, &n, 4);
  if (!px || w <= 0 || h <= 0 || w > 16384 || h > 16384) {
    if (px) stbi_image_free(px);
    throw Error((t.uri.empty() ? "texture " + std::to_string(index) : t.uri) + ": cannot decode image");
  }
  out.width = uint32_t(w);
  out.height = uint32_t(h);
  out.pixels.assign(px, px + size_t(w) * h * 4);
  stbi_image_free(px);
  return true;
}

void bounds(const Scene& scene, glm::vec3& lo, glm::vec3& hi) {
  lo = glm::vec3(INFINITY);
  hi = glm::vec3(-INFINITY);
  for (const Object& o : scene.objects)
    for (const glm::uvec3& t : o.triangles)
      for (int k = 0; k < 3; ++k)
        if (t[k] < o.positions.size()) {
          lo = glm::min(lo, o.positions[t[k]]);
          hi = glm::max(hi, o.positions[t[k]]);
        }
  if (!(lo.x <= hi.x)) lo = hi = glm::vec3(0.0f);
}

}  // namespace

Camera defaultCamera(const Scene& scene) {
  if (scene.camera) return *scene.camera;
  glm::vec3 lo, hi;
  bounds(scene, lo, hi);
  glm::vec3 c = (lo + hi) * 0.5f;
  float r = std::max(glm::length(hi - lo) * 0.5f, 1e-3f);
  Camera cam;
  cam.verticalFovDegrees = 40.0f;
  float d = r / std::sin(glm::radians(cam.verticalFovDegrees * 0.5f));
  cam.target = c;
  cam.eye = c + glm::vec3(0, 0, d);
  cam.up = glm::vec3(0, 1, 0);
  return cam;
}

std::vector<uint8_t> renderPreview(gpu::Context& gpu, const RenderInput& in, const RenderOptions& opt) {
  const uint32_t W = opt.width, H = opt.height;
  if (W == 0 || H == 0 || W > 16384 || H > 16384)
    throw Error("renderPreview: RenderOptions::width/height " + std::to_string(W) + "x" + std::to_string(H) +
                " must be 1..16384 a side");
  if (!std::isfinite(opt.exposure) || opt.exposure < 0) throw Error("renderPreview: RenderOptions::exposure must be finite and >= 0");
  const Scene& scene = in.scene;
  const bool vertexMode = opt.mode == RenderOptions::Mode::Vertex;

  // Light groups (order of first appearance) and pages: layer p * groups + g of the array.
  std::vector<std::string> groups;
  uint32_t pages = 1;
  for (const Lightmap& lm : in.lightmaps) {
    if (std::find(groups.begin(), groups.end(), lm.group) == groups.end()) groups.push_back(lm.group);
    pages = std::max(pages, lm.page + 1);
  }
  std::vector<const Lightmap*> layerMap;
  if (!vertexMode) {
    if (in.lightmaps.empty()) throw Error("render: no lightmaps to draw");
    if (uint64_t(pages) * groups.size() != in.lightmaps.size())
      throw Error("render: " + std::to_string(in.lightmaps.size()) + " lightmaps for " + std::to_string(groups.size()) +
                  " light groups on " + std::to_string(pages) + " pages: every group needs one lightmap per page");
    layerMap.assign(in.lightmaps.size(), nullptr);
    for (const Lightmap& lm : in.lightmaps) {
      const size_t g = size_t(std::find(groups.begin(), groups.end(), lm.group) - groups.begin());
      const Lightmap*& slot = layerMap[size_t(lm.page) * groups.size() + g];
      if (slot) throw Error("render: light group '" + lm.group + "' has two lightmaps for page " + std::to_string(lm.page));
      slot = &lm;
    }
  } else {
    pages = 1;  // vertex values do not depend on the atlas
  }
  // Group names and weights (missing: 1).
  std::vector<std::string> names;
  if (vertexMode) {
    if (in.vertexColors.empty()) throw Error("render: no per-vertex values to draw in vertex mode");
    for (size_t g = 0; g < in.vertexColors.size(); ++g)
      names.push_back(g < groups.size() ? groups[g] : "group" + std::to_string(g));
  } else {
    names = groups;
  }
  std::vector<float> weights(names.size(), 1.0f);
  for (const auto& [name, w] : opt.weights) {
    auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw Error("renderPreview: RenderOptions::weights names light group '" + name + "', which the input does not have");
    if (!std::isfinite(w)) throw Error("renderPreview: RenderOptions::weights: the weight of group '" + name + "' is not finite");
    weights[size_t(it - names.begin())] = w;
  }

  // Vertices grouped by (material, page) (draw order: material index, page, then object, then
  // triangle); one page keeps the order of one draw per material.
  const size_t nMat = std::max<size_t>(1, scene.materials.size());
  if (in.lightmapPages.size() > scene.objects.size())
    throw Error("render: lightmapPages has " + std::to_string(in.lightmapPages.size()) + " objects, the scene " +
                std::to_string(scene.objects.size()));
  std::vector<std::vector<Vertex>> byMat(nMat * pages);
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const Object& obj = scene.objects[o];
    const bool hasUV1 = o < in.lightmapUVs.size() && in.lightmapUVs[o].size() == 3 * obj.triangles.size();
    if (!vertexMode && !hasUV1 && !obj.triangles.empty())
      throw Error("render: object '" + obj.name + "' has no lightmap UVs");
    static const std::vector<uint32_t> kNoPages;
    const std::vector<uint32_t>& tp = o < in.lightmapPages.size() ? in.lightmapPages[o] : kNoPages;
    if (!tp.empty() && tp.size() != obj.triangles.size())
      throw Error("render: object '" + obj.name + "' has " + std::to_string(tp.size()) + " lightmap pages for " +
                  std::to_string(obj.triangles.size()) + " triangles");
    for (size_t t = 0; t < obj.triangles.size(); ++t) {
      uint32_t m = t < obj.triangleMaterial.size() ? obj.triangleMaterial[t] : 0;
      if (m >= nMat) m = 0;
      const uint32_t page = vertexMode || tp.empty() ? 0 : tp[t];
      if (page >= pages)
        throw Error("render: object '" + obj.name + "' triangle " + std::to_string(t) + " is on page " +
                    std::to_string(page) + ", the lightmaps cover " + std::to_string(pages));
      for (int k = 0; k < 3; ++k) {
        const size_t c = 3 * t + k;
        Vertex v{};
        uint32_t vi = obj.triangles[t][k];
        v.position = glm::vec4(vi < obj.positions.size() ? obj.positions[vi] : glm::vec3(0), 1);
        glm::vec2 uv0 = c < obj.cornerUVs.size() ? obj.cornerUVs[c] : glm::vec2(0);
        glm::vec2 uv1 = hasUV1 ? in.lightmapUVs[o][c] : glm::vec2(0);
        v.uv = glm::vec4(uv0, uv1);
        if (vertexMode) {
          glm::vec3 sum(0.0f);
          for (size_t g = 0; g < in.vertexColors.size(); ++g)
            if (o < in.vertexColors[g].size() && c < in.vertexColors[g][o].size())
              sum += weights[g] * in.vertexColors[g][o][c];
          v.color = glm::vec4(sum, 1);
        }
        byMat[m * pages + page].push_back(v);
      }
    }
  }
  std::vector<Vertex> verts;
  std::vector<std::pair<uint32_t, uint32_t>> ranges(byMat.size());  // first vertex, count
  for (size_t b = 0; b < byMat.size(); ++b) {
    ranges[b] = {uint32_t(verts.size()), uint32_t(byMat[b].size())};
    verts.insert(verts.end(), byMat[b].begin(), byMat[b].end());
  }

  // Camera.
  const Camera cam = opt.camera;
  glm::vec3 lo, hi;
  bounds(scene, lo, hi);
  const glm::vec3 centre = (lo + hi) * 0.5f;
  const float radius = std::max(glm::length(hi - lo) * 0.5f, 1e-4f);
  const float dist = glm::length(cam.eye - centre);
  const float farZ = dist + radius * 1.5f;
  const float nearZ = std::max(farZ * 1e-4f, (dist - radius) * 0.5f);
  glm::vec3 fwd = cam.target - cam.eye;
  if (!(glm::length(fwd) > 0) || !(glm::length(glm::cross(fwd, cam.up)) > 0) || !(cam.verticalFovDegrees > 0) ||
      !(cam.verticalFovDegrees < 180))
    throw Error("renderPreview: RenderOptions::camera is degenerate (eye = target, up parallel to the view, or fov outside (0,180))");
  glm::mat4 view = glm::lookAtRH(cam.eye, cam.target, cam.up);
  // Reversed depth (near -> 1, far -> 0, compare GREATER, clear 0), as the hemicubes draw: float
  // depth then keeps about 2^-24 relative precision at every distance. With near -> 0 a decal
  // 1e-4 over its panel, 1.4 units from the eye in a scene 10 across, z-fought in stripes.
  glm::mat4 proj = glm::perspectiveRH_ZO(glm::radians(cam.verticalFovDegrees), float(W) / float(H), farZ, nearZ);
  proj[1][1] *= -1.0f;  // Vulkan's y points down
  const glm::mat4 viewProj = proj * view;

  // Lightmap array (RGBA16F, all mips of all groups).
  const VkImageUsageFlags sampled = VK_IMAGE_USAGE_SAMPLED_BIT;
  uint32_t lmW = 1, lmH = 1, lmLevels = 1, layers = 1;
  std::vector<std::vector<uint16_t>> lmData;  // per mip, layer after layer
  if (!vertexMode) {
    lmW = in.lightmaps[0].levels.empty() ? 0 : in.lightmaps[0].levels[0].width;
    lmH = in.lightmaps[0].levels.empty() ? 0 : in.lightmaps[0].levels[0].height;
    lmLevels = uint32_t(in.lightmaps[0].levels.size());
    layers = uint32_t(layerMap.size());
    for (const Lightmap& lm : in.lightmaps) {
      if (lm.levels.size() != lmLevels || lmLevels == 0 || lm.levels[0].width != lmW || lm.levels[0].height != lmH)
        throw Error("render: lightmaps of the light groups differ in size or mip count");
      for (uint32_t k = 0; k < lmLevels; ++k)
        if (lm.levels[k].width != std::max(1u, lmW >> k) || lm.levels[k].height != std::max(1u, lmH >> k) ||
            lm.levels[k].texels.size() != size_t(lm.levels[k].width) * lm.levels[k].height)
          throw Error("render: lightmap '" + lm.group + "' level " + std::to_string(k) + " has a wrong size");
    }
    lmData.resize(lmLevels);
    for (uint32_t k = 0; k < lmLevels; ++k)
      for (const Lightmap* lm : layerMap)
        for (const glm::vec4& v : lm->levels[k].texels) {
          glm::uvec2 p = glm::uvec2(glm::packHalf2x16(glm::vec2(v.x, v.y)), glm::packHalf2x16(glm::vec2(v.z, 1.0f)));
          lmData[k].push_back(uint16_t(p.x & 0xffff));
          lmData[k].push_back(uint16_t(p.x >> 16));
          lmData[k].push_back(uint16_t(p.y & 0xffff));
          lmData[k].push_back(uint16_t(p.y >> 16));
        }
  } else {
    lmData.assign(1, std::vector<uint16_t>(4, 0));
  }
  // gpu::Image gives a one-layer image a 2D view; the shader samples a 2D array, so a single
  // group gets a second, unused (zero) layer.
  const uint32_t imageLayers = std::max(2u, layers);
  for (uint32_t k = 0; k < lmLevels; ++k) lmData[k].resize(lmData[k].size() / layers * imageLayers, 0);
  gpu::Image lmImg(gpu, lmW, lmH, VK_FORMAT_R16G16B16A16_SFLOAT, sampled, imageLayers, lmLevels);
  for (uint32_t k = 0; k < lmLevels; ++k)
    lmImg.upload(gpu, lmData[k].data(), lmData[k].size() * 2, k == 0 ? VK_IMAGE_LAYOUT_UNDEFINED : VK_IMAGE_LAYOUT_GENERAL, k);

  // Material textures (sRGB), each uploaded once; index 0 is a white texel for "none".
  std::vector<gpu::Image> texImgs;
  {
    Rgba8 white;
    texImgs.emplace_back(gpu, 1, 1, VK_FORMAT_R8G8B8A8_SRGB, sampled);
    texImgs.back().upload(gpu, white.pixels.data(), 4, VK_IMAGE_LAYOUT_UNDEFINED);
  }
  std::map<int, size_t> texSlot;
  auto slotOf = [&](int ti) -> size_t {
    if (ti < 0 || size_t(ti) >= scene.textures.size()) return 0;
    auto it = texSlot.find(ti);
    if (it != texSlot.end()) return it->second;
    Rgba8 px;
    size_t slot = 0;
    if (decodeTexture(scene.textures[size_t(ti)], size_t(ti), px)) {
      texImgs.emplace_back(gpu, px.width, px.height, VK_FORMAT_R8G8B8A8_SRGB, sampled);
      texImgs.back().upload(gpu, px.pixels.data(), px.pixels.size(), VK_IMAGE_LAYOUT_UNDEFINED);
      slot = texImgs.size() - 1;
    }
    return texSlot[ti] = slot;
  };
  std::vector<std::pair<size_t, size_t>> matTex(nMat, {0, 0});
  for (size_t m = 0; m < nMat; ++m) {
    bool used = false;
    for (uint32_t p = 0; p < pages; ++p) used = used || ranges[m * pages + p].second;
    if (used && m < scene.materials.size())
      matTex[m] = {slotOf(scene.materials[m].albedoTexture), slotOf(scene.materials[m].emissionTexture)};
  }

  gpu::Buffer vbuf(gpu, std::max<size_t>(1, verts.size()) * sizeof(Vertex), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  if (!verts.empty()) vbuf.write(verts.data(), verts.size() * sizeof(Vertex));
  std::vector<float> wpad = weights;
  if (wpad.empty()) wpad.push_back(0.0f);
  gpu::Buffer wbuf(gpu, wpad.size() * sizeof(float), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  wbuf.write(wpad.data(), wpad.size() * sizeof(float));

  gpu::Sampler linearMip(gpu, true, true);
  gpu::Image color(gpu, W, H, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT);
  gpu::Image depth(gpu, W, H, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);

  gpu::GraphicsDesc d;
  d.vertex = "render_scene.vert";
  d.fragment = "render_scene.frag";
  d.colorFormats = {VK_FORMAT_R8G8B8A8_UNORM};
  d.depthFormat = VK_FORMAT_D32_SFLOAT;
  d.depthCompare = VK_COMPARE_OP_GREATER;   // reversed depth (the projection above)
  d.bindings = {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
                VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
                VK_DESCRIPTOR_TYPE_STORAGE_BUFFER};
  d.pushBytes = sizeof(Push);
  gpu::GraphicsPipeline pipe(gpu, d);

  const VkImageLayout ro = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
  gpu.submit([&](VkCommandBuffer cmd) {
    gpu::imageBarrier(cmd, lmImg.handle(), VK_IMAGE_LAYOUT_GENERAL, ro);
    for (gpu::Image& t : texImgs) gpu::imageBarrier(cmd, t.handle(), VK_IMAGE_LAYOUT_GENERAL, ro);
    gpu::imageBarrier(cmd, color.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    gpu::imageBarrier(cmd, depth.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
                      VK_IMAGE_ASPECT_DEPTH_BIT);
    gpu::RenderTarget rt;
    rt.colors = {color.view()};
    VkClearValue clear{};
    rt.clearColors = {clear};
    rt.depth = depth.view();
    rt.clearDepth = 0.0f;
    rt.width = W;
    rt.height = H;
    gpu::beginRendering(gpu, cmd, rt);
    for (size_t b = 0; b < ranges.size(); ++b) {
      if (!ranges[b].second) continue;
      const size_t m = b / pages;
      const uint32_t page = uint32_t(b % pages);
      const Material mat = m < scene.materials.size() ? scene.materials[m] : Material{};
      pipe.bind(cmd,
                {gpu::Binding::storage(vbuf), gpu::Binding::sampled(lmImg.view(), linearMip.handle(), ro),
                 gpu::Binding::sampled(texImgs[matTex[m].first].view(), linearMip.handle(), ro),
                 gpu::Binding::sampled(texImgs[matTex[m].second].view(), linearMip.handle(), ro),
                 gpu::Binding::storage(wbuf)},
                W, H);
      Push p{};
      p.viewProj = viewProj;
      p.albedo = glm::vec4(mat.albedo, 1);
      p.emission = glm::vec4(mat.emission, 0);
      p.layers = vertexMode ? 0 : uint32_t(groups.size());
      p.firstLayer = vertexMode ? 0 : page * uint32_t(groups.size());
      p.mode = vertexMode ? 1 : 0;
      p.exposure = opt.exposure;
      p.textures = (matTex[m].first ? 1u : 0u) | (matTex[m].second ? 2u : 0u);
      pipe.pushConstants(cmd, &p, sizeof p);
      vkCmdDraw(cmd, ranges[b].second, 1, ranges[b].first, 0);
    }
    gpu::endRendering(gpu, cmd);
  });
  std::vector<uint8_t> px = color.download(gpu, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
  // Alpha: 255 where something was drawn (the shader writes 1), 0 for the cleared background.
  return px;
}

void writePng(const std::string& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgba) {
  if (width == 0 || height == 0 || rgba.size() != size_t(width) * height * 4)
    throw Error(path + ": image size and pixel count do not match");
  const std::vector<uint8_t> png = encodePngRgba(rgba.data(), width, height);
  if (png.empty()) throw Error(path + ": PNG encoding failed", Error::System);
  writeFileAtomic(path, png.data(), png.size());
}

}  // namespace radatlas
