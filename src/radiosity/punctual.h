// Direct irradiance from punctual lights (point, spot, directional) with one Embree shadow ray
// each: shared by the element solve and the lightmap's per-texel final gather, so both use the
// same units and falloff (docs/LIGHTS.md).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/scene.h"
#include "radiosity/internal.h"

namespace radatlas::rad {

/// Direct irradiance from the punctual lights of each group at a point with normal n.
struct Punctual {
  const Scene& scene;
  const RayScene& rays;
  const std::vector<int>& lightGroup;   // per light: group index, or -1 (dark)
  size_t groups;
  float eps;

  // visible/blocked: bit (light % 64) set when that light would light the point and is
  // visible / occluded there.
  void at(glm::vec3 p, glm::vec3 n, glm::vec3* out, uint64_t* visible = nullptr, uint64_t* blocked = nullptr) const {
    for (size_t g = 0; g < groups; ++g) out[g] = glm::vec3(0);
    auto mark = [&](size_t li, bool vis) {
      uint64_t* m = vis ? visible : blocked;
      if (m) *m |= uint64_t(1) << (li % 64);
    };
    const glm::vec3 o = p + eps * n;
    for (size_t li = 0; li < scene.lights.size(); ++li) {
      if (lightGroup[li] < 0) continue;
      const Light& l = scene.lights[li];
      glm::vec3 H(0);
      if (l.type == Light::Type::Directional) {
        const glm::vec3 w = -glm::normalize(l.direction);
        const float c = glm::dot(n, w);
        if (c <= 0) continue;
        const bool occ = rays.occluded(o, w, 0.0f, 1e30f);
        mark(li, !occ);
        if (occ) continue;
        H = l.color * (l.intensity * c);
      } else {
        const glm::vec3 L = l.position - p;
        const float d = glm::length(L);
        if (!(d > 0)) continue;
        const glm::vec3 w = L / d;
        const float c = glm::dot(n, w);
        if (c <= 0) continue;
        float att = 1.0f / (d * d);
        if (l.range > 0) {   // glTF KHR_lights_punctual's smooth range window
          const float q = d / l.range;
          const float win = std::clamp(1.0f - q * q * q * q, 0.0f, 1.0f);
          att *= win * win;
        }
        if (l.type == Light::Type::Spot) {
          const float cd = glm::dot(glm::normalize(l.direction), -w);
          const float co = std::cos(l.outerConeAngle), ci = std::cos(l.innerConeAngle);
          const float scale = 1.0f / std::max(1e-3f, ci - co);
          const float t = std::clamp((cd - co) * scale, 0.0f, 1.0f);
          att *= t * t;
        }
        if (att <= 0) continue;
        const glm::vec3 o2 = p + eps * n;
        const bool occ =
            rays.occluded(o2, glm::normalize(l.position - o2), 0.0f, glm::length(l.position - o2) * (1.0f - 1e-5f));
        mark(li, !occ);
        if (occ) continue;
        H = l.color * (l.intensity * c * att);
      }
      out[lightGroup[li]] += H;
    }
  }
};

}  // namespace radatlas::rad
