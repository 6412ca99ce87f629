// Preview renderer: a lit quad with known lightmap values gives known pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include "radatlas/render.h"
#include "support/test_support.h"

using namespace radatlas;

namespace {

uint8_t srgb8(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
  return uint8_t(std::lround(s * 255.0f));
}

Lightmap constantLightmap(const std::string& group, uint32_t w, uint32_t h, glm::vec3 value) {
  Lightmap lm;
  lm.group = group;
  LightmapLevel l;
  l.width = w;
  l.height = h;
  l.texels.assign(size_t(w) * h, glm::vec4(value, 1.0f));
  lm.levels.push_back(l);
  buildPushPullMips(lm);
  return lm;
}

// A unit quad in the plane z = 0 facing +z, material 0, lightmap UVs spanning the whole map,
// seen by a camera on +z with the quad filling the middle of the image.
RenderInput quadScene(glm::vec3 albedo, glm::vec3 emission) {
  RenderInput in;
  Object o;
  o.name = "quad";
  o.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  o.triangles = {{0, 1, 2}, {0, 2, 3}};
  o.triangleMaterial = {0, 0};
  o.cornerUVs = {{0, 1}, {1, 1}, {1, 0}, {0, 1}, {1, 0}, {0, 0}};
  in.scene.objects.push_back(o);
  Material m;
  m.albedo = albedo;
  m.emission = emission;
  in.scene.materials.push_back(m);
  in.lightmapUVs = {{{0.05f, 0.95f}, {0.95f, 0.95f}, {0.95f, 0.05f}, {0.05f, 0.95f}, {0.95f, 0.05f}, {0.05f, 0.05f}}};
  return in;
}

RenderOptions frontCamera() {
  RenderOptions o;
  o.width = 64;
  o.height = 48;
  o.camera.eye = {0, 0, 4};
  o.camera.target = {0, 0, 0};
  o.camera.up = {0, 1, 0};
  o.camera.verticalFovDegrees = 45;
  return o;
}

glm::u8vec4 pixel(const std::vector<uint8_t>& px, uint32_t w, uint32_t x, uint32_t y) {
  const uint8_t* p = &px[(size_t(y) * w + x) * 4];
  return {p[0], p[1], p[2], p[3]};
}

}  // namespace

TEST(Render, LitQuadGivesExpectedPixels) {
  RenderInput in = quadScene({0.5f, 0.25f, 1.0f}, {0.0f, 0.0f, 0.0f});
  in.lightmaps.push_back(constantLightmap("default", 16, 16, {0.4f, 0.8f, 0.3f}));
  RenderOptions o = frontCamera();
  o.exposure = 1.5f;
  std::vector<uint8_t> px = renderPreview(test::gpu(), in, o);
  ASSERT_EQ(px.size(), 64u * 48 * 4);
  glm::u8vec4 c = pixel(px, 64, 32, 24);
  EXPECT_NEAR(c.x, srgb8(0.5f * 0.4f * 1.5f), 1);
  EXPECT_NEAR(c.y, srgb8(0.25f * 0.8f * 1.5f), 1);
  EXPECT_NEAR(c.z, srgb8(1.0f * 0.3f * 1.5f), 1);
  EXPECT_EQ(c.w, 255);
  // The quad spans 2 of the 2*4*tan(22.5 deg) = 3.31 units of the view height: the corners of the
  // image are background.
  EXPECT_EQ(pixel(px, 64, 0, 0), glm::u8vec4(0, 0, 0, 0));
  EXPECT_EQ(pixel(px, 64, 63, 47), glm::u8vec4(0, 0, 0, 0));
  // Rows 24 +- 14 are inside (2 / 3.31 * 48 = 29 rows tall).
  EXPECT_EQ(pixel(px, 64, 32, 11).w, 255);
  EXPECT_EQ(pixel(px, 64, 32, 37).w, 255);
  EXPECT_EQ(pixel(px, 64, 32, 7).w, 0);
  test::expectNoValidationMessages();
}

TEST(Render, DecalATenthOfAMillimetreAboveItsPanelIsDrawnWhole) {
  // A decal 1e-4 over a panel, as CAD exports badges, seen from 1.4 units in a scene 10 units
  // across: the preview's depth (near plane far / 1e4, the usual 0-at-near mapping) resolved
  // about 1e-4 there and drew the two in stripes (z-fighting, found rendering a car's hood
  // decal); reversed float depth resolves far less than that at any distance.
  RenderInput in;
  auto quad = [&](const char* name, float half, float y, uint32_t material) {
    Object o;
    o.name = name;
    o.positions = {{-half, y, half}, {half, y, half}, {half, y, -half}, {-half, y, -half}};
    o.triangles = {{0, 1, 2}, {0, 2, 3}};
    o.triangleMaterial = {material, material};
    in.scene.objects.push_back(o);
    in.lightmapUVs.push_back({{0.1f, 0.1f}, {0.9f, 0.1f}, {0.9f, 0.9f}, {0.1f, 0.1f}, {0.9f, 0.9f}, {0.1f, 0.9f}});
  };
  quad("panel", 5.0f, 0.0f, 0);
  quad("decal", 0.5f, 1e-4f, 1);
  Material panel, decal;
  panel.albedo = glm::vec3(0.1f);
  decal.albedo = glm::vec3(0.8f);
  in.scene.materials = {panel, decal};
  in.lightmaps.push_back(constantLightmap("default", 16, 16, glm::vec3(1.0f)));
  RenderOptions o;
  o.width = o.height = 64;
  o.camera.eye = {0, 1.4f, 0.3f};
  o.camera.target = {0, 0, 0};
  o.camera.up = {0, 1, 0};
  o.camera.verticalFovDegrees = 20;
  const std::vector<uint8_t> px = renderPreview(test::gpu(), in, o);
  int panelPixels = 0;
  for (uint32_t y = 16; y < 48; ++y)
    for (uint32_t x = 16; x < 48; ++x) panelPixels += pixel(px, 64, x, y).x != srgb8(0.8f);
  EXPECT_EQ(panelPixels, 0) << "pixels of the decal's middle that show the panel";
  test::expectNoValidationMessages();
}

