// The diffuse reflectance the solver and the final gather bounce light with: the material's
// colour times the mean of its base-colour texture (decoded as sRGB, averaged in linear RGB).
// Without the texture a glTF material whose baseColorFactor is white (the default, and what
// exporters write beside a texture) reflected as albedo 1 whatever its texture showed.
#include <cmath>
#include <fstream>
#include <iterator>

#include <stb/stb_image.h>

#include "radiosity/internal.h"

namespace radatlas::rad {

namespace {

std::vector<uint8_t> textureBytes(const Texture& t) {
  if (!t.encoded.empty()) return t.encoded;
  if (t.uri.empty()) return {};
  std::ifstream f(t.uri, std::ios::binary);
  if (!f) return {};
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

}  // namespace

std::vector<glm::vec3> textureMeans(const Scene& scene) {
  float lut[256];
  for (int i = 0; i < 256; ++i) {
    const float c = float(i) / 255.0f;
    lut[i] = c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
  }
  std::vector<glm::vec3> mean(scene.textures.size(), glm::vec3(-1.0f));
  std::vector<uint8_t> needed(scene.textures.size(), 0);
  for (const Material& m : scene.materials)
    if (m.albedoTexture >= 0 && size_t(m.albedoTexture) < needed.size()) needed[size_t(m.albedoTexture)] = 1;
  for (size_t i = 0; i < scene.textures.size(); ++i) {
    if (!needed[i]) continue;
    const std::vector<uint8_t> bytes = textureBytes(scene.textures[i]);
    if (bytes.empty()) continue;
    int w = 0, h = 0, n = 0;
    unsigned char* px = stbi_load_from_memory(bytes.data(), int(bytes.size()), &w, &h, &n, 4);
    if (!px) continue;
    if (w > 0 && h > 0) {
      glm::dvec3 s(0);
      const size_t count = size_t(w) * size_t(h);
      for (size_t k = 0; k < count; ++k) s += glm::dvec3(lut[px[4 * k]], lut[px[4 * k + 1]], lut[px[4 * k + 2]]);
      mean[i] = glm::vec3(s / double(count));
    }
    stbi_image_free(px);
  }
  return mean;
}

std::vector<glm::vec3> reflectance(const Scene& scene, const std::vector<glm::vec3>& means) {
  std::vector<glm::vec3> rho(scene.materials.size());
  for (size_t m = 0; m < scene.materials.size(); ++m) {
    const Material& mat = scene.materials[m];
    glm::vec3 a = mat.albedo;
    const int t = mat.albedoTexture;
    if (t >= 0 && size_t(t) < means.size() && means[size_t(t)].x >= 0.0f) a *= means[size_t(t)];
    rho[m] = glm::clamp(a, 0.0f, 1.0f);
  }
  return rho;
}

}  // namespace radatlas::rad
