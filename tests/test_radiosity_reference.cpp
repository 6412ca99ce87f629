// The independent reference estimator (tools/reference) against closed forms: the furnace, Sumpner's
// cube (CIE 171:2006 style), punctual lights, a small square emitter (form factor of a
// rectangle), one-sidedness, light groups, determinism. Scenes are made here, not with the
// radiosity tests' builder, so that nothing of src/radiosity is involved.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "reference/reference.h"

using namespace radatlas;
using namespace radatlas::ref;

namespace {

constexpr double kPi = 3.14159265358979323846;

uint32_t material(Scene& s, glm::vec3 albedo, glm::vec3 emission = glm::vec3(0), std::string group = "default") {
  Material m;
  m.name = "m" + std::to_string(s.materials.size());
  m.albedo = albedo;
  m.emission = emission;
  m.lightGroup = group;
  s.materials.push_back(m);
  return uint32_t(s.materials.size() - 1);
}

// Quad a b c d, counter-clockwise seen from its front, as its own object.
void quad(Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, uint32_t m) {
  Object o;
  o.name = "quad" + std::to_string(s.objects.size());
  o.positions = {a, b, c, d};
  o.triangles = {{0, 1, 2}, {0, 2, 3}};
  o.triangleMaterial = {m, m};
  o.triangleFace = {0, 0};
  s.objects.push_back(o);
}

// The six faces of the cube [0, 1]^3 facing inwards, materials per face (-x, +x, -y, +y, -z, +z).
void innerCube(Scene& s, const uint32_t m[6]) {
  quad(s, {0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, m[0]);   // x = 0, faces +x
  quad(s, {1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}, m[1]);   // x = 1, faces -x
  quad(s, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, m[2]);   // y = 0, faces +y
  quad(s, {0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}, m[3]);   // y = 1, faces -y
  quad(s, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, m[4]);   // z = 0, faces +z
  quad(s, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, m[5]);   // z = 1, faces -z
}

// Points on the inside of the unit cube's faces: an n x n jittered grid per face (seeded).
std::vector<SurfacePoint> cubeWallPoints(int n, uint64_t seed) {
  std::vector<SurfacePoint> pts;
  uint64_t x = seed;
  auto u = [&] {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    return float(x >> 40) / 16777216.0f;
  };
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2;
    const float level = face % 2 ? 1.0f : 0.0f;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        glm::vec3 p(0.0f), nrm(0.0f);
        p[axis] = level;
        p[(axis + 1) % 3] = (float(i) + u()) / float(n);
        p[(axis + 2) % 3] = (float(j) + u()) / float(n);
        nrm[axis] = face % 2 ? -1.0f : 1.0f;
        pts.push_back({p, nrm});
      }
  }
  return pts;
}

// Form factor from a differential area to a parallel rectangle a x b, one corner of which is
// straight above it at height h (Howell's catalogue, C-11).
double rectangleFormFactor(double a, double b, double h) {
  const double A = a / h, B = b / h;
  return (A / std::sqrt(1 + A * A) * std::atan(B / std::sqrt(1 + A * A)) +
          B / std::sqrt(1 + B * B) * std::atan(A / std::sqrt(1 + B * B))) /
         (2 * kPi);
}

void expectWithin(const Estimate& e, const glm::dvec3& exact, double sigmas, const char* what) {
  for (int c = 0; c < 3; ++c)
    EXPECT_LE(std::abs(e.value[c] - exact[c]), sigmas * e.standardError[c] + 1e-9 * std::abs(exact[c]))
        << what << " channel " << c << ": " << e.value[c] << " +- " << e.standardError[c] << ", exact " << exact[c];
}

}  // namespace

