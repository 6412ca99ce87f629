// GPU core: device listing and selection, buffers, images, compute, validation, timestamps.
#include <gtest/gtest.h>

#include <mutex>

#include <algorithm>
#include <cctype>
#include <numeric>
#include <random>

#include "gpu/context.h"
#include "support/test_support.h"

using namespace radatlas;

namespace {

gpu::Context& ctxShared() { return test::gpu(); }

std::string upper(std::string s) {
  for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

TEST(GpuDevices, ListsAtLeastOneUsableDevice) {
  const std::vector<gpu::DeviceInfo> devices = gpu::listDevices();
  ASSERT_FALSE(devices.empty());
  for (uint32_t i = 0; i < devices.size(); ++i) {
    EXPECT_EQ(devices[i].index, i);
    EXPECT_FALSE(devices[i].name.empty());
    EXPECT_GE(devices[i].apiVersion, VK_API_VERSION_1_0);
    EXPECT_EQ(devices[i].suitable, devices[i].unsuitableReason.empty()) << devices[i].unsuitableReason;
  }
  const uint32_t chosen = gpu::chooseDevice(devices, "");
  ASSERT_LT(chosen, devices.size());
  EXPECT_TRUE(devices[chosen].suitable);
  EXPECT_EQ(gpu::deviceName(ctxShared()), ctxShared().info().name);
}

TEST(GpuDevices, DefaultOrderIsDiscreteIntegratedVirtualCpu) {
  auto dev = [](uint32_t i, const char* name, const char* type, bool ok) {
    gpu::DeviceInfo d;
    d.index = i;
    d.name = name;
    d.type = type;
    d.suitable = ok;
    if (!ok) d.unsuitableReason = "no geometry shaders";
    return d;
  };
  std::vector<gpu::DeviceInfo> v{dev(0, "llvmpipe", "cpu", true), dev(1, "Virtio", "virtual", true),
                                 dev(2, "Intel UHD", "integrated", true), dev(3, "Old Discrete", "discrete", false),
                                 dev(4, "NVIDIA H100", "discrete", true)};
  EXPECT_EQ(gpu::chooseDevice(v, ""), 4u);
  v[4].suitable = false;
  v[4].unsuitableReason = "no geometry shaders";
  EXPECT_EQ(gpu::chooseDevice(v, ""), 2u);
  v[2].suitable = false;
  EXPECT_EQ(gpu::chooseDevice(v, ""), 1u);
  v[1].suitable = false;
  EXPECT_EQ(gpu::chooseDevice(v, ""), 0u);
  v[0].suitable = false;
  EXPECT_THROW(gpu::chooseDevice(v, ""), Error);

  v[0].suitable = v[2].suitable = true;
  EXPECT_EQ(gpu::chooseDevice(v, "0"), 0u);
  EXPECT_EQ(gpu::chooseDevice(v, "2"), 2u);
  EXPECT_EQ(gpu::chooseDevice(v, "uhd"), 2u);
  EXPECT_EQ(gpu::chooseDevice(v, "LLVM"), 0u);
  try {
    gpu::chooseDevice(v, "h100");  // matches, but unusable
    ADD_FAILURE() << "an unusable device was chosen";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("h100"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no geometry shaders"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gpu::chooseDevice(v, "7"), Error);
}

TEST(GpuDevices, SelectsByIndexAndCaseInsensitiveName) {
  const std::vector<gpu::DeviceInfo> devices = gpu::listDevices();
  const uint32_t chosen = gpu::chooseDevice(devices, "");
  EXPECT_EQ(gpu::chooseDevice(devices, std::to_string(chosen)), chosen);
  const std::string& name = devices[chosen].name;
  const std::string part = upper(name.substr(0, std::min<size_t>(name.size(), 6)));
  const uint32_t byName = gpu::chooseDevice(devices, part);
  EXPECT_NE(upper(devices[byName].name).find(part), std::string::npos);

  gpu::ContextOptions o;
  o.device = std::to_string(chosen);
  auto ctx = gpu::createContext(o);
  EXPECT_EQ(gpu::deviceName(*ctx), name);
  EXPECT_EQ(gpu::validationMessageCount(*ctx), 0u);
}

TEST(GpuDevices, BadSelectorThrowsNamingIt) {
  const std::vector<gpu::DeviceInfo> devices = gpu::listDevices();
  for (const std::string sel : {"no-such-gpu-xyz", "999"}) {
    try {
      gpu::chooseDevice(devices, sel);
      ADD_FAILURE() << sel << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(sel), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  gpu::ContextOptions o;
  o.device = "no-such-gpu-xyz";
  EXPECT_THROW(gpu::createContext(o), Error);
}

TEST(GpuContext, ReportsEnabledFeatures) {
  gpu::Context& ctx = ctxShared();
  EXPECT_TRUE(ctx.validationEnabled());
  EXPECT_GE(ctx.apiVersion(), VK_API_VERSION_1_2);
  EXPECT_NE(ctx.cmdPushDescriptorSet, nullptr);
  EXPECT_NE(ctx.cmdBeginRendering, nullptr);
  // lavapipe (the CI device) has all of these; a device without them still works, so only
  // check that the flags agree with the extension list.
  const auto& e = ctx.enabledExtensions();
  const bool atomicFloat = std::find(e.begin(), e.end(), VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME) != e.end();
  if (!atomicFloat) {
    EXPECT_FALSE(ctx.hasFloatAtomics());
  }
  if (ctx.info().driver.find("llvmpipe") != std::string::npos) {
    EXPECT_TRUE(ctx.hasFloatAtomics());
    EXPECT_TRUE(ctx.hasImageFloatAtomics());
    EXPECT_FALSE(ctx.hasMultiview());  // see GpuGraphics.MultiviewWritesEveryLayer
    EXPECT_TRUE(ctx.hasShaderOutputLayer());
    EXPECT_TRUE(ctx.hasInt64());
    EXPECT_TRUE(ctx.timestampsSupported());
    EXPECT_EQ(ctx.properties().limits.subPixelPrecisionBits, 8u);
  }
}

TEST(GpuBuffer, WriteReadAndMove) {
  gpu::Context& ctx = ctxShared();
  std::vector<uint32_t> data(1000);
  std::iota(data.begin(), data.end(), 7u);
  gpu::Buffer a(ctx, data.size() * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  a.write(std::span<const uint32_t>(data));
  EXPECT_EQ(a.read<uint32_t>(data.size()), data);
  gpu::Buffer b = std::move(a);
  EXPECT_EQ(a.handle(), VK_NULL_HANDLE);
  EXPECT_EQ(b.size(), data.size() * 4);
  EXPECT_EQ(b.read<uint32_t>(3, 4 * 10), (std::vector<uint32_t>{17, 18, 19}));
  b.zero();
  EXPECT_EQ(b.read<uint32_t>(1, 4 * 999)[0], 0u);
  EXPECT_THROW(b.read<uint32_t>(2, 4 * 999), Error);
  EXPECT_THROW(b.write(data.data(), 8, 4 * 999), Error);
  gpu::Buffer empty(ctx, 0, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  EXPECT_EQ(empty.size(), 0u);
  EXPECT_NE(empty.handle(), VK_NULL_HANDLE);
}

TEST(GpuImage, UploadDownloadRoundTrip) {
  gpu::Context& ctx = ctxShared();
  std::mt19937 rng(5);
  {
    // Odd size, 3 layers, 2 mips: checks row packing, layer order and mip sizes.
    gpu::Image img(ctx, 37, 21, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_SAMPLED_BIT, 3, 2);
    std::vector<uint8_t> mip0(37 * 21 * 3 * 4), mip1(18 * 10 * 3 * 4);
    for (auto& v : mip0) v = uint8_t(rng());
    for (auto& v : mip1) v = uint8_t(rng());
    img.upload(ctx, mip0.data(), mip0.size(), VK_IMAGE_LAYOUT_UNDEFINED, 0);           // -> GENERAL
    img.upload(ctx, mip1.data(), mip1.size(), VK_IMAGE_LAYOUT_GENERAL, 1);
    EXPECT_EQ(img.download(ctx, VK_IMAGE_LAYOUT_GENERAL, 0), mip0);
    EXPECT_EQ(img.download(ctx, VK_IMAGE_LAYOUT_GENERAL, 1), mip1);
    EXPECT_NE(img.viewOf(1, 2, 1), VK_NULL_HANDLE);
    EXPECT_EQ(img.viewOf(1, 2, 1), img.viewOf(1, 2, 1));
    EXPECT_THROW(img.viewOf(2), Error);
    EXPECT_THROW(img.upload(ctx, mip0.data(), mip0.size() - 1, VK_IMAGE_LAYOUT_GENERAL), Error);
  }
  {
    gpu::Image img(ctx, 64, 3, VK_FORMAT_R32_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT);
    std::vector<float> v(64 * 3);
    for (auto& x : v) x = float(rng()) / 1000.0f;
    img.upload(ctx, v.data(), v.size() * 4, VK_IMAGE_LAYOUT_UNDEFINED);
    gpu::Image moved = std::move(img);
    std::vector<uint8_t> back = moved.download(ctx, VK_IMAGE_LAYOUT_GENERAL);
    ASSERT_EQ(back.size(), v.size() * 4);
    EXPECT_EQ(std::memcmp(back.data(), v.data(), back.size()), 0);
  }
  EXPECT_EQ(gpu::formatSize(VK_FORMAT_R16G16B16A16_SFLOAT), 8u);
  EXPECT_EQ(gpu::formatSize(VK_FORMAT_R32G32B32A32_SFLOAT), 16u);
  test::expectNoValidationMessages();
}

TEST(GpuCompute, AddsTwoBuffers) {
  gpu::Context& ctx = ctxShared();
  const uint32_t n = 100003;  // not a multiple of the group size
  std::vector<float> a(n), b(n);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-100, 100);
  for (uint32_t i = 0; i < n; ++i) a[i] = u(rng), b[i] = u(rng);
  gpu::Buffer ba(ctx, n * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT), bb(ctx, n * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT),
      bc(ctx, n * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  ba.write(std::span<const float>(a));
  bb.write(std::span<const float>(b));
  std::fill_n(bc.as<float>(), n, -1.0f);
  gpu::ComputePipeline add(ctx, "gpu_add.comp", {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, 4);
  gpu::Timer timer(ctx, 2);
  ctx.submit([&](VkCommandBuffer cmd) {
    timer.reset(cmd);
    timer.write(cmd, 0);
    add.dispatch(cmd, {gpu::Binding::storage(ba), gpu::Binding::storage(bb), gpu::Binding::storage(bc)}, &n,
                 (n + 63) / 64);
    timer.write(cmd, 1);
  });
  const float* c = bc.as<float>();
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(c[i], a[i] + b[i]) << i;
  const double s = timer.seconds(0, 1);
  EXPECT_GE(s, 0.0);
  EXPECT_LT(s, 10.0);
  if (ctx.timestampsSupported()) {
    EXPECT_GT(s, 0.0);
  }
  // Wrong binding count is a clear error, not a crash.
  EXPECT_THROW(ctx.submit([&](VkCommandBuffer cmd) { add.dispatch(cmd, {gpu::Binding::storage(ba)}, &n, 1); }), Error);
  // A nested submit is refused, not a deadlock; the context still works afterwards.
  EXPECT_THROW(ctx.submit([&](VkCommandBuffer) { ctx.submit([](VkCommandBuffer) {}); }), Error);
  ctx.submit([](VkCommandBuffer) {});
  test::expectNoValidationMessages();
}

TEST(GpuCompute, WritesStorageImage) {
  gpu::Context& ctx = ctxShared();
  const uint32_t w = 45, h = 19;
  gpu::Image img(ctx, w, h, VK_FORMAT_R32_UINT, VK_IMAGE_USAGE_STORAGE_BIT);
  gpu::ComputePipeline fill(ctx, "gpu_fill.comp", {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE}, 12);
  const uint32_t push[3] = {w, h, 1000};
  ctx.submit([&](VkCommandBuffer cmd) {
    gpu::imageBarrier(cmd, img.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL);
    fill.dispatch(cmd, {gpu::Binding::storageImage(img.view())}, push, (w + 7) / 8, (h + 7) / 8);
  });
  std::vector<uint8_t> bytes = img.download(ctx, VK_IMAGE_LAYOUT_GENERAL);
  ASSERT_EQ(bytes.size(), w * h * 4);
  const uint32_t* v = reinterpret_cast<const uint32_t*>(bytes.data());
  for (uint32_t i = 0; i < w * h; ++i) ASSERT_EQ(v[i], 1000 + i);
  test::expectNoValidationMessages();
}

TEST(GpuValidation, CountsMessagesOfAWrongUsage) {
  // A context of its own, so that the shared one stays clean.
  gpu::ContextOptions o;
  o.validation = true;
  auto ctx = gpu::createContext(o);
  EXPECT_EQ(gpu::validationMessageCount(*ctx), 0u);
  {
    // A buffer without STORAGE_BUFFER usage bound as a storage buffer.
    gpu::Buffer wrong(*ctx, 256, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    gpu::Buffer ok(*ctx, 256, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    gpu::ComputePipeline add(*ctx, "gpu_add.comp", {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, 4);
    const uint32_t n = 0;
    // Zero groups: the misuse is recorded and reported, but nothing runs on the bad descriptor.
    ctx->submit([&](VkCommandBuffer cmd) {
      add.dispatch(cmd, {gpu::Binding::storage(wrong), gpu::Binding::storage(ok), gpu::Binding::storage(ok)}, &n, 0);
    });
  }
  EXPECT_GT(gpu::validationMessageCount(*ctx), 0u);
  const std::vector<std::string> msgs = ctx->takeValidationMessages();
  ASSERT_FALSE(msgs.empty());
  bool mentionsUsage = false;
  for (const std::string& m : msgs) mentionsUsage |= m.find("STORAGE_BUFFER") != std::string::npos;
  EXPECT_TRUE(mentionsUsage) << msgs[0];
  EXPECT_TRUE(ctx->takeValidationMessages().empty());
}

TEST(GpuValidation, SinkSeesEachMessageAndErrorsAreCounted) {
  // The CLI prints every message through the sink and exits 3 when errors were reported.
  std::vector<std::pair<bool, std::string>> seen;
  std::mutex m;
  gpu::ContextOptions o;
  o.validation = true;
  o.validationSink = [&](bool error, const std::string& message) {
    std::lock_guard<std::mutex> l(m);
    seen.emplace_back(error, message);
  };
  auto ctx = gpu::createContext(o);
  {
    gpu::Buffer wrong(*ctx, 256, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    gpu::Buffer ok(*ctx, 256, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    gpu::ComputePipeline add(*ctx, "gpu_add.comp", {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, 4);
    const uint32_t n = 0;
    ctx->submit([&](VkCommandBuffer cmd) {
      add.dispatch(cmd, {gpu::Binding::storage(wrong), gpu::Binding::storage(ok), gpu::Binding::storage(ok)}, &n, 0);
    });
  }
  std::lock_guard<std::mutex> l(m);
  EXPECT_EQ(seen.size(), gpu::validationMessageCount(*ctx));
  size_t errors = 0;
  for (const auto& [error, message] : seen) errors += error;
  EXPECT_GT(errors, 0u);
  EXPECT_EQ(errors, gpu::validationErrorCount(*ctx));
  ctx->takeValidationMessages();
}

TEST(GpuTimer, DurationsAreNonNegative) {
  gpu::Context& ctx = ctxShared();
  gpu::Timer timer(ctx, 4);
  gpu::Buffer buf(ctx, 1 << 20, VK_BUFFER_USAGE_TRANSFER_DST_BIT);
  ctx.submit([&](VkCommandBuffer cmd) {
    timer.reset(cmd);
    timer.write(cmd, 0);
    vkCmdFillBuffer(cmd, buf.handle(), 0, VK_WHOLE_SIZE, 0x01020304u);
    timer.write(cmd, 1);
    timer.write(cmd, 2);
  });
  EXPECT_GE(timer.seconds(0, 1), 0.0);
  EXPECT_GE(timer.seconds(1, 2), 0.0);
  EXPECT_GE(timer.seconds(0, 2), timer.seconds(0, 1));
  EXPECT_EQ(buf.read<uint32_t>(1, 4000)[0], 0x01020304u);
  EXPECT_THROW(timer.seconds(0, 9), Error);
  test::expectNoValidationMessages();
}

namespace {

struct Vertex { float x, y, z, r, g, b, a; };

gpu::GraphicsDesc drawDesc(VkFormat colour, VkFormat depth, bool blend, uint32_t viewMask) {
  gpu::GraphicsDesc d;
  d.vertex = "gpu_draw.vert";
  d.fragment = "gpu_draw.frag";
  d.vertexBindings = {{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX}};
  d.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 12}};
  d.colorFormats = {colour};
  d.blendAdd = {blend};
  d.depthFormat = depth;
  d.viewMask = viewMask;
  return d;
}

// Two triangles covering the whole viewport at depth z with one colour.
std::vector<Vertex> fullScreen(float z, float r, float g, float b, float a) {
  std::vector<Vertex> v;
  for (auto [x, y] : {std::pair{-1.f, -1.f}, {3.f, -1.f}, {-1.f, 3.f}}) v.push_back({x, y, z, r, g, b, a});
  return v;
}

}  // namespace

TEST(GpuGraphics, DepthTestAndAdditiveBlending) {
  gpu::Context& ctx = ctxShared();
  const uint32_t w = 24, h = 16;
  gpu::Image colour(ctx, w, h, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT);
  gpu::Image depth(ctx, w, h, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT);
  gpu::GraphicsPipeline depthPipe(ctx, drawDesc(VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_D32_SFLOAT, false, 0));
  gpu::GraphicsDesc add = drawDesc(VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_D32_SFLOAT, true, 0);
  add.depthTest = add.depthWrite = false;
  gpu::GraphicsPipeline addPipe(ctx, add);
  std::vector<Vertex> verts = fullScreen(0.5f, 1, 0, 0, 1);          // near, red
  for (const Vertex& v : fullScreen(0.7f, 0, 1, 0, 1)) verts.push_back(v);   // far, green: hidden
  for (const Vertex& v : fullScreen(0.0f, 0.25f, 0.5f, 0, 0)) verts.push_back(v);  // added twice
  gpu::Buffer vb(ctx, verts.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  vb.write(verts.data(), verts.size() * sizeof(Vertex));
  ctx.submit([&](VkCommandBuffer cmd) {
    gpu::imageBarrier(cmd, colour.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    gpu::imageBarrier(cmd, depth.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
                      VK_IMAGE_ASPECT_DEPTH_BIT);
    gpu::RenderTarget rt;
    rt.colors = {colour.view()};
    rt.clearColors = {VkClearValue{{{0, 0, 0, 0}}}};
    rt.depth = depth.view();
    rt.width = w;
    rt.height = h;
    gpu::beginRendering(ctx, cmd, rt);
    VkDeviceSize offset = 0;
    VkBuffer b = vb.handle();
    vkCmdBindVertexBuffers(cmd, 0, 1, &b, &offset);
    depthPipe.bind(cmd, {}, w, h);
    vkCmdDraw(cmd, 6, 1, 0, 0);
    addPipe.bind(cmd, {}, w, h);
    vkCmdDraw(cmd, 3, 1, 6, 0);
    vkCmdDraw(cmd, 3, 1, 6, 0);
    gpu::endRendering(ctx, cmd);
  });
  std::vector<uint8_t> bytes = colour.download(ctx, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
  const float* px = reinterpret_cast<const float*>(bytes.data());
  for (uint32_t i = 0; i < w * h; ++i) {
    ASSERT_EQ(px[4 * i + 0], 1.5f) << i;
    ASSERT_EQ(px[4 * i + 1], 1.0f) << i;
    ASSERT_EQ(px[4 * i + 2], 0.0f) << i;
    ASSERT_EQ(px[4 * i + 3], 1.0f) << i;
  }
  std::vector<uint8_t> d = depth.download(ctx, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
  EXPECT_EQ(reinterpret_cast<const float*>(d.data())[5], 0.5f);
  test::expectNoValidationMessages();
}

// Renders a full-screen triangle into a 3-layer R32_SFLOAT image, either with multiview
// (viewMask 0b111, colour + gl_ViewIndex) or layered (3 instances, gl_Layer = instance).
static std::vector<float> drawLayers(gpu::Context& ctx, bool multiview) {
  const uint32_t w = 8, h = 8, layers = 3;
  gpu::Image colour(ctx, w, h, VK_FORMAT_R32_SFLOAT, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT, layers);
  gpu::GraphicsDesc desc = drawDesc(VK_FORMAT_R32_SFLOAT, VK_FORMAT_UNDEFINED, false, multiview ? 0b111 : 0);
  if (!multiview) desc.vertex = "gpu_layer.vert";
  gpu::GraphicsPipeline pipe(ctx, desc);
  std::vector<Vertex> verts = fullScreen(0.5f, 10, 0, 0, 1);
  gpu::Buffer vb(ctx, verts.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  vb.write(verts.data(), verts.size() * sizeof(Vertex));
  ctx.submit([&](VkCommandBuffer cmd) {
    gpu::imageBarrier(cmd, colour.handle(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    gpu::RenderTarget rt;
    rt.colors = {colour.view()};
    rt.clearColors = {VkClearValue{{{-1, 0, 0, 0}}}};
    rt.width = w;
    rt.height = h;
    rt.layerCount = layers;
    rt.viewMask = multiview ? 0b111 : 0;
    gpu::beginRendering(ctx, cmd, rt);
    VkDeviceSize offset = 0;
    VkBuffer b = vb.handle();
    vkCmdBindVertexBuffers(cmd, 0, 1, &b, &offset);
    pipe.bind(cmd, {}, w, h);
    vkCmdDraw(cmd, 3, multiview ? 1 : layers, 0, 0);
    gpu::endRendering(ctx, cmd);
  });
  std::vector<uint8_t> bytes = colour.download(ctx, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
  std::vector<float> px(bytes.size() / 4);
  std::memcpy(px.data(), bytes.data(), bytes.size());
  return px;
}

static void expectLayers(const std::vector<float>& px, const char* what) {
  const size_t perLayer = px.size() / 3;
  for (size_t l = 0; l < 3; ++l)
    for (size_t i = 0; i < perLayer; ++i)
      ASSERT_EQ(px[l * perLayer + i], 10.0f + float(l)) << what << ": layer " << l << " texel " << i;
}

TEST(GpuGraphics, LayeredRenderingWritesEveryLayer) {
  gpu::Context& ctx = ctxShared();
  if (!ctx.hasShaderOutputLayer()) GTEST_SKIP() << "no shaderOutputLayer on " << ctx.info().name;
  expectLayers(drawLayers(ctx, false), "layered");
  test::expectNoValidationMessages();
}

TEST(GpuGraphics, MultiviewWritesEveryLayer) {
  gpu::Context& ctx = ctxShared();
  // hasMultiview() is false on lavapipe: Mesa 22.3 sends every view to layer 0 with dynamic
  // rendering (measured), so callers fall back to layered rendering there.
  if (!ctx.hasMultiview()) GTEST_SKIP() << "multiview not usable on " << ctx.info().name;
  expectLayers(drawLayers(ctx, true), "multiview");
  test::expectNoValidationMessages();
}

TEST(GpuSampler, NearestAndLinearFiltering) {
  gpu::Context& ctx = ctxShared();
  // 2x1 texture: texel 0 = 0, texel 1 = 1 (RGBA32F).
  gpu::Image tex(ctx, 2, 1, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT);
  const float texels[8] = {0, 0, 0, 0, 1, 2, 3, 4};
  tex.upload(ctx, texels, sizeof texels, VK_IMAGE_LAYOUT_UNDEFINED);  // -> GENERAL
  ctx.submit([&](VkCommandBuffer cmd) {
    gpu::imageBarrier(cmd, tex.handle(), VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  });
  gpu::Sampler nearest(ctx, false, false), linear(ctx, true, false);
  const std::vector<glm::vec2> uv{{0.25f, 0.5f}, {0.75f, 0.5f}, {0.5f, 0.5f}};
  gpu::Buffer uvBuf(ctx, uv.size() * sizeof(glm::vec2), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  uvBuf.write(std::span<const glm::vec2>(uv));
  gpu::Buffer outN(ctx, uv.size() * 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT),
      outL(ctx, uv.size() * 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  gpu::ComputePipeline sample(ctx, "gpu_sample.comp",
                              {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                               VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                              4);
  const uint32_t n = uint32_t(uv.size());
  ctx.submit([&](VkCommandBuffer cmd) {
    sample.dispatch(cmd, {gpu::Binding::sampled(tex.view(), nearest.handle()), gpu::Binding::storage(uvBuf),
                          gpu::Binding::storage(outN)}, &n, 1);
    sample.dispatch(cmd, {gpu::Binding::sampled(tex.view(), linear.handle()), gpu::Binding::storage(uvBuf),
                          gpu::Binding::storage(outL)}, &n, 1);
  });
  const float* a = outN.as<float>();
  const float* b = outL.as<float>();
  EXPECT_EQ(a[0], 0.0f);
  EXPECT_EQ(a[4 + 3], 4.0f);
  EXPECT_EQ(b[0], 0.0f);
  EXPECT_EQ(b[4 + 1], 2.0f);
  EXPECT_NEAR(b[8 + 3], 2.0f, 1e-3);  // halfway between texel centres
  test::expectNoValidationMessages();
}

TEST(GpuValidation, MissingLayerIsAClearError) {
  // The loader looks for explicit layers only under VK_LAYER_PATH when it is set: point it at an
  // empty directory, so validation cannot load.
  const char* old = std::getenv("VK_LAYER_PATH");
  const std::string saved = old ? old : "";
  const std::string empty = test::tempDir();
  ::setenv("VK_LAYER_PATH", empty.c_str(), 1);
  gpu::ContextOptions o;
  o.validation = true;
  try {
    gpu::createContext(o);
    ADD_FAILURE() << "validation requested without the layer, and no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::System);
    EXPECT_NE(std::string(e.what()).find("VK_LAYER_KHRONOS_validation"), std::string::npos) << e.what();
  }
  if (old) ::setenv("VK_LAYER_PATH", saved.c_str(), 1);
  else ::unsetenv("VK_LAYER_PATH");
  auto ok = gpu::createContext(o);  // and with the layer back, it works
  EXPECT_TRUE(ok->validationEnabled());
}
