// Embree 3 ray casting over the elements: hemicube pixels (the CPU visibility back end), shadow
// rays for punctual lights, and the independent Monte Carlo form-factor estimator.
#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "core/parallel.h"
#include "radiosity/internal.h"

namespace radatlas::rad {

void enableFlushToZero() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

void parallelFor(size_t n, unsigned threads, const std::function<void(size_t)>& fn) {
  radatlas::parallelFor(n, threads, fn, enableFlushToZero);
}

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<glm::vec3> normal;
  std::vector<uint32_t> elementOf;  // primitive -> element when see-through elements are left out
  uint32_t element(uint32_t prim) const { return elementOf.empty() ? prim : elementOf[prim]; }
};

RayScene::RayScene(const ElementSet& set) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice("verbose=0");
  if (!impl_->device) throw Error("radiosity: Embree device creation failed", Error::System);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_MEDIUM);
  // Watertight: without it a ray through the shared edge or vertex of two triangles can pass
  // between them (a shadow ray from inside a closed room through a wall's tessellation lit the
  // texel with the sun outside; the reference in tools/reference sets the same flag).
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  if (!set.seeThroughMaterial.empty())
    for (uint32_t i = 0; i < set.size(); ++i)
      if (!set.seeThrough(i)) impl_->elementOf.push_back(i);
  const size_t n = set.seeThroughMaterial.empty() ? set.size() : impl_->elementOf.size();
  if (n > 0) {  // nothing stops light (no element, or only see-through ones): an empty scene
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Embree reads vertex buffers 16 bytes at a time: one extra vertex of padding.
    float* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n + 1));
    unsigned* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 c = set.corners[impl_->element(uint32_t(i))][k];
        v[9 * i + 3 * k + 0] = c.x;
        v[9 * i + 3 * k + 1] = c.y;
        v[9 * i + 3 * k + 2] = c.z;
        idx[3 * i + k] = unsigned(3 * i + k);
      }
    v[9 * n] = v[9 * n + 1] = v[9 * n + 2] = 0;
    rtcCommitGeometry(g);
    rtcAttachGeometry(impl_->scene, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(impl_->scene);
  impl_->normal = set.normal;
}

RayScene::~RayScene() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

RayScene::Hit RayScene::intersectHit(glm::vec3 o, glm::vec3 d, float tnear, float tfar) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = o.x; rh.ray.org_y = o.y; rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x; rh.ray.dir_y = d.y; rh.ray.dir_z = d.z;
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.mask = ~0u;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  // Same rule as the raster back end: a surface seen from behind occludes but is not seen.
  const uint32_t id = impl_->element(rh.hit.primID);
  h.id = glm::dot(impl_->normal[id], d) < 0 ? id : kBack;
  h.u = rh.hit.u;
  h.v = rh.hit.v;
  h.t = rh.ray.tfar;
  return h;
}

uint32_t RayScene::intersect(glm::vec3 o, glm::vec3 d, float tnear, float tfar) const {
  return intersectHit(o, d, tnear, tfar).id;
}

void RayScene::intersectMany(const glm::vec3& o, const glm::vec3* dirs, size_t count, float tnear, float tfar,
                             uint32_t* out) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (size_t base = 0; base < count; base += 16) {
    RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (int k = 0; k < 16; ++k) {
      const size_t i = base + k;
      valid[k] = i < count ? -1 : 0;
      const glm::vec3 d = i < count ? dirs[i] : glm::vec3(0, 0, 1);
      rh.ray.org_x[k] = o.x; rh.ray.org_y[k] = o.y; rh.ray.org_z[k] = o.z;
      rh.ray.dir_x[k] = d.x; rh.ray.dir_y[k] = d.y; rh.ray.dir_z[k] = d.z;
      rh.ray.tnear[k] = tnear;
      rh.ray.tfar[k] = tfar;
      rh.ray.mask[k] = ~0u;
      rh.ray.time[k] = 0;
      rh.ray.flags[k] = 0;
      rh.ray.id[k] = k;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, impl_->scene, &ctx, &rh);
    for (int k = 0; k < 16 && base + k < count; ++k) {
      if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
        out[base + k] = kMiss;
        continue;
      }
      const uint32_t id = impl_->element(rh.hit.primID[k]);
      out[base + k] = glm::dot(impl_->normal[id], dirs[base + k]) < 0 ? id : kBack;
    }
  }
}

bool RayScene::occluded(glm::vec3 o, glm::vec3 d, float tnear, float tfar) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r{};
  r.org_x = o.x; r.org_y = o.y; r.org_z = o.z;
  r.dir_x = d.x; r.dir_y = d.y; r.dir_z = d.z;
  r.tnear = tnear;
  r.tfar = tfar;
  r.mask = ~0u;
  rtcOccluded1(impl_->scene, &ctx, &r);
  return r.tfar < 0;   // Embree sets tfar = -inf on a hit
}

double monteCarloFormFactor(const ElementSet& set, const RayScene& rays, const std::vector<uint32_t>& from,
                            const std::vector<uint32_t>& to, size_t samples, uint64_t seed) {
  if (from.empty() || to.empty() || samples == 0) return 0;
  std::vector<uint8_t> isTarget(set.size(), 0);
  for (uint32_t j : to) isTarget[j] = 1;
  // Samples are split over the source elements by area, each element's share stratified on a
  // grid in (u,v) of the triangle and (r,phi) of the cosine-weighted disk.
  double totalArea = 0;
  for (uint32_t i : from) totalArea += set.area[i];
  if (totalArea <= 0) return 0;
  std::vector<double> perElement(from.size());
  float scale = 0;
  for (uint32_t i : from)
    for (int k = 0; k < 3; ++k) scale = std::max(scale, glm::length(set.corners[i][k]));
  const float eps = 1e-6f * std::max(1.0f, scale);
  parallelFor(from.size(), 0, [&](size_t fi) {
    const uint32_t i = from[fi];
    const size_t n = std::max<size_t>(1, size_t(std::llround(double(samples) * set.area[i] / totalArea)));
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + i);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    const glm::vec3 nrm = set.normal[i];
    const glm::vec3 a = std::abs(nrm.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 t = glm::normalize(glm::cross(a, nrm)), b = glm::cross(nrm, t);
    const auto& c = set.corners[i];
    const size_t side = std::max<size_t>(1, size_t(std::sqrt(double(n))));
    size_t hits = 0;
    for (size_t s = 0; s < n; ++s) {
      const size_t cell = s % (side * side);
      float u = (float(cell % side) + U(rng)) / float(side), v = (float(cell / side) + U(rng)) / float(side);
      if (u + v > 1) { u = 1 - u; v = 1 - v; }
      const glm::vec3 p = c[0] + u * (c[1] - c[0]) + v * (c[2] - c[0]);
      const float r = std::sqrt(U(rng)), phi = 6.2831853f * U(rng);
      const float x = r * std::cos(phi), y = r * std::sin(phi), z = std::sqrt(std::max(0.0f, 1 - r * r));
      const glm::vec3 d = x * t + y * b + z * nrm;
      const uint32_t hit = rays.intersect(p + eps * nrm, d, 0.0f, 1e30f);
      if (hit < set.size() && isTarget[hit]) ++hits;
    }
    perElement[fi] = double(set.area[i]) * double(hits) / double(n);
  });
  double sum = 0;
  for (double v : perElement) sum += v;
  return sum / totalArea;
}

}  // namespace radatlas::rad
