// Direct irradiance from punctual lights (point, spot, directional) with Embree shadow rays:
// shared by the element solve and the lightmap's per-texel final gather, so both use the same
// units and falloff (docs/LIGHTS.md).
//
// Few lights (at most exactLights lit ones) are evaluated exactly, one shadow ray each. Many
// lights would cost one ray per light per point (10,000 lights on the Cornell box took 222 s), so
// beyond that a point evaluates exactly only the lights whose unshadowed contribution is at least
// 1 / lightSamples of the total there, and estimates the rest with lightSamples stratified picks
// proportional to their unshadowed contribution (each pick's visible contribution divided by its
// probability: unbiased; without occluders the estimate of the luminance is exact). The picks are
// seeded by the point's own coordinates, so the result does not depend on threads or order.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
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
  uint32_t exactLights = 64;            // RadiosityOptions / GatherOptions::exactLights
  uint32_t lightSamples = 32;           // RadiosityOptions / GatherOptions::lightSamples

  // Unshadowed irradiance H of light li at (p, n) and the shadow ray that decides whether it
  // arrives (from p + eps n); false when the light cannot reach the point at all.
  bool reach(size_t li, glm::vec3 p, glm::vec3 n, glm::vec3& H, glm::vec3& dir, float& tmax) const {
    const Light& l = scene.lights[li];
    if (l.type == Light::Type::Directional) {
      const glm::vec3 w = -glm::normalize(l.direction);
      const float c = glm::dot(n, w);
      if (c <= 0) return false;
      dir = w;
      tmax = 1e30f;
      H = l.color * (l.intensity * c);
      return true;
    }
    const glm::vec3 L = l.position - p;
    const float d = glm::length(L);
    if (!(d > 0)) return false;
    const glm::vec3 w = L / d;
    const float c = glm::dot(n, w);
    if (c <= 0) return false;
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
    if (att <= 0) return false;
    const glm::vec3 o2 = p + eps * n;
    dir = glm::normalize(l.position - o2);
    tmax = glm::length(l.position - o2) * (1.0f - 1e-5f);
    H = l.color * (l.intensity * c * att);
    return true;
  }

  // visible/blocked: bit (light % 64) set when that light would light the point and is visible /
  // occluded there (lights evaluated exactly only: a sampled light's visibility is a random
  // pick, not a property of the place). Returns the shadow rays to count: the number of lights
  // when every one is evaluated exactly, else the rays cast.
  size_t at(glm::vec3 p, glm::vec3 n, glm::vec3* out, uint64_t* visible = nullptr, uint64_t* blocked = nullptr) const {
    for (size_t g = 0; g < groups; ++g) out[g] = glm::vec3(0);
    auto mark = [&](size_t li, bool vis) {
      uint64_t* m = vis ? visible : blocked;
      if (m) *m |= uint64_t(1) << (li % 64);
    };
    const glm::vec3 o = p + eps * n;
    size_t lit = 0;
    for (int g : lightGroup) lit += g >= 0;
    if (lit <= exactLights || lightSamples == 0) {
      for (size_t li = 0; li < scene.lights.size(); ++li) {
        if (lightGroup[li] < 0) continue;
        glm::vec3 H, dir;
        float tmax;
        if (!reach(li, p, n, H, dir, tmax)) continue;
        const bool occ = rays.occluded(o, dir, 0.0f, tmax);
        mark(li, !occ);
        if (occ) continue;
        out[lightGroup[li]] += H;
      }
      return scene.lights.size();
    }
    struct Candidate {
      uint32_t light;
      float weight;     // luminance of the unshadowed irradiance
      glm::vec3 H, dir;
      float tmax;
    };
    thread_local std::vector<Candidate> cand;
    cand.clear();
    double total = 0;
    for (size_t li = 0; li < scene.lights.size(); ++li) {
      if (lightGroup[li] < 0) continue;
      Candidate c{uint32_t(li), 0.0f, {}, {}, 0.0f};
      if (!reach(li, p, n, c.H, c.dir, c.tmax)) continue;
      c.weight = (c.H.x + c.H.y + c.H.z) / 3.0f;
      if (!(c.weight > 0)) continue;
      total += c.weight;
      cand.push_back(c);
    }
    size_t cast = 0;
    const double threshold = total / double(lightSamples);
    thread_local std::vector<uint32_t> rest;   // candidates below the threshold, in light order
    rest.clear();
    double restWeight = 0;
    for (uint32_t ci = 0; ci < cand.size(); ++ci) {
      const Candidate& c = cand[ci];
      if (double(c.weight) < threshold) {
        rest.push_back(ci);
        restWeight += c.weight;
        continue;
      }
      const bool occ = rays.occluded(o, c.dir, 0.0f, c.tmax);
      ++cast;
      mark(c.light, !occ);
      if (!occ) out[lightGroup[c.light]] += c.H;
    }
    if (rest.empty() || !(restWeight > 0)) return cast;
    // Stratified picks along the cumulative weight of the remaining lights, one per stratum of
    // 1 / lightSamples, all offset by the point's own random number.
    const double u0 = double(pointHash(p, n) >> 11) * (1.0 / 9007199254740992.0);
    const double step = restWeight / double(lightSamples);
    size_t j = 0, lastPick = SIZE_MAX;
    double below = 0;   // cumulative weight of rest[0 .. j)
    bool lastVisible = false;
    for (uint32_t k = 0; k < lightSamples; ++k) {
      const double target = (double(k) + u0) * step;
      while (j + 1 < rest.size() && below + double(cand[rest[j]].weight) <= target) below += cand[rest[j++]].weight;
      const Candidate& c = cand[rest[j]];
      if (j != lastPick) {   // a light picked twice in a row shares its shadow ray
        lastVisible = !rays.occluded(o, c.dir, 0.0f, c.tmax);
        ++cast;
        lastPick = j;
      }
      if (lastVisible) out[lightGroup[c.light]] += c.H * float(step / double(c.weight));
    }
    return cast;
  }

  // A 64-bit hash of the point and normal's bits: the same point gives the same picks.
  static uint64_t pointHash(glm::vec3 p, glm::vec3 n) {
    uint32_t b[6];
    std::memcpy(b, &p, sizeof p);
    std::memcpy(b + 3, &n, sizeof n);
    uint64_t h = 0x243F6A8885A308D3ull;
    for (uint32_t v : b) {
      h ^= v;
      h += 0x9E3779B97F4A7C15ull;
      h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
      h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
      h ^= h >> 31;
    }
    return h;
  }
};

}  // namespace radatlas::rad
