// The reference estimator (reference.h): Embree 3 path tracing of irradiance, written apart
// from src/radiosity on purpose (an independent check must not share the code it checks).
#include "reference/reference.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <set>
#include <thread>

#include "radatlas/common.h"

namespace radatlas::ref {

namespace {

constexpr double kPi = 3.14159265358979323846;

// splitmix64: the seed hash and the generator. Each (seed, point, sample) gets its own stream,
// so no result depends on which thread computed it or in which order.
uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

struct Rng {
  uint64_t state;
  Rng(uint64_t seed, uint64_t point, uint64_t sample) : state(mix(mix(mix(seed) ^ point) ^ sample)) {}
  uint64_t next() { return mix(state += 0x9E3779B97F4A7C15ull); }
  // Uniform in [0, 1): 24 random bits, exactly representable.
  float uniform() { return float(next() >> 40) * (1.0f / 16777216.0f); }
};

// Orthonormal basis around a unit normal (Duff et al. 2017), so directions are exact functions
// of the normal.
void basis(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
  const float s = std::copysign(1.0f, n.z);
  const float a = -1.0f / (s + n.z);
  const float c = n.x * n.y * a;
  t = glm::vec3(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
  b = glm::vec3(c, s + n.y * n.y * a, -n.y);
}

glm::vec3 cosineDirection(const glm::vec3& n, float u1, float u2) {
  glm::vec3 t, b;
  basis(n, t, b);
  const float r = std::sqrt(u1), phi = float(2.0 * kPi) * u2;
  const float z = std::sqrt(std::max(0.0f, 1.0f - u1));
  return glm::normalize(r * std::cos(phi) * t + r * std::sin(phi) * b + z * n);
}

// Tracing threads run with denormals flushed (Embree's recommendation; also the same float
// behaviour in every thread, the calling one included). The caller's mode is restored.
struct FlushToZero {
  unsigned ftz, daz;
  FlushToZero() : ftz(_MM_GET_FLUSH_ZERO_MODE()), daz(_MM_GET_DENORMALS_ZERO_MODE()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FlushToZero() {
    _MM_SET_FLUSH_ZERO_MODE(ftz);
    _MM_SET_DENORMALS_ZERO_MODE(daz);
  }
};

template <class Fn>
void parallelFor(size_t n, unsigned threads, const Fn& fn) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = unsigned(std::min<size_t>(threads, std::max<size_t>(n, 1)));
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex errorMutex;
  auto work = [&] {
    FlushToZero ftz;
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= n) break;
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(errorMutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  if (threads <= 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t) pool.emplace_back(work);
    for (auto& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
}

bool positive(const glm::vec3& v) { return v.x > 0 || v.y > 0 || v.z > 0; }

}  // namespace

Estimate meanOf(const std::vector<Estimate>& estimates, const std::vector<size_t>& indices) {
  Estimate m;
  if (indices.empty()) return m;
  glm::dvec3 var(0.0);
  for (size_t i : indices) {
    m.value += estimates[i].value;
    var += estimates[i].standardError * estimates[i].standardError;
  }
  const double n = double(indices.size());
  m.value /= n;
  m.standardError = glm::sqrt(var) / n;
  return m;
}

Estimate sumOf(const Estimate& a, const Estimate& b) {
  Estimate s;
  s.value = a.value + b.value;
  s.standardError = glm::sqrt(a.standardError * a.standardError + b.standardError * b.standardError);
  return s;
}

std::vector<std::string> emittingGroups(const Scene& scene) {
  std::set<std::string> groups;
  for (const Material& m : scene.materials)
    if (positive(m.emission)) groups.insert(m.lightGroup);
  for (const Light& l : scene.lights)
    if (l.intensity > 0 && positive(l.color)) groups.insert(l.group);
  if (positive(scene.sky)) groups.insert("sky");
  return {groups.begin(), groups.end()};
}

struct ReferenceScene::Impl {
  RTCDevice device = nullptr;
  RTCScene rtc = nullptr;
  struct Prim {
    uint32_t object, triangle, material;
    glm::vec3 a, e1, e2, normal;
    float area;
  };
  std::vector<Prim> prims;
  std::vector<Material> materials;

  // What one estimate call lights: the emitters, lights and sky of its group.
  struct Lighting {
    std::vector<uint32_t> emitters;     // prims that emit in this group
    std::vector<double> cdf;            // over emitters, by power (area * sum of L_e channels)
    std::vector<float> pickPdf;         // per prim: probability of picking it (0: not an emitter)
    std::vector<const Light*> lights;
    glm::vec3 sky{0.0f};
  };

  Lighting lighting(const Scene& scene, const std::string& group) const {
    Lighting l;
    l.pickPdf.assign(prims.size(), 0.0f);
    double total = 0;
    for (uint32_t p = 0; p < prims.size(); ++p) {
      const Material& m = materials[prims[p].material];
      if (!positive(m.emission) || (!group.empty() && m.lightGroup != group)) continue;
      const double w = double(prims[p].area) * (double(m.emission.x) + m.emission.y + m.emission.z);
      total += w;
      l.emitters.push_back(p);
      l.cdf.push_back(total);
    }
    for (size_t k = 0; k < l.emitters.size(); ++k) {
      const double before = k == 0 ? 0.0 : l.cdf[k - 1];
      l.pickPdf[l.emitters[k]] = float((l.cdf[k] - before) / total);
    }
    for (const Light& light : scene.lights)
      if ((group.empty() || light.group == group) && light.intensity > 0 && positive(light.color))
        l.lights.push_back(&light);
    if (group.empty() || group == "sky") l.sky = scene.sky;
    return l;
  }

  bool occluded(const glm::vec3& o, const glm::vec3& d, float tfar) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r{};
    r.org_x = o.x; r.org_y = o.y; r.org_z = o.z;
    r.dir_x = d.x; r.dir_y = d.y; r.dir_z = d.z;
    r.tnear = 0.0f;
    r.tfar = tfar;
    r.mask = ~0u;
    rtcOccluded1(rtc, &ctx, &r);
    return r.tfar < 0;   // Embree sets tfar = -inf on a hit
  }
};

ReferenceScene::ReferenceScene(const Scene& scene) : impl_(std::make_unique<Impl>()), scene_(scene) {
  Impl& m = *impl_;
  m.materials = scene.materials;
  if (m.materials.empty()) m.materials.push_back(Material{});
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (uint32_t o = 0; o < scene.objects.size(); ++o) {
    const Object& obj = scene.objects[o];
    for (uint32_t t = 0; t < obj.triangles.size(); ++t) {
      const glm::uvec3 tri = obj.triangles[t];
      if (tri.x >= obj.positions.size() || tri.y >= obj.positions.size() || tri.z >= obj.positions.size())
        throw Error("reference: object '" + obj.name + "' triangle " + std::to_string(t) + " has an index out of range");
      const uint32_t mat = t < obj.triangleMaterial.size() ? obj.triangleMaterial[t] : 0u;
      if (mat >= m.materials.size())
        throw Error("reference: object '" + obj.name + "' triangle " + std::to_string(t) + " has material " +
                    std::to_string(mat) + ", the scene has " + std::to_string(m.materials.size()));
      const glm::dvec3 a(obj.positions[tri.x]), b(obj.positions[tri.y]), c(obj.positions[tri.z]);
      const glm::dvec3 n = glm::cross(b - a, c - a);
      const double len = glm::length(n);
      if (!(len > 0) || !std::isfinite(len)) continue;   // no area: nothing to hit or light
      Impl::Prim p;
      p.object = o;
      p.triangle = t;
      p.material = mat;
      p.a = glm::vec3(a);
      p.e1 = glm::vec3(b - a);
      p.e2 = glm::vec3(c - a);
      p.normal = glm::vec3(n / len);
      p.area = float(0.5 * len);
      m.prims.push_back(p);
      for (const glm::dvec3& q : {a, b, c}) {
        lo = glm::min(lo, glm::vec3(q));
        hi = glm::max(hi, glm::vec3(q));
      }
    }
  }
  if (!m.prims.empty()) epsilon_ = 1e-5f * std::max({glm::length(hi - lo), std::abs(lo.x), std::abs(lo.y),
                                                     std::abs(lo.z), std::abs(hi.x), std::abs(hi.y), std::abs(hi.z)});
  m.device = rtcNewDevice("verbose=0");
  if (!m.device) throw Error("reference: Embree device creation failed", Error::System);
  m.rtc = rtcNewScene(m.device);
  rtcSetSceneBuildQuality(m.rtc, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(m.rtc, RTC_SCENE_FLAG_ROBUST);
  if (!m.prims.empty()) {
    RTCGeometry g = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const size_t n = m.prims.size();
    // Embree may read 16 bytes from the last vertex: two vertices (24 bytes) of padding.
    float* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n + 2));
    unsigned* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
    for (size_t i = 0; i < n; ++i) {
      const Object& obj = scene.objects[m.prims[i].object];
      const glm::uvec3 tri = obj.triangles[m.prims[i].triangle];
      const glm::vec3 c[3] = {obj.positions[tri.x], obj.positions[tri.y], obj.positions[tri.z]};
      for (int k = 0; k < 3; ++k) {
        v[9 * i + 3 * k + 0] = c[k].x;
        v[9 * i + 3 * k + 1] = c[k].y;
        v[9 * i + 3 * k + 2] = c[k].z;
        idx[3 * i + k] = unsigned(3 * i + k);
      }
    }
    std::fill(v + 9 * n, v + 9 * n + 6, 0.0f);
    rtcCommitGeometry(g);
    rtcAttachGeometry(m.rtc, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(m.rtc);
}

ReferenceScene::~ReferenceScene() {
  if (impl_->rtc) rtcReleaseScene(impl_->rtc);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

Hit ReferenceScene::intersect(glm::vec3 o, glm::vec3 d, float tnear) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = o.x; rh.ray.org_y = o.y; rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x; rh.ray.dir_y = d.y; rh.ray.dir_z = d.z;
  rh.ray.tnear = tnear;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = ~0u;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->rtc, &ctx, &rh);
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  const Impl::Prim& p = impl_->prims[rh.hit.primID];
  h.hit = true;
  h.primitive = rh.hit.primID;
  h.object = p.object;
  h.triangle = p.triangle;
  h.distance = rh.ray.tfar;
  h.bary = glm::vec2(rh.hit.u, rh.hit.v);
  h.position = p.a + h.bary.x * p.e1 + h.bary.y * p.e2;
  h.normal = p.normal;
  h.front = glm::dot(p.normal, d) < 0;
  return h;
}

namespace {

// One path's estimate of the irradiance at (p, n). `sample` and `samples` place the first
// bounce and the first emitter point in a stratum of a sqrt(samples)^2 grid.
glm::dvec3 tracePath(const ReferenceScene::Impl& m, const ReferenceScene::Impl::Lighting& L, float eps,
                     const ReferenceOptions& opt, glm::vec3 p, glm::vec3 n, Rng& rng, uint32_t sample,
                     uint32_t samples) {
  const uint32_t side = uint32_t(std::sqrt(double(samples)));
  const bool stratified = side > 1 && sample < side * side;
  glm::dvec3 total(0.0), throughput(1.0);
  for (uint32_t bounce = 0;; ++bounce) {
    const glm::vec3 origin = p + eps * n;
    glm::dvec3 direct(0.0);
    // Punctual lights: exact, one shadow ray each.
    for (const Light* l : L.lights) {
      glm::vec3 w;
      double e;
      float tfar;
      if (l->type == Light::Type::Directional) {
        w = -glm::normalize(l->direction);
        const float c = glm::dot(n, w);
        if (!(c > 0)) continue;
        e = double(l->intensity) * c;
        tfar = std::numeric_limits<float>::infinity();
      } else {
        const glm::vec3 d = l->position - p;
        const float dist2 = glm::dot(d, d);
        if (!(dist2 > 0)) continue;
        const float dist = std::sqrt(dist2);
        w = d / dist;
        const float c = glm::dot(n, w);
        if (!(c > 0)) continue;
        e = double(l->intensity) * c / dist2;
        if (l->type == Light::Type::Spot) {
          const float cd = glm::dot(glm::normalize(l->direction), -w);
          const float co = std::cos(l->outerConeAngle), ci = std::cos(l->innerConeAngle);
          const float t = ci > co ? std::clamp((cd - co) / (ci - co), 0.0f, 1.0f) : (cd >= co ? 1.0f : 0.0f);
          e *= double(t) * t;
        }
        if (l->range > 0) {
          const float q = std::clamp(1.0f - std::pow(dist / l->range, 4.0f), 0.0f, 1.0f);
          e *= double(q) * q;
        }
        if (!(e > 0)) continue;
        tfar = glm::length(l->position - origin) * (1.0f - 1e-5f);
      }
      if (m.occluded(origin, w, tfar)) continue;
      direct += e * glm::dvec3(l->color);
    }
    // Area emitters: one point, picked by power, uniform on its triangle; MIS weight against
    // the cosine sampling that could have found it too.
    if (!L.emitters.empty()) {
      float uPick = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
      if (bounce == 0 && stratified) {
        const uint32_t cell = uint32_t((uint64_t(sample) * 7919u + 1u) % (uint64_t(side) * side));
        u1 = (float(cell % side) + u1) / float(side);
        u2 = (float(cell / side) + u2) / float(side);
      }
      const double target = double(uPick) * L.cdf.back();
      const size_t k = std::min(L.emitters.size() - 1,
                                size_t(std::upper_bound(L.cdf.begin(), L.cdf.end(), target) - L.cdf.begin()));
      const uint32_t ei = L.emitters[k];
      const auto& e = m.prims[ei];
      const float su = std::sqrt(u1);
      const glm::vec3 y = e.a + (su * (1.0f - u2)) * e.e1 + (su * u2) * e.e2;
      const glm::vec3 d = y - p;
      const float dist2 = glm::dot(d, d);
      if (dist2 > 0) {
        const float dist = std::sqrt(dist2);
        const glm::vec3 w = d / dist;
        const float cx = glm::dot(n, w), cy = -glm::dot(e.normal, w);
        if (cx > 0 && cy > 0) {
          const glm::vec3 toY = y - origin;
          const float t = glm::length(toY);
          if (t > 0 && !m.occluded(origin, toY / t, t * (1.0f - 1e-4f))) {
            const double pdfArea = double(L.pickPdf[ei]) / e.area;
            const double pdfLight = pdfArea * dist2 / cy, pdfCos = cx / kPi;
            const double weight = pdfLight * pdfLight / (pdfLight * pdfLight + pdfCos * pdfCos);
            direct += glm::dvec3(m.materials[e.material].emission) * (double(cx) * cy / (dist2 * pdfArea) * weight);
          }
        }
      }
    }
    total += throughput * direct;

    // The cosine-distributed bounce: what it finds is pi * L_in (pdf cos / pi).
    float u1 = rng.uniform(), u2 = rng.uniform();
    if (bounce == 0 && stratified) {
      u1 = (float(sample % side) + u1) / float(side);
      u2 = (float(sample / side) + u2) / float(side);
    }
    const glm::vec3 w = cosineDirection(n, u1, u2);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray.org_x = origin.x; rh.ray.org_y = origin.y; rh.ray.org_z = origin.z;
    rh.ray.dir_x = w.x; rh.ray.dir_y = w.y; rh.ray.dir_z = w.z;
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(m.rtc, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
      total += throughput * (kPi * glm::dvec3(L.sky));
      break;
    }
    const auto& hit = m.prims[rh.hit.primID];
    const float cy = -glm::dot(hit.normal, w);
    if (!(cy > 0)) break;   // the back of a surface: occludes, neither reflects nor emits
    const Material& mat = m.materials[hit.material];
    if (L.pickPdf[rh.hit.primID] > 0) {
      const double dist = rh.ray.tfar;
      const double pdfLight = double(L.pickPdf[rh.hit.primID]) / hit.area * dist * dist / cy;
      const double pdfCos = glm::dot(n, w) / kPi;
      const double weight = pdfCos * pdfCos / (pdfCos * pdfCos + pdfLight * pdfLight);
      total += throughput * (kPi * weight * glm::dvec3(mat.emission));
    }
    if (bounce >= opt.maxBounces) break;
    // Radiance reflected at the hit: albedo / pi * E there, and pi * albedo / pi = albedo.
    throughput *= glm::dvec3(mat.albedo);
    if (bounce + 1 >= opt.rouletteAfter) {
      const double q = std::min(0.95, std::max({throughput.x, throughput.y, throughput.z}));
      if (!(q > 0) || double(rng.uniform()) >= q) break;
      throughput /= q;
    }
    if (!(throughput.x > 0 || throughput.y > 0 || throughput.z > 0)) break;
    p = hit.a + rh.hit.u * hit.e1 + rh.hit.v * hit.e2;
    n = hit.normal;
  }
  return total;
}

}  // namespace

std::vector<Estimate> ReferenceScene::irradiance(const std::vector<SurfacePoint>& points,
                                                 const ReferenceOptions& opt) const {
  if (opt.samples == 0) throw Error("reference: samples must be at least 1");
  const Impl::Lighting L = impl_->lighting(scene_, opt.group);
  std::vector<Estimate> out(points.size());
  parallelFor(points.size(), opt.threads, [&](size_t i) {
    const glm::vec3 n = glm::normalize(points[i].normal);
    if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z))
      throw Error("reference: point " + std::to_string(i) + " has no normal");
    // Sums shifted by the first sample (the variance of equal samples is exactly 0).
    glm::dvec3 first(0.0), sum(0.0), sum2(0.0);
    for (uint32_t s = 0; s < opt.samples; ++s) {
      Rng rng(opt.seed, points[i].stream == SurfacePoint::kIndex ? uint64_t(i) : points[i].stream, s);
      const glm::dvec3 v = tracePath(*impl_, L, epsilon_, opt, points[i].position, n, rng, s, opt.samples);
      if (s == 0) first = v;
      const glm::dvec3 d = v - first;
      sum += d;
      sum2 += d * d;
    }
    const double N = opt.samples;
    Estimate e;
    e.value = first + sum / N;
    if (opt.samples > 1) {
      const glm::dvec3 var = glm::max(glm::dvec3(0.0), (sum2 - sum * sum / N) / (N - 1));
      e.standardError = glm::sqrt(var / N);
    }
    out[i] = e;
  });
  return out;
}

std::vector<Estimate> ReferenceScene::radiance(const std::vector<Hit>& hits, const ReferenceOptions& opt) const {
  std::vector<SurfacePoint> points;
  std::vector<size_t> at;
  for (size_t i = 0; i < hits.size(); ++i)
    if (hits[i].hit) {
      points.push_back({hits[i].position, hits[i].normal, uint64_t(i)});
      at.push_back(i);
    }
  const std::vector<Estimate> e = irradiance(points, opt);
  std::vector<Estimate> out(hits.size());
  for (size_t k = 0; k < at.size(); ++k) {
    const Hit& h = hits[at[k]];
    const Material& mat = impl_->materials[impl_->prims[h.primitive].material];
    Estimate r;
    r.value = glm::dvec3(mat.albedo) * e[k].value / kPi;
    r.standardError = glm::dvec3(mat.albedo) * e[k].standardError / kPi;
    if (h.front && (opt.group.empty() || opt.group == mat.lightGroup)) r.value += glm::dvec3(mat.emission);
    out[at[k]] = r;
  }
  return out;
}

}  // namespace radatlas::ref