// A closed box whose walls all emit L_e and reflect rho: every wall receives E0 = pi L_e directly
// and E = E0 / (1 - rho) in all (the furnace). Russian roulette and the bounce cap must not bias it.
TEST(RadiosityReference, FurnaceConvergesToE0OverOneMinusRho) {
  for (double rho : {0.5, 0.8}) {
    Scene s;
    const uint32_t m = material(s, glm::vec3(float(rho)), glm::vec3(1.0f, 0.5f, 0.25f));
    const uint32_t ms[6] = {m, m, m, m, m, m};
    innerCube(s, ms);
    ReferenceScene rs(s);
    ReferenceOptions o;
    o.samples = 4096;
    const std::vector<SurfacePoint> pts = cubeWallPoints(2, 7);   // 24 points
    const std::vector<Estimate> e = rs.irradiance(pts, o);
    const glm::dvec3 exact = kPi * glm::dvec3(1.0, 0.5, 0.25) / (1 - rho);
    double worstRelSe = 0;
    for (size_t i = 0; i < e.size(); ++i) {
      expectWithin(e[i], exact, 5, "furnace point");
      worstRelSe = std::max(worstRelSe, e[i].standardError.x / exact.x);
    }
    std::vector<size_t> all(e.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = i;
    const Estimate mean = meanOf(e, all);
    expectWithin(mean, exact, 4, "furnace mean");
    EXPECT_LT(mean.standardError.x / exact.x, 0.005);
    std::printf("furnace rho %.1f: mean E %.5f (exact %.5f, %+.3f%%), standard error of the mean %.3f%%, worst point %.2f%%\n",
                rho, mean.value.x, exact.x, 100 * (mean.value.x / exact.x - 1), 100 * mean.standardError.x / exact.x,
                100 * worstRelSe);
  }
}

// Sumpner's cube (CIE 171:2006 test case style): an isotropic point source of flux Phi = 4 pi I
// at the centre of a closed diffuse cube of area A and reflectance rho. Every photon that leaves a
// wall lands on another, so the indirect flux is rho Phi / (1 - rho) and the area-mean indirect
// irradiance is E_D = rho Phi / (A (1 - rho)), exactly. The indirect part of each estimate is the
// estimate minus the direct irradiance I cos / d^2 (exact: punctual lights carry no noise).
TEST(RadiosityReference, SumpnerCubeIndirectIrradiance) {
  const double rho = 0.5, I = 1.0;
  Scene s;
  const uint32_t m = material(s, glm::vec3(float(rho)));
  const uint32_t ms[6] = {m, m, m, m, m, m};
  innerCube(s, ms);
  Light l;
  l.position = {0.5f, 0.5f, 0.5f};
  l.intensity = float(I);
  s.lights.push_back(l);
  ReferenceScene rs(s);
  ReferenceOptions o;
  o.samples = 32;
  const std::vector<SurfacePoint> pts = cubeWallPoints(24, 3);   // 3456 points, uniform by area
  const std::vector<Estimate> e = rs.irradiance(pts, o);
  // The points are random (jittered) and each estimate noisy: the standard error of the mean is
  // the spread of the per-point indirect values over sqrt(n), which covers both.
  double sum = 0, sum2 = 0, lo = 1e30, hi = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const glm::dvec3 d = glm::dvec3(l.position) - glm::dvec3(pts[i].position);
    const double r = glm::length(d);
    const double direct = I * glm::dot(glm::dvec3(pts[i].normal), d / r) / (r * r);
    const double indirect = e[i].value.x - direct;
    sum += indirect;
    sum2 += indirect * indirect;
    lo = std::min(lo, indirect);
    hi = std::max(hi, indirect);
  }
  const double n = double(pts.size()), mean = sum / n;
  const double se = std::sqrt((sum2 - sum * sum / n) / (n - 1) / n);
  const double exact = rho * 4 * kPi * I / (6.0 * (1 - rho));
  EXPECT_NEAR(mean, exact, 4 * se);
  EXPECT_LT(se / exact, 0.01);
  std::printf("Sumpner cube rho %.1f: mean indirect E_D %.5f (exact %.5f, %+.3f%%), standard error %.3f%%; "
              "single 32-sample points %.3f..%.3f\n", rho, mean, exact, 100 * (mean / exact - 1), 100 * se / exact, lo, hi);
}

