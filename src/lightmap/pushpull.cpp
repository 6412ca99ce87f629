// Push-pull mip chains (Sander, Snyder, Gortler, Hoppe 2001, "Texture mapping progressive
// meshes", section 5): coarser levels average only defined texels, then undefined texels are
// filled from coarser levels, so that no mip level (and no bilinear tap) reads texels that no
// chart covers.
#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "radatlas/lightmap.h"

namespace radatlas {

namespace {

// Child range of coarse index i along one axis: ROUND_DOWN levels drop the last odd row/column,
// so the last coarse texel takes it too (every fine texel has exactly one parent).
inline void childRange(uint32_t i, uint32_t coarse, uint32_t fine, uint32_t& b, uint32_t& e) {
  b = std::min(2 * i, fine - 1);
  e = (i + 1 == coarse) ? fine : std::min(2 * i + 2, fine);
}

// Bilinear read of `level` at continuous texel coordinates (x, y) (texel centres at +0.5),
// clamped to the edge, as a sampler with CLAMP_TO_EDGE would.
glm::vec3 bilinear(const LightmapLevel& l, float x, float y) {
  float fx = x - 0.5f, fy = y - 0.5f;
  float x0f = std::floor(fx), y0f = std::floor(fy);
  float tx = fx - x0f, ty = fy - y0f;
  auto cl = [](int v, uint32_t n) { return uint32_t(std::clamp(v, 0, int(n) - 1)); };
  uint32_t x0 = cl(int(x0f), l.width), x1 = cl(int(x0f) + 1, l.width);
  uint32_t y0 = cl(int(y0f), l.height), y1 = cl(int(y0f) + 1, l.height);
  auto at = [&](uint32_t i, uint32_t j) { return glm::vec3(l.texels[size_t(j) * l.width + i]); };
  return (at(x0, y0) * (1 - tx) + at(x1, y0) * tx) * (1 - ty) + (at(x0, y1) * (1 - tx) + at(x1, y1) * tx) * ty;
}

}  // namespace

void buildPushPullMips(Lightmap& lm, const std::vector<uint8_t>& definedIn, bool mipmaps) {
  if (lm.levels.empty()) throw Error("buildPushPullMips: lightmap '" + lm.group + "' has no level 0");
  lm.levels.resize(1);
  LightmapLevel& base = lm.levels[0];
  const size_t n0 = size_t(base.width) * base.height;
  if (base.width == 0 || base.height == 0 || base.texels.size() != n0)
    throw Error("buildPushPullMips: level 0 of '" + lm.group + "' has inconsistent size");
  if (!definedIn.empty() && definedIn.size() != n0)
    throw Error("buildPushPullMips: defined mask size does not match level 0");

  // Level chain sizes (ROUND_DOWN), and per level the "defined" flags.
  std::vector<std::vector<uint8_t>> defined(1);
  defined[0].resize(n0);
  for (size_t t = 0; t < n0; ++t) {
    glm::vec4& v = base.texels[t];
    bool finite = std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w);
    if (!finite) v = glm::vec4(0.0f);  // never propagate NaN/Inf from a bad input
    v.w = std::clamp(v.w, 0.0f, 1.0f);
    defined[0][t] = (v.w > 0.0f || (!definedIn.empty() && definedIn[t])) ? 1 : 0;
  }

  // Push: every level from its finer neighbour, weights = coverage only. Dilated texels of level 0
  // (defined but alpha 0) have no weight: the coarse levels see the charts' own texels.
  // Level 0 moves into the chain and back (a copy of a 4096^2 level was a second in itself).
  std::vector<LightmapLevel> chain;
  chain.push_back(std::move(base));
  std::vector<std::vector<uint8_t>> weightDefined(1);
  while (chain.back().width > 1 || chain.back().height > 1) {
    const LightmapLevel& f = chain.back();
    LightmapLevel c;
    c.width = std::max(1u, f.width / 2);
    c.height = std::max(1u, f.height / 2);
    c.texels.assign(size_t(c.width) * c.height, glm::vec4(0.0f));
    std::vector<uint8_t> def(c.texels.size(), 0);
    // Rows in parallel: each writes its own texels.
    parallelFor(c.height, 0, [&](size_t row) {
      const uint32_t j = uint32_t(row);
      uint32_t jb, je;
      childRange(j, c.height, f.height, jb, je);
      for (uint32_t i = 0; i < c.width; ++i) {
        uint32_t ib, ie;
        childRange(i, c.width, f.width, ib, ie);
        // Double accumulation in a fixed order: deterministic and free of float drift.
        double r = 0, g = 0, b = 0, w = 0;
        uint32_t count = 0;
        for (uint32_t y = jb; y < je; ++y)
          for (uint32_t x = ib; x < ie; ++x) {
            const glm::vec4& v = f.texels[size_t(y) * f.width + x];
            r += double(v.x) * v.w; g += double(v.y) * v.w; b += double(v.z) * v.w; w += v.w;
            ++count;
          }
        glm::vec4& out = c.texels[size_t(j) * c.width + i];
        if (w > 0) {
          out = glm::vec4(float(r / w), float(g / w), float(b / w), float(w / count));
          def[size_t(j) * c.width + i] = 1;
        }
      }
    });
    chain.push_back(std::move(c));
    weightDefined.push_back(std::move(def));
  }

  // Pull: coarsest first; an undefined texel takes the bilinear value of its (already filled)
  // parent level at its centre. The 1x1 level is undefined only when nothing is covered.
  bool anything = !weightDefined.back().empty() && weightDefined.back()[0];
  if (!anything) {
    for (size_t t = 0; t < n0; ++t)
      if (!defined[0][t]) chain[0].texels[t] = glm::vec4(0.0f);
    for (size_t k = 1; k < chain.size(); ++k)
      for (glm::vec4& v : chain[k].texels) v = glm::vec4(0.0f);
  } else {
    for (size_t k = chain.size() - 1; k-- > 0;) {
      LightmapLevel& f = chain[k];
      const LightmapLevel& c = chain[k + 1];
      const std::vector<uint8_t>& def = k == 0 ? defined[0] : weightDefined[k];
      float sx = float(c.width) / float(f.width), sy = float(c.height) / float(f.height);
      parallelFor(f.height, 0, [&](size_t row) {
        const uint32_t j = uint32_t(row);
        for (uint32_t i = 0; i < f.width; ++i) {
          size_t t = size_t(j) * f.width + i;
          if (def[t]) continue;
          glm::vec3 v = bilinear(c, (float(i) + 0.5f) * sx, (float(j) + 0.5f) * sy);
          f.texels[t] = glm::vec4(v, f.texels[t].w);  // alpha stays the coverage (0 here)
        }
      });
    }
  }
  base = std::move(chain[0]);
  if (mipmaps)
    for (size_t k = 1; k < chain.size(); ++k) lm.levels.push_back(std::move(chain[k]));
}

}  // namespace radatlas