TEST(Render, GroupsMixByWeightAndEmissionAdds) {
  RenderInput in = quadScene({0.5f, 0.5f, 0.5f}, {0.1f, 0.0f, 0.0f});
  in.lightmaps.push_back(constantLightmap("sun", 8, 8, {0.2f, 0.2f, 0.2f}));
  in.lightmaps.push_back(constantLightmap("lamp", 8, 8, {0.0f, 0.4f, 0.1f}));
  RenderOptions o = frontCamera();
  o.weights = {{"sun", 2.0f}, {"lamp", 0.5f}};
  glm::u8vec4 c = pixel(renderPreview(test::gpu(), in, o), 64, 32, 24);
  EXPECT_NEAR(c.x, srgb8(0.5f * (2 * 0.2f) + 0.1f), 1);
  EXPECT_NEAR(c.y, srgb8(0.5f * (2 * 0.2f + 0.5f * 0.4f)), 1);
  EXPECT_NEAR(c.z, srgb8(0.5f * (2 * 0.2f + 0.5f * 0.1f)), 1);
  o.weights = {{"nosuchgroup", 1.0f}};
  EXPECT_THROW(renderPreview(test::gpu(), in, o), Error);
  test::expectNoValidationMessages();
}

TEST(Render, LightmapGradientIsSampledAtLightmapUVs) {
  // Left half of the lightmap dark, right half bright: the left and right of the quad follow.
  RenderInput in = quadScene({1, 1, 1}, {0, 0, 0});
  Lightmap lm = constantLightmap("default", 32, 32, glm::vec3(0.1f));
  for (uint32_t j = 0; j < 32; ++j)
    for (uint32_t i = 16; i < 32; ++i) lm.levels[0].texels[j * 32 + i] = glm::vec4(0.6f, 0.6f, 0.6f, 1);
  buildPushPullMips(lm);
  in.lightmaps.push_back(lm);
  RenderOptions o = frontCamera();
  std::vector<uint8_t> px = renderPreview(test::gpu(), in, o);
  EXPECT_NEAR(pixel(px, 64, 22, 24).x, srgb8(0.1f), 1);
  EXPECT_NEAR(pixel(px, 64, 42, 24).x, srgb8(0.6f), 1);
  test::expectNoValidationMessages();
}

TEST(Render, VertexModeAndAlbedoTexture) {
  RenderInput in = quadScene({1, 1, 1}, {0, 0, 0});
  // 2x2 sRGB texture, every texel (128, 64, 255): the quad shows albedo = decode(texel).
  std::vector<uint8_t> tex = {128, 64, 255, 255, 128, 64, 255, 255, 128, 64, 255, 255, 128, 64, 255, 255};
  std::vector<uint8_t> png;
  stbi_write_png_to_func([](void* c, void* d, int n) {
    auto* v = static_cast<std::vector<uint8_t>*>(c);
    v->insert(v->end(), (uint8_t*)d, (uint8_t*)d + n);
  }, &png, 2, 2, 4, tex.data(), 8);
  Texture t;
  t.encoded = png;
  t.mimeType = "image/png";
  in.scene.textures.push_back(t);
  in.scene.materials[0].albedoTexture = 0;
  in.vertexColors = {{std::vector<glm::vec3>(6, glm::vec3(0.5f))}};
  in.lightmaps.clear();
  RenderOptions o = frontCamera();
  o.mode = RenderOptions::Mode::Vertex;
  glm::u8vec4 c = pixel(renderPreview(test::gpu(), in, o), 64, 32, 24);
  auto lin = [](float s) { s /= 255.0f; return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f); };
  EXPECT_NEAR(c.x, srgb8(lin(128) * 0.5f), 1);
  EXPECT_NEAR(c.y, srgb8(lin(64) * 0.5f), 1);
  EXPECT_NEAR(c.z, srgb8(lin(255) * 0.5f), 1);
  // Lightmap mode without lightmaps is an error, not a crash.
  o.mode = RenderOptions::Mode::Lightmap;
  EXPECT_THROW(renderPreview(test::gpu(), in, o), Error);
  test::expectNoValidationMessages();
}

TEST(Render, WritePngRoundTrips) {
  std::string dir = test::tempDir();
  std::vector<uint8_t> px(4 * 3 * 4);
  for (size_t i = 0; i < px.size(); ++i) px[i] = uint8_t(i * 7);
  writePng(dir + "/a.png", 4, 3, px);
  int w, h, n;
  unsigned char* back = stbi_load((dir + "/a.png").c_str(), &w, &h, &n, 4);
  ASSERT_NE(back, nullptr);
  EXPECT_EQ(w, 4);
  EXPECT_EQ(h, 3);
  EXPECT_EQ(std::vector<uint8_t>(back, back + px.size()), px);
  stbi_image_free(back);
  EXPECT_THROW(writePng(dir + "/b.png", 4, 4, px), Error);
}
