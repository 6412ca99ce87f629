// radatlas reference estimator: deterministic Monte Carlo path tracing (Embree 3) of the
// irradiance at surface points of a radatlas::Scene, with its own standard error. It is the
// independent check of the radiosity stage (issue 12, item 5): it shares no code with
// src/radiosity or src/lightmap, only the scene types (scene.h). Used by
// tests/test_radiosity_reference.cpp and tools/compare-reference.
//
// The model (the same one docs/RADIOSITY.md and docs/LIGHTS.md define for the solver):
// - Surfaces are one-sided Lambertian reflectors. The front of a triangle (a, b, c) is the side
//   its normal cross(b - a, c - a) points to (counter-clockwise seen from the front). The back
//   neither receives, reflects nor emits: a path that reaches a back face ends there (it
//   occludes, it contributes nothing). Albedo = Material::albedo; textures are ignored (the
//   solver ignores them too), as are corner (shading) normals: the geometric normal is used.
// - Emitters: Material::emission is radiance L_e in W/(sr m^2), emitted from the front only.
// - Punctual lights (Scene::lights): point/spot intensity I in W/sr (candela), E = I cos / d^2,
//   spot cone falloff t^2 and range window as in LIGHTS.md; directional illuminance in W/m^2
//   (lux) on a surface facing the light. Sampled with one shadow ray each (exact: no noise).
// - Sky: uniform radiance Scene::sky for every ray that escapes the scene (group "sky").
//
// The estimator: from each point, a path of cosine-distributed directions (the first one
// stratified); at every vertex the punctual lights by shadow rays and the area emitters by
// next-event estimation (one emitter point per vertex, picked by power), combined with the
// emitters the paths hit by multiple importance sampling (power heuristic); Russian roulette
// after `rouletteAfter` bounces; a hard stop after `maxBounces` bounces (the only bias:
// at most albedo^maxBounces of the result). Each point has its own random stream (a hash of the
// seed, the point index and the sample index), so the results are the same bytes every run and
// for any number of threads.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/scene.h"

namespace radatlas::ref {

struct ReferenceOptions {
  uint32_t samples = 256;        // paths per point
  uint64_t seed = 1;
  uint32_t rouletteAfter = 3;    // bounces before Russian roulette starts
  uint32_t maxBounces = 256;     // hard stop (0 = direct light only: emitters, lights, sky)
  unsigned threads = 0;          // 0 = hardware concurrency
  /// Light group to estimate: only its emissive materials (Material::lightGroup), lights
  /// (Light::group) and, for "sky", the sky. Empty = everything at once.
  std::string group;
};

/// A point on a surface and the normal of the side whose irradiance is wanted.
struct SurfacePoint {
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f, 0.0f, 1.0f};
  /// Random stream of this point; kIndex = its index in the list. A caller that estimates
  /// subsets (e.g. the pixels a camera ray hits) passes a stable id so that a point's estimate
  /// does not depend on which other points are in the list.
  static constexpr uint64_t kIndex = ~0ull;
  uint64_t stream = kIndex;
};

/// A Monte Carlo estimate per channel: the mean of the samples and its standard error
/// (sample standard deviation / sqrt(samples)). The first bounce is stratified, which makes the
/// true error smaller than this independent-samples formula says: it is an upper bound.
struct Estimate {
  glm::dvec3 value{0.0};
  glm::dvec3 standardError{0.0};
};

/// The mean of estimates of independent points and its standard error (sqrt(sum se^2) / n).
Estimate meanOf(const std::vector<Estimate>& estimates, const std::vector<size_t>& indices);
/// Sum of independent estimates of the same point (e.g. light groups): values add, errors add
/// in quadrature.
Estimate sumOf(const Estimate& a, const Estimate& b);

/// A ray's first hit: the scene triangle and where on it.
struct Hit {
  bool hit = false;
  bool front = false;            // the ray arrived at the front side
  uint32_t object = 0, triangle = 0;  // Scene::objects[object].triangles[triangle]
  uint32_t primitive = 0;        // index over all triangles of the scene (object by object)
  float distance = 0;
  glm::vec2 bary{0.0f};          // (b1, b2): position = (1-b1-b2) a + b1 b + b2 c
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f};        // geometric front normal (unit)
};

/// The light groups that emit in `scene` (materials with emission, lights with intensity and
/// colour, "sky" for a non-zero sky), sorted by name. Written here, not taken from the solver.
std::vector<std::string> emittingGroups(const Scene& scene);

class ReferenceScene {
 public:
  /// Builds the Embree scene (every triangle of every object; zero-area ones are skipped).
  /// Throws Error on a triangle index out of range or a material index out of range.
  explicit ReferenceScene(const Scene& scene);
  ~ReferenceScene();
  ReferenceScene(const ReferenceScene&) = delete;
  ReferenceScene& operator=(const ReferenceScene&) = delete;

  /// First hit along origin + t dir, t in (tnear, inf). dir need not be unit.
  Hit intersect(glm::vec3 origin, glm::vec3 dir, float tnear = 0.0f) const;

  /// Irradiance E (W/m^2) at every point, on the side of its normal. Cost: samples paths per
  /// point, each of about 1 / (1 - albedo) bounces, 2 + lights rays per bounce.
  std::vector<Estimate> irradiance(const std::vector<SurfacePoint>& points, const ReferenceOptions& options) const;

  /// Radiance leaving each hit towards the viewer, L = albedo E / pi + emission (emission only
  /// from the front and only for the group estimated). E is estimated on the hit's front side
  /// (for a back-face hit too: the value a lightmap holds there).
  std::vector<Estimate> radiance(const std::vector<Hit>& hits, const ReferenceOptions& options) const;

  const Scene& scene() const { return scene_; }
  /// Smallest distance that separates a ray origin from its surface (scene size * 1e-5).
  float epsilon() const { return epsilon_; }

  struct Impl;   // the Embree scene and per-triangle data (reference.cpp)

 private:
  std::unique_ptr<Impl> impl_;
  Scene scene_;
  float epsilon_ = 1e-5f;
};

}  // namespace radatlas::ref
