// Weighted sums of light groups' lightmaps and the range of a lightmap: what a viewer that shows
// one image (MOZ_lightmap) needs, and the scale an 8-bit image must carry to keep the range.
#include <algorithm>
#include <cmath>

#include "radatlas/lightmap.h"

namespace radatlas {

Lightmap mixLightmaps(const std::vector<Lightmap>& lightmaps, const std::vector<float>& weights) {
  if (lightmaps.empty()) throw Error("mixLightmaps: no lightmaps");
  if (!weights.empty() && weights.size() != lightmaps.size())
    throw Error("mixLightmaps: " + std::to_string(weights.size()) + " weights for " + std::to_string(lightmaps.size()) +
                " lightmaps");
  for (float w : weights)
    if (!std::isfinite(w)) throw Error("mixLightmaps: a weight is not finite");
  const Lightmap& first = lightmaps[0];
  for (const Lightmap& lm : lightmaps) {
    if (lm.page != first.page || lm.levels.size() != first.levels.size())
      throw Error("mixLightmaps: lightmap '" + lm.group + "' differs from '" + first.group + "' in page or mip count");
    for (size_t k = 0; k < lm.levels.size(); ++k)
      if (lm.levels[k].width != first.levels[k].width || lm.levels[k].height != first.levels[k].height ||
          lm.levels[k].texels.size() != first.levels[k].texels.size())
        throw Error("mixLightmaps: lightmap '" + lm.group + "' level " + std::to_string(k) + " differs in size");
  }
  Lightmap out;
  out.page = first.page;
  out.levels = first.levels;
  // rgb: the weighted sum, in group order (a fixed order of float sums: deterministic); alpha: the
  // coverage, the same in every group (one atlas).
  for (size_t k = 0; k < out.levels.size(); ++k)
    for (size_t t = 0; t < out.levels[k].texels.size(); ++t) {
      glm::vec3 sum(0.0f);
      for (size_t g = 0; g < lightmaps.size(); ++g)
        sum += (weights.empty() ? 1.0f : weights[g]) * glm::vec3(lightmaps[g].levels[k].texels[t]);
      out.levels[k].texels[t] = glm::vec4(sum, first.levels[k].texels[t].w);
    }
  return out;
}

float lightmapMaxValue(const Lightmap& lightmap) {
  float m = 0.0f;
  if (lightmap.levels.empty()) return m;
  for (const glm::vec4& v : lightmap.levels[0].texels)
    for (int c = 0; c < 3; ++c)
      if (std::isfinite(v[c])) m = std::max(m, v[c]);
  return m;
}

}  // namespace radatlas