// Point, spot and directional lights over a floor, each in its own group: exact values, no noise,
// hard shadows from a one-sided occluder seen from behind (the back of a surface occludes).
TEST(RadiosityReference, PunctualLightsAreExact) {
  Scene s;
  const uint32_t grey = material(s, glm::vec3(0.5f));
  quad(s, {-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, grey);                // floor, faces +y
  quad(s, {-0.9f, 0.5f, -0.2f}, {-0.9f, 0.5f, 0.2f}, {-0.5f, 0.5f, 0.2f}, {-0.5f, 0.5f, -0.2f}, grey);   // faces +y
  Light point;
  point.position = {0, 1, 0};
  point.intensity = 3;
  point.color = {1, 0.5f, 0.25f};
  point.group = "point";
  Light spot = point;
  spot.type = Light::Type::Spot;
  spot.direction = {0, -1, 0};
  spot.innerConeAngle = float(10 * kPi / 180);
  spot.outerConeAngle = float(30 * kPi / 180);
  spot.group = "spot";
  Light sun;
  sun.type = Light::Type::Directional;
  sun.direction = glm::normalize(glm::vec3(0.6f, -0.8f, 0.0f));
  sun.intensity = 2;
  sun.group = "sun";
  s.lights = {point, spot, sun};
  EXPECT_EQ(emittingGroups(s), (std::vector<std::string>{"point", "spot", "sun"}));
  ReferenceScene rs(s);
  const std::vector<SurfacePoint> pts = {{{0, 0, 0}, {0, 1, 0}}, {{0.3f, 0, 0}, {0, 1, 0}}, {{0.5f, 0, 0.3f}, {0, 1, 0}},
                                         {{-0.3f, 0, 0}, {0, 1, 0}}, {{0.3f, 0, 0}, {0, -1, 0}}};
  ReferenceOptions o;
  o.samples = 64;
  for (const char* name : {"point", "spot", "sun"}) {
    const std::string g = name;
    o.group = g;
    const std::vector<Estimate> e = rs.irradiance(pts, o);
    for (size_t i = 0; i < pts.size(); ++i) {
      const glm::dvec3 p(pts[i].position);
      const glm::dvec3 d = glm::dvec3(0, 1, 0) - p;
      const double r = glm::length(d), c = d.y / r;
      double exact = 0;
      if (g == "point") exact = 3 * c / (r * r);
      if (g == "spot") {
        const double t = std::clamp((c - std::cos(30 * kPi / 180)) / (std::cos(10 * kPi / 180) - std::cos(30 * kPi / 180)), 0.0, 1.0);
        exact = 3 * t * t * c / (r * r);
      }
      if (g == "sun") exact = i == 3 ? 0.0 : 2 * 0.8;   // point 3 lies in the occluder's shadow
      if (pts[i].normal.y < 0) exact = 0;               // facing away: one-sided
      const glm::dvec3 colour = g == "sun" ? glm::dvec3(1) : glm::dvec3(1, 0.5, 0.25);
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_NEAR(e[i].value[ch], exact * colour[ch], 1e-5 * std::max(1.0, exact)) << g << " point " << i;
        EXPECT_EQ(e[i].standardError[ch], 0.0) << g << " point " << i;
      }
    }
  }
}

// A small square emitter (side 0.2, radiance L, facing down, 0.5 above the floor): irradiance
// E = pi L F, F the form factor of a differential area to a parallel rectangle. Below the centre
// four rectangles meet, below a corner one. Behind the emitter, and facing away, nothing.
TEST(RadiosityReference, SquareEmitterMatchesFormFactor) {
  Scene s;
  const glm::vec3 L(1.0f, 0.5f, 0.25f);
  const uint32_t m = material(s, glm::vec3(0.5f), L);
  const float h = 0.5f, half = 0.1f;
  quad(s, {-half, h, -half}, {half, h, -half}, {half, h, half}, {-half, h, half}, m);   // faces -y
  ReferenceScene rs(s);
  ReferenceOptions o;
  o.samples = 4096;
  const std::vector<SurfacePoint> pts = {{{0, 0, 0}, {0, 1, 0}}, {{half, 0, half}, {0, 1, 0}},
                                         {{0, 1, 0}, {0, -1, 0}}, {{0, 0, 0}, {0, -1, 0}}};
  const std::vector<Estimate> e = rs.irradiance(pts, o);
  const double Fc = 4 * rectangleFormFactor(half, half, h), Fk = rectangleFormFactor(2 * half, 2 * half, h);
  expectWithin(e[0], kPi * Fc * glm::dvec3(L), 4, "below the centre");
  expectWithin(e[1], kPi * Fk * glm::dvec3(L), 4, "below a corner");
  EXPECT_LT(e[0].standardError.x / (kPi * Fc * L.x), 0.005);
  EXPECT_LT(e[1].standardError.x / (kPi * Fk * L.x), 0.005);
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_EQ(e[2].value[ch], 0.0) << "behind the emitter (its back emits nothing)";
    EXPECT_EQ(e[3].value[ch], 0.0) << "facing away";
  }
  std::printf("square emitter: centre E %.6f (exact %.6f, %+.3f%%, s.e. %.3f%%), corner E %.6f (exact %.6f, %+.3f%%, s.e. %.3f%%)\n",
              e[0].value.x, kPi * Fc * L.x, 100 * (e[0].value.x / (kPi * Fc * L.x) - 1), 100 * e[0].standardError.x / (kPi * Fc * L.x),
              e[1].value.x, kPi * Fk * L.x, 100 * (e[1].value.x / (kPi * Fk * L.x) - 1), 100 * e[1].standardError.x / (kPi * Fk * L.x));
}

// The radiance seen from a camera: albedo E / pi + emission, emission from the front only.
TEST(RadiosityReference, RadianceAtHitsAddsFrontEmissionOnly) {
  Scene s;
  const uint32_t m = material(s, glm::vec3(0.5f), glm::vec3(2.0f));
  quad(s, {-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, m);   // faces +y, alone: receives nothing
  ReferenceScene rs(s);
  const Hit above = rs.intersect({0.2f, 1, 0.1f}, {0, -1, 0}), below = rs.intersect({0.2f, -1, 0.1f}, {0, 1, 0});
  ASSERT_TRUE(above.hit && below.hit);
  EXPECT_TRUE(above.front);
  EXPECT_FALSE(below.front);
  EXPECT_NEAR(above.position.x, 0.2f, 1e-6);
  EXPECT_NEAR(above.position.z, 0.1f, 1e-6);
  EXPECT_FALSE(rs.intersect({0, 1, 0}, {0, 1, 0}).hit);
  ReferenceOptions o;
  o.samples = 16;
  const std::vector<Estimate> r = rs.radiance({above, below, Hit{}}, o);
  EXPECT_EQ(r[0].value, glm::dvec3(2.0));
  EXPECT_EQ(r[1].value, glm::dvec3(0.0));
  EXPECT_EQ(r[2].value, glm::dvec3(0.0));
}

// Groups are estimated apart: each sees only its own emitters, and they add up to all at once.
TEST(RadiosityReference, LightGroupsAddUp) {
  Scene s;
  const uint32_t a = material(s, glm::vec3(0.6f), glm::vec3(1.0f), "a"), b = material(s, glm::vec3(0.6f), glm::vec3(0.0f, 2.0f, 0.0f), "b"),
                 w = material(s, glm::vec3(0.6f));
  const uint32_t ms[6] = {a, w, w, b, w, w};
  innerCube(s, ms);
  s.sky = glm::vec3(5.0f);   // a closed box: the sky group exists but no ray escapes to it
  EXPECT_EQ(emittingGroups(s), (std::vector<std::string>{"a", "b", "sky"}));
  ReferenceScene rs(s);
  ReferenceOptions o;
  o.samples = 512;
  const std::vector<SurfacePoint> pts = cubeWallPoints(1, 5);
  const std::vector<Estimate> all = rs.irradiance(pts, o);
  o.group = "a";
  const std::vector<Estimate> ea = rs.irradiance(pts, o);
  o.group = "b";
  const std::vector<Estimate> eb = rs.irradiance(pts, o);
  o.group = "sky";
  const std::vector<Estimate> es = rs.irradiance(pts, o);
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(ea[i].value.y, ea[i].value.x) << "group a is grey";
    EXPECT_EQ(eb[i].value.x, 0.0) << "group b emits green only";
    EXPECT_EQ(es[i].value, glm::dvec3(0.0)) << "no ray escapes a closed box";
    const Estimate sum = sumOf(ea[i], eb[i]);
    for (int c = 0; c < 3; ++c) {
      const double se = std::sqrt(sum.standardError[c] * sum.standardError[c] + all[i].standardError[c] * all[i].standardError[c]);
      EXPECT_LE(std::abs(sum.value[c] - all[i].value[c]), 5 * se + 1e-12) << "point " << i << " channel " << c;
    }
  }
}

// Same seed: the same bytes, for any number of threads; another seed: other values.
TEST(RadiosityReference, DeterministicForAnyThreadCount) {
  Scene s;
  const uint32_t m = material(s, glm::vec3(0.7f), glm::vec3(0.0f)), e = material(s, glm::vec3(0.7f), glm::vec3(3.0f));
  const uint32_t ms[6] = {m, m, m, e, m, m};
  innerCube(s, ms);
  Light l;
  l.position = {0.3f, 0.6f, 0.4f};
  s.lights.push_back(l);
  ReferenceScene rs(s);
  const std::vector<SurfacePoint> pts = cubeWallPoints(3, 11);
  ReferenceOptions o;
  o.samples = 64;
  o.threads = 1;
  const std::vector<Estimate> one = rs.irradiance(pts, o);
  o.threads = 3;
  const std::vector<Estimate> three = rs.irradiance(pts, o);
  ReferenceScene again(s);
  o.threads = 0;
  const std::vector<Estimate> rebuilt = again.irradiance(pts, o);
  ASSERT_EQ(one.size(), pts.size());
  EXPECT_EQ(std::memcmp(one.data(), three.data(), one.size() * sizeof(Estimate)), 0);
  EXPECT_EQ(std::memcmp(one.data(), rebuilt.data(), one.size() * sizeof(Estimate)), 0);
  o.seed = 2;
  const std::vector<Estimate> other = rs.irradiance(pts, o);
  size_t differ = 0;
  for (size_t i = 0; i < pts.size(); ++i) differ += other[i].value != one[i].value;
  EXPECT_GT(differ, pts.size() / 2);
  // A point's estimate depends on its stream id, not on the other points in the list.
  std::vector<SurfacePoint> single = {pts[5]};
  single[0].stream = 5;
  o.seed = 1;
  EXPECT_EQ(rs.irradiance(single, o)[0].value, one[5].value);
}
