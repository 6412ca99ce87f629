// The per-texel final gather. Two adaptive passes over every page's texels, each on a lattice that
// halves its stride level by level (a texel of a finer level is interpolated from its coarser
// neighbours when they agree, else evaluated):
//   1. direct light: validity (is the texel's point inside geometry?), punctual lights exactly,
//      emitting surfaces by stratified shadow rays;
//   2. indirect light: what the hemisphere sees reads (direct + coarse indirect) of the texel it
//      lands on, times its albedo, and the sky where nothing is seen; by cosine-distributed Embree
//      rays here, or by raster hemicubes on the GPU (gather_gpu.h), per GatherOptions::backend.
// Invalid texels are filled from valid texels of the same chart after each pass.
// In pass 2 (Embree back end) neighbours also interpolate, whatever their values, when they are
// close next to the harmonic mean distance of what their hemispheres see (Ward's irradiance-cache
// criterion): there the differences are the rays' noise, which more gathers would not remove.
// A texel gathered on a coarse lattice stands for about stride^2 texels, so it casts more rays.
#include "lightmap/gather.h"

#include "lightmap/gather_gpu.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/timer.h"
#include "radatlas/radiosity.h"
#include "radiosity/internal.h"
#include "radiosity/punctual.h"

namespace radatlas::lightmap {

namespace {

constexpr float kPi = 3.14159265358979323846f;
// A neighbour whose normal differs by more than about 14 degrees lies on another facet (a crease
// inside a chart, or a coarse tessellation) and is not interpolated from (sameFacet); on a finely
// tessellated curved mesh adjacent triangles differ by a few degrees.
constexpr float kSmoothNormalCos = 0.97f;
// Spreads are judged against at least this share of the page's mean brightness: dimmer places
// may differ by that much in absolute terms without a gather (noise nobody sees).
constexpr float kFloorShare = 0.3f;
// Texels per parallel task: big enough that scheduling costs nothing next to the rays.
constexpr size_t kChunk = 256;
// Strides on which a chart-edge texel may take its in-chart neighbours alone (interpIndirect).
constexpr uint32_t kExtrapolateStride = 2;

// The coarsest lattice stride: interpolationStep rounded down to a power of two (at least 1).
uint32_t latticeStep(const GatherOptions& o) {
  uint32_t step = 1;
  while (step * 2 <= std::max(1u, o.interpolationStep)) step *= 2;
  return step;
}

uint64_t mix64(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

float unitFloat(uint64_t h) { return float(h >> 40) * (1.0f / 16777216.0f); }

float radicalInverse2(uint32_t i) {
  i = (i << 16) | (i >> 16);
  i = ((i & 0x55555555u) << 1) | ((i & 0xAAAAAAAAu) >> 1);
  i = ((i & 0x33333333u) << 2) | ((i & 0xCCCCCCCCu) >> 2);
  i = ((i & 0x0F0F0F0Fu) << 4) | ((i & 0xF0F0F0F0u) >> 4);
  i = ((i & 0x00FF00FFu) << 8) | ((i & 0xFF00FF00u) >> 8);
  return float(i) * (1.0f / 4294967296.0f);
}

// Point k of n of a Hammersley set, rotated (Cranley-Patterson) by (r0, r1): stratified in both
// dimensions for any n, a different rotation per texel.
glm::vec2 hammersley(uint32_t k, uint32_t n, float r0, float r1) {
  float a = (float(k) + 0.5f) / float(n) + r0, b = radicalInverse2(k) + r1;
  return {a - std::floor(a), b - std::floor(b)};
}

// Orthonormal basis around n (Duff et al. 2017).
void basis(glm::vec3 n, glm::vec3& t, glm::vec3& b) {
  const float s = std::copysign(1.0f, n.z);
  const float a = -1.0f / (s + n.z), c = n.x * n.y * a;
  t = glm::vec3(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
  b = glm::vec3(c, s + n.y * n.y * a, -n.y);
}

// The cosine-distributed directions of a texel's rotated Hammersley set (hammersley(k, n, r0, r1)
// mapped by Malley's method), without a sine and cosine per ray: the azimuth 2 pi (radicalInverse2(k)
// + r1) is the table's angle of k in a tangent frame turned by 2 pi r1 once per texel.
class HemisphereSet {
 public:
  HemisphereSet(uint32_t n, float r0, float r1, glm::vec3 normal, glm::vec3 t, glm::vec3 b, const std::vector<glm::vec2>& azimuths)
      : n_(n), r0_(r0), normal_(normal), azimuths_(azimuths) {
    const float c = std::cos(2.0f * kPi * r1), s = std::sin(2.0f * kPi * r1);
    t_ = t * c + b * s;
    b_ = b * c - t * s;
  }
  glm::vec3 operator[](uint32_t k) const {
    float a = (float(k) + 0.5f) / float(n_) + r0_;
    a -= std::floor(a);
    const float r = std::sqrt(a), z = std::sqrt(std::max(0.0f, 1.0f - a));
    const glm::vec2 cs = azimuths_[k];
    return t_ * (r * cs.x) + b_ * (r * cs.y) + normal_ * z;
  }

 private:
  uint32_t n_;
  float r0_;
  glm::vec3 normal_, t_, b_;
  const std::vector<glm::vec2>& azimuths_;
};

// (cos, sin) of 2 pi radicalInverse2(k) for k < n: the azimuths of every Hammersley set of at most n points.
std::vector<glm::vec2> azimuthTable(uint32_t n) {
  std::vector<glm::vec2> t(n);
  for (uint32_t k = 0; k < n; ++k) {
    const float phi = 2.0f * kPi * radicalInverse2(k);
    t[k] = {std::cos(phi), std::sin(phi)};
  }
  return t;
}

float luminance(glm::vec3 c) { return (c.x + c.y + c.z) / 3.0f; }

// Closest point of triangle (a,b,c) to p with its barycentric coordinates: the CPU twin of
// closestPointTriangle in shaders/lightmap_common.glsl (Ericson 5.1.5).
glm::vec2 closestPoint(glm::vec2 p, glm::vec2 a, glm::vec2 b, glm::vec2 c, glm::vec3& bary) {
  const glm::vec2 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return bary = {1, 0, 0}, a;
  const glm::vec2 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return bary = {0, 1, 0}, b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const float v = d1 / (d1 - d3);
    return bary = {1 - v, v, 0}, a + v * ab;
  }
  const glm::vec2 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return bary = {0, 0, 1}, c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const float w = d2 / (d2 - d6);
    return bary = {1 - w, 0, w}, a + w * ac;
  }
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return bary = {0, 1 - w, w}, b + w * (c - b);
  }
  const float s = va + vb + vc;
  if (std::abs(s) < 1e-20f) return bary = {1, 0, 0}, a;
  const float v = vb / s, w = vc / s;
  return bary = {1 - v - w, v, w}, a + ab * v + ac * w;
}

// Emitting prepared triangles of one light group, for area-light sampling.
struct Emitters {
  std::vector<uint32_t> triangle;
  std::vector<double> cdf;   // cumulative area, last = total
  double area = 0;
};

// Where each texel samples the surface: the point of the nearest triangle of its chart to the
// texel centre (the centre itself when inside), as the splat shader picks it.
struct TexelPoints {
  std::vector<uint32_t> triangle;   // ~0u: no sample
  std::vector<glm::vec2> bary;      // (b1, b2)
};

// In parallel over bands of rows: each band takes the triangles whose box meets it, in
// ascending order, so a texel sees them in the same order as one pass over all triangles would.
TexelPoints texelPoints(const PreparedMesh& mesh, const Atlas& atlas, const PageSplat& pg, uint32_t page,
                        unsigned threads) {
  const size_t texels = size_t(pg.width) * pg.height;
  TexelPoints tp;
  tp.triangle.assign(texels, ~0u);
  tp.bary.assign(texels, glm::vec2(0));
  std::vector<float> best(texels, 1e30f);
  const glm::vec2 size(float(pg.width), float(pg.height));
  constexpr int kBandRows = 64;
  const int bands = int((pg.height + kBandRows - 1) / kBandRows);
  struct Box { uint32_t t; int x0, y0, x1, y1; };
  std::vector<std::vector<Box>> inBand(size_t(std::max(bands, 1)));
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    if ((t < atlas.trianglePage.size() ? atlas.trianglePage[t] : 0) != page) continue;
    const glm::vec2 a = atlas.cornerUV[3 * size_t(t)] * size, b = atlas.cornerUV[3 * size_t(t) + 1] * size,
                    c = atlas.cornerUV[3 * size_t(t) + 2] * size;
    const glm::vec2 lo = glm::min(a, glm::min(b, c)), hi = glm::max(a, glm::max(b, c));
    const int x0 = std::max(0, int(std::floor(lo.x - 0.5f))), y0 = std::max(0, int(std::floor(lo.y - 0.5f)));
    const int x1 = std::min(int(pg.width) - 1, int(std::floor(hi.x + 0.5f)));
    const int y1 = std::min(int(pg.height) - 1, int(std::floor(hi.y + 0.5f)));
    if (x1 < x0 || y1 < y0) continue;
    for (int band = y0 / kBandRows; band <= y1 / kBandRows; ++band) inBand[size_t(band)].push_back({t, x0, y0, x1, y1});
  }
  rad::parallelFor(inBand.size(), threads, [&](size_t band) {
    const int by0 = int(band) * kBandRows, by1 = std::min(int(pg.height), by0 + kBandRows) - 1;
    for (const Box& box : inBand[band]) {
      const uint32_t t = box.t;
      const uint32_t chart = t < atlas.triangleChart.size() ? atlas.triangleChart[t] : 0;
      const glm::vec2 a = atlas.cornerUV[3 * size_t(t)] * size, b = atlas.cornerUV[3 * size_t(t) + 1] * size,
                      c = atlas.cornerUV[3 * size_t(t) + 2] * size;
      for (int y = std::max(box.y0, by0); y <= std::min(box.y1, by1); ++y)
        for (int x = box.x0; x <= box.x1; ++x) {
          const size_t i = size_t(y) * pg.width + x;
          if (pg.chart[i] != chart + 1) continue;
          const glm::vec2 centre(float(x) + 0.5f, float(y) + 0.5f);
          glm::vec3 w;
          const glm::vec2 q = closestPoint(centre, a, b, c, w);
          const glm::vec2 d = q - centre;
          if (std::abs(d.x) > 0.5f + 1e-4f || std::abs(d.y) > 0.5f + 1e-4f) continue;
          const float d2 = glm::dot(d, d);
          if (d2 < best[i]) {   // ties keep the first triangle, as the splat's depth test does
            best[i] = d2;
            tp.triangle[i] = t;
            tp.bary[i] = glm::vec2(w.y, w.z);
          }
        }
    }
  });
  return tp;
}

// Levels of the adaptive lattice: texel (x, y) is on level s (a power of two <= step) when s is
// the largest such power dividing both x and y. Level `step` is evaluated; finer ones interpolate
// from their neighbours at distance s on the coarser lattice.
std::vector<std::vector<uint32_t>> latticeLevels(const TexelPoints& tp, uint32_t W, uint32_t H, uint32_t step) {
  int levels = 0;
  while ((1u << (levels + 1)) <= step) ++levels;
  std::vector<std::vector<uint32_t>> out(levels + 1);   // out[0]: stride `step`, then halves
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      if (tp.triangle[i] == ~0u) continue;
      int tz = levels;
      for (int k = 0; k < levels; ++k)
        if ((x >> k) & 1u || (y >> k) & 1u) {
          tz = k;
          break;
        }
      out[levels - tz].push_back(uint32_t(i));
    }
  return out;
}

// Up to 4 lattice neighbours of texel i on level stride s (from the coarser lattice).
int parentsOf(uint32_t i, uint32_t W, uint32_t H, uint32_t s, uint32_t* p) {
  const int x = int(i % W), y = int(i / W), S = int(s);
  const bool ox = (x / S) % 2 != 0, oy = (y / S) % 2 != 0;
  int dx[4], dy[4], n = 0;
  if (ox && oy) {
    const int ddx[4] = {-S, S, -S, S}, ddy[4] = {-S, -S, S, S};
    for (int k = 0; k < 4; ++k) dx[n] = ddx[k], dy[n++] = ddy[k];
  } else if (ox) {
    dx[0] = -S, dy[0] = 0, dx[1] = S, dy[1] = 0, n = 2;
  } else {
    dx[0] = 0, dy[0] = -S, dx[1] = 0, dy[1] = S, n = 2;
  }
  for (int k = 0; k < n; ++k) {
    const int px = x + dx[k], py = y + dy[k];
    if (px < 0 || py < 0 || px >= int(W) || py >= int(H)) return -1;
    p[k] = uint32_t(py) * W + uint32_t(px);
  }
  return n;
}

// Fills every touched texel that is not `good` from good texels of the same chart, ring by ring
// (each takes the mean of its good 8-neighbours of its chart, then counts as good). Returns the
// touched texels that no ring reached (their chart has no good texel).
size_t fillFromChart(const PageSplat& pg, std::vector<uint8_t> good, std::vector<std::vector<glm::vec3>>& value) {
  const uint32_t W = pg.width, H = pg.height;
  const size_t G = value.size();
  std::vector<uint32_t> pending;
  for (size_t i = 0; i < good.size(); ++i)
    if (pg.chart[i] && !good[i]) pending.push_back(uint32_t(i));
  std::vector<std::pair<uint32_t, std::vector<glm::vec3>>> ring;
  while (!pending.empty()) {
    ring.clear();
    std::vector<uint32_t> rest;
    for (uint32_t i : pending) {
      const int x = int(i % W), y = int(i / W);
      std::vector<glm::vec3> sum(G, glm::vec3(0));
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int px = x + dx, py = y + dy;
          if ((dx == 0 && dy == 0) || px < 0 || py < 0 || px >= int(W) || py >= int(H)) continue;
          const size_t j = size_t(py) * W + px;
          if (!good[j] || pg.chart[j] != pg.chart[i]) continue;
          for (size_t g = 0; g < G; ++g) sum[g] += value[g][j];
          ++n;
        }
      if (n == 0) {
        rest.push_back(i);
        continue;
      }
      for (auto& v : sum) v /= float(n);
      ring.emplace_back(i, std::move(sum));
    }
    if (ring.empty()) break;
    for (auto& [i, v] : ring) {
      for (size_t g = 0; g < G; ++g) value[g][i] = v[g];
      good[i] = 1;
    }
    pending.swap(rest);
  }
  for (uint32_t i : pending)
    for (size_t g = 0; g < G; ++g) value[g][i] = glm::vec3(0);
  return pending.size();
}

struct Gather {
  const Scene& scene;
  const PreparedMesh& mesh;
  const Atlas& atlas;
  std::vector<PageSplat>& pages;   // pass 2 turns their indirect into the radiance it reads
  const GatherOptions& o;
  size_t G = 0;
  int skyGroup = -1;
  std::vector<int> lightGroup;            // per light
  std::vector<Emitters> emitters;         // per group
  std::vector<glm::vec3> albedo;          // per prepared triangle (clamped)
  std::vector<float> texelWidth;          // per prepared triangle: a texel's side on it, scene units (0: no UV area)
  rad::ElementSet tris;                   // one element per prepared triangle (ids = triangles)
  std::unique_ptr<rad::RayScene> rays;
  float eps = 1e-5f;
  std::vector<glm::vec2> azimuths;        // azimuthTable of the largest ray set of a texel
  std::vector<TexelPoints> points;        // per page
  // Pass results, per page: [group][texel].
  std::vector<std::vector<std::vector<glm::vec3>>> direct, indirect;
  std::vector<std::vector<uint8_t>> valid;     // per page, per texel: 1 valid
  // Per page, per texel: light visibility class (a 32-bit hash: two classes alike by chance
  // only interpolate when their spread is small anyway).
  std::vector<std::vector<uint32_t>> signature;
  // Per page, per texel: the punctual lights seen (bit l: light l, Punctual::at's `visible`), when
  // every light is evaluated exactly (exactPunctual). An interpolated texel then takes its
  // neighbours' visibility but its own unshadowed falloff: the falloff is known everywhere without
  // a ray, and interpolating it flattened the peak under a point light (-3.6% straight below).
  std::vector<std::vector<uint64_t>> lightMask;
  bool exactPunctual = false;
  std::vector<std::vector<uint8_t>> done;      // per page, per texel (per pass)
  // Per page, per texel, pass 2: harmonic mean distance of the hemisphere's hits (Ward's R_i,
  // over the rays that hit: counting escaped rays as infinitely far made an open scene's reach
  // metres long and a cube's faces 13% off at 64^2); infinite when every ray escapes, 0 when
  // unknown (the GPU back end: never interpolated by Ward's rule).
  std::vector<std::vector<float>> reach;
  uint32_t stride = 1;                         // lattice stride of the batch being evaluated
  std::vector<std::vector<float>> floorLum;    // per page, per group: mean brightness of the pass's first level

  glm::vec3 position(uint32_t t, glm::vec2 b) const { return rad::baryToWorld(mesh, t, b); }

  // Index of the texel whose value the point (t, b) reads: its own texel on its page (when no
  // chart touches it, a numerical edge, pass 2's radiance there is its dilation source's).
  std::pair<uint32_t, size_t> texelOf(uint32_t t, glm::vec2 b) const {
    const uint32_t page = t < atlas.trianglePage.size() ? atlas.trianglePage[t] : 0;
    const PageSplat& pg = pages[page];
    const glm::vec2* uv = &atlas.cornerUV[3 * size_t(t)];
    const glm::vec2 q = ((1.0f - b.x - b.y) * uv[0] + b.x * uv[1] + b.y * uv[2]) *
                        glm::vec2(float(pg.width), float(pg.height));
    const uint32_t x = uint32_t(std::clamp(int(std::floor(q.x)), 0, int(pg.width) - 1));
    const uint32_t y = uint32_t(std::clamp(int(std::floor(q.y)), 0, int(pg.height) - 1));
    return {page, size_t(y) * pg.width + x};   // an untouched texel holds its dilation source's radiance
  }

  void setUp(const RadiosityResult& radiosity) {
    std::vector<std::string> names;
    for (const LightGroupResult& g : radiosity.groups) names.push_back(g.name);
    G = names.size();
    auto groupIndex = [&](const std::string& n) {
      auto it = std::find(names.begin(), names.end(), n);
      return it == names.end() ? -1 : int(it - names.begin());
    };
    lightGroup.assign(scene.lights.size(), -1);
    for (size_t l = 0; l < scene.lights.size(); ++l) {
      const Light& L = scene.lights[l];
      if (L.intensity > 0 && (L.color.x > 0 || L.color.y > 0 || L.color.z > 0)) lightGroup[l] = groupIndex(L.group);
    }
    if (scene.sky.x > 0 || scene.sky.y > 0 || scene.sky.z > 0) skyGroup = groupIndex("sky");
    // Punctual::at's rule for evaluating every light exactly; with at most 64 lights the bits of
    // its `visible` are the lights themselves.
    size_t lit = 0;
    for (int lg : lightGroup) lit += lg >= 0;
    exactPunctual = lit > 0 && scene.lights.size() <= 64 && (lit <= o.exactLights || o.lightSamples == 0);
    emitters.assign(G, {});
    albedo.resize(mesh.triangles.size());
    tris = rad::buildElements(mesh, std::numeric_limits<float>::infinity());
    tris.seeThroughMaterial = rad::seeThroughMaterials(scene);
    // The same reflectance as the solver's: the colour times the base-colour texture's mean.
    const std::vector<glm::vec3> rho = rad::reflectance(scene, rad::textureMeans(scene));
    for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
      const Material& m = scene.materials[mesh.triangleMaterial[t]];
      albedo[t] = rho[mesh.triangleMaterial[t]];
      if (m.emission.x > 0 || m.emission.y > 0 || m.emission.z > 0) {
        const int g = groupIndex(m.lightGroup);
        if (g < 0 || !(tris.area[t] > 0)) continue;
        Emitters& e = emitters[size_t(g)];
        e.triangle.push_back(t);
        e.area += tris.area[t];
        e.cdf.push_back(e.area);
      }
    }
    texelWidth.assign(mesh.triangles.size(), 0.0f);
    for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
      const uint32_t page = t < atlas.trianglePage.size() ? atlas.trianglePage[t] : 0;
      if (page >= pages.size() || 3 * size_t(t) + 2 >= atlas.cornerUV.size()) continue;
      const glm::vec2 size(float(pages[page].width), float(pages[page].height));
      const glm::vec2 a = atlas.cornerUV[3 * size_t(t)] * size, b = atlas.cornerUV[3 * size_t(t) + 1] * size,
                      c = atlas.cornerUV[3 * size_t(t) + 2] * size;
      const float uvArea = 0.5f * std::abs((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
      if (uvArea > 0 && tris.area[t] > 0) texelWidth[t] = std::sqrt(tris.area[t] / uvArea);
    }
    const double diag = mesh.boundsDiagonal > 0 ? mesh.boundsDiagonal : 1.0;
    eps = float(1e-5 * diag);
    rays = std::make_unique<rad::RayScene>(tris);
    // indirectRaysAt grows with the stride: the coarsest lattice casts the most rays.
    azimuths = azimuthTable(std::max({o.validityRays, o.validityConfirmRays, indirectRaysAt(o, latticeStep(o))}));
  }

  uint64_t rng(uint32_t page, size_t texel, uint32_t pass) const {
    return mix64(o.seed ^ mix64((uint64_t(page) << 40) ^ (uint64_t(texel) << 2) ^ pass));
  }

  // ---------------------------------------------------------------- pass 1: validity + direct
  void evalDirect(uint32_t page, size_t i, double& rayCount) {
    const uint32_t t = points[page].triangle[i];
    const glm::vec2 b = points[page].bary[i];
    const glm::vec3 p = position(t, b), n = tris.normal[t];
    const glm::vec3 org = p + eps * n;
    glm::vec3 tx, bx;
    basis(n, tx, bx);
    uint64_t h = rng(page, i, 1);
    // Validity: a point inside geometry or under a surface sees back faces.
    uint32_t backs = 0;
    const float r0 = unitFloat(h = mix64(h)), r1 = unitFloat(h = mix64(h));
    const HemisphereSet dirs(o.validityRays, r0, r1, n, tx, bx, azimuths);
    uint32_t near = 0;   // back faces nearer than the texel is wide
    auto castValidity = [&](const HemisphereSet& d, uint32_t count) {
      for (uint32_t k = 0; k < count; ++k) {
        const rad::RayScene::Hit hit = rays->intersectHit(org, d[k], 0.0f, 1e30f);
        if (hit.id != rad::RayScene::kBack) continue;
        ++backs;
        near += hit.t < texelWidth[t];
      }
      rayCount += count;
    };
    castValidity(dirs, o.validityRays);
    valid[page][i] = float(backs) <= o.invalidBackFraction * float(o.validityRays) ? 1 : 0;
    if (!valid[page][i]) {
      // A suspect: enclosed (inside a solid: every ray meets a back face), covered (its back
      // faces are nearer than the texel is wide: under a decal, the ceiling behind the Cornell
      // light 0.1 mm below it, a floor texel whose point lies a hair behind the wall it meets;
      // hidden or leaking, and filled so that neither bilinear filtering nor light from behind
      // the wall reaches the visible texels beside it), or behind one-sided panels with an
      // opening it sees the scene through (a cabin of single-sided panels behind glass: 78%
      // backs at the centre of its floor, which took the outside's values from its chart). More
      // rays, on their own stream so that the light samples below stay as they were, tell them
      // apart.
      uint64_t hc = rng(page, i, 3);
      const float c0 = unitFloat(hc = mix64(hc)), c1 = unitFloat(hc = mix64(hc));
      castValidity(HemisphereSet(o.validityConfirmRays, c0, c1, n, tx, bx, azimuths), o.validityConfirmRays);
      const uint32_t all = o.validityRays + o.validityConfirmRays, openings = all - backs;
      valid[page][i] = openings > o.validityOpenings && float(near) <= o.invalidBackFraction * float(all) ? 1 : 0;
    }
    // Punctual lights: exact, one shadow ray each (many lights: the significant ones exactly,
    // the rest sampled; punctual.h).
    std::vector<glm::vec3> out(G, glm::vec3(0));
    uint64_t visible = 0, blocked = 0;
    if (!scene.lights.empty()) {
      const rad::Punctual P{scene, *rays, lightGroup, G, eps, o.exactLights, o.lightSamples};
      rayCount += double(P.at(p, n, out.data(), &visible, &blocked));
    }
    uint64_t sig = mix64(visible);
    bool penumbra = false;
    // Emitting surfaces: stratified samples by area, one-sided (front faces emit).
    for (size_t g = 0; g < G; ++g) {
      const Emitters& e = emitters[g];
      if (e.triangle.empty() || o.areaLightSamples == 0) continue;
      const uint32_t N = o.areaLightSamples;
      h = mix64(h);   // (a third offset once picked the triangle; kept so the later streams stay put)
      const float s1 = unitFloat(h = mix64(h)), s2 = unitFloat(h = mix64(h));
      glm::vec3 sum(0);
      uint32_t seen = 0, tried = 0;
      for (uint32_t k = 0; k < N; ++k) {
        // One stratified 2D point over all emitting triangles together: its first coordinate picks
        // the triangle by area and, rescaled within that triangle's share, is the first coordinate
        // inside it. (Picking by k and placing by a Hammersley point of the same k correlated the
        // two: each texel saw only a rotated part of every triangle, per-texel grain of up to 2x
        // where the face's plane cuts the emitter.)
        glm::vec2 u = hammersley(k, N, s1, s2);
        const double target = double(u.x) * e.area;
        const size_t j = std::min(size_t(std::upper_bound(e.cdf.begin(), e.cdf.end(), target) - e.cdf.begin()),
                                  e.triangle.size() - 1);
        const uint32_t et = e.triangle[j];
        const double lo = j ? e.cdf[j - 1] : 0.0, share = e.cdf[j] - lo;
        u.x = share > 0 ? float(std::clamp((target - lo) / share, 0.0, 1.0)) : 0.5f;
        const float su = std::sqrt(u.x);
        const glm::vec2 eb(su * (1.0f - u.y), su * u.y);
        const glm::vec3 q = position(et, eb);
        glm::vec3 w = q - org;
        const float d2 = glm::dot(w, w);
        if (!(d2 > 0)) continue;
        const float d = std::sqrt(d2);
        w /= d;
        const float cr = glm::dot(n, w), ce = -glm::dot(tris.normal[et], w);
        if (cr <= 0 || ce <= 0) continue;
        ++tried;
        rayCount += 1;
        if (rays->occluded(org, w, 0.0f, d * (1.0f - 1e-4f))) continue;
        ++seen;
        sum += scene.materials[mesh.triangleMaterial[et]].emission * (cr * ce / d2);
      }
      out[g] += sum * float(e.area / N);
      const uint64_t cls = tried == 0 ? 0 : seen == 0 ? 1 : seen == tried ? 2 : 3;
      sig = mix64(sig ^ (cls << (2 * (g % 32))) ^ g);
      penumbra |= cls == 3;   // partly visible (the class is in the signature too)
    }
    // Bit 0 marks a penumbra; the other bits say which lights are seen, to compare neighbours.
    // Neighbours in the same penumbra class interpolate only when their spread is small
    // (interpDirect): across a penumbra the values change and the spread test sends it to rays.
    signature[page][i] = (uint32_t(sig ^ (sig >> 32)) & ~1u) | uint32_t(penumbra);
    if (exactPunctual) lightMask[page][i] = visible;
    for (size_t g = 0; g < G; ++g) direct[page][g][i] = out[g];
  }

  // Unshadowed irradiance per group of the lights in `mask` at texel i's point (no ray).
  void unshadowed(uint32_t page, size_t i, uint64_t mask, glm::vec3* out) const {
    for (size_t g = 0; g < G; ++g) out[g] = glm::vec3(0);
    const rad::Punctual P{scene, *rays, lightGroup, G, eps, o.exactLights, o.lightSamples};
    const uint32_t t = points[page].triangle[i];
    const glm::vec3 p = position(t, points[page].bary[i]), n = tris.normal[t];
    for (size_t li = 0; li < scene.lights.size(); ++li) {
      if (lightGroup[li] < 0 || !((mask >> li) & 1u)) continue;
      glm::vec3 H, dir;
      float tmax;
      if (P.reach(li, p, n, H, dir, tmax)) out[lightGroup[li]] += H;
    }
  }

  // The neighbours agree: in every light group, their spread is at most interpolationThreshold
  // of the larger of their brightest value and the group's mean brightness on the page
  // (floorLum), so noise in dim places, small next to what the page shows, does not force a
  // gather. Per group, since each group's lightmap is used on its own (render --weights): judged
  // on the sum, a spot's cone edge beside a bright sun was interpolated across, +46% there.
  bool spreadSmall(uint32_t page, const std::vector<std::vector<glm::vec3>>& v, const uint32_t* par, int n) const {
    for (size_t g = 0; g < G; ++g) {
      float lo = 1e30f, hi = -1e30f;
      for (int k = 0; k < n; ++k) {
        const float s = luminance(v[g][par[k]]);
        lo = std::min(lo, s);
        hi = std::max(hi, s);
      }
      if (!(hi - lo <= o.interpolationThreshold * std::max({hi, kFloorShare * floorLum[page][g], 1e-20f}) || hi <= 0))
        return false;
    }
    return true;
  }

  // The neighbours on the texel's own facet: those whose normal is within kSmoothNormalCos of
  // its own. On a curved part tessellated into facets, or at a crease inside a chart, a neighbour
  // across the edge has other light (its n.l, its hemisphere) and says nothing of this facet's.
  int sameFacet(uint32_t page, size_t i, const uint32_t* par, int n, uint32_t* out) const {
    const glm::vec3 ni = tris.normal[points[page].triangle[i]];
    int m = 0;
    for (int k = 0; k < n; ++k)
      if (glm::dot(tris.normal[points[page].triangle[par[k]]], ni) >= kSmoothNormalCos) out[m++] = par[k];
    return m;
  }

  // Interpolates from the neighbours on the texel's facet when every neighbour is valid, of its
  // chart and sees the lights as the others do (same signature), and those on its facet agree.
  // One neighbour alone (the other across a facet edge) is taken on the finest strides only,
  // where it is at most kExtrapolateStride texels away: there is no spread to judge it by.
  bool interpDirect(uint32_t page, size_t i, const uint32_t* par, int n) {
    const PageSplat& pg = pages[page];
    for (int k = 0; k < n; ++k) {
      const uint32_t j = par[k];
      if (!done[page][j] || !valid[page][j] || pg.chart[j] != pg.chart[i] ||
          signature[page][j] != signature[page][par[0]] ||
          (exactPunctual && lightMask[page][j] != lightMask[page][par[0]]))
        return false;
    }
    uint32_t use[4];
    const int m = sameFacet(page, i, par, n, use);
    if (m == 0 || (m == 1 && n > 1 && stride > kExtrapolateStride)) return false;
    if (!spreadSmall(page, direct[page], use, m)) return false;
    const uint64_t mask = exactPunctual ? lightMask[page][par[0]] : 0;
    if (mask) {
      // The neighbours' light other than the punctual lights, interpolated, plus the punctual
      // lights they see at the texel's own point.
      thread_local std::vector<glm::vec3> own, other;
      own.resize(G);
      other.resize(G);
      std::vector<glm::vec3> rest(G, glm::vec3(0));
      for (int k = 0; k < m; ++k) {
        unshadowed(page, use[k], mask, other.data());
        for (size_t g = 0; g < G; ++g) rest[g] += direct[page][g][use[k]] - other[g];
      }
      unshadowed(page, i, mask, own.data());
      for (size_t g = 0; g < G; ++g) direct[page][g][i] = own[g] + glm::max(rest[g] / float(m), glm::vec3(0));
    } else {
      for (size_t g = 0; g < G; ++g) {
        glm::vec3 s(0);
        for (int k = 0; k < m; ++k) s += direct[page][g][use[k]];
        direct[page][g][i] = s / float(m);
      }
    }
    valid[page][i] = 1;
    signature[page][i] = signature[page][par[0]];
    if (exactPunctual) lightMask[page][i] = mask;
    return true;
  }

  // ---------------------------------------------------------------- pass 2: indirect
  // Irradiance per group after one more bounce, from rays that read what the surfaces they land
  // on reflect: albedo * (per-texel direct + the coarse solution's indirect), sky where they escape.
  void evalIndirect(uint32_t page, size_t i, double& rayCount) {
    const uint32_t t = points[page].triangle[i];
    const glm::vec3 p = position(t, points[page].bary[i]), n = tris.normal[t];
    const glm::vec3 org = p + eps * n;
    glm::vec3 tx, bx;
    basis(n, tx, bx);
    uint64_t h = rng(page, i, 2);
    const float r0 = unitFloat(h = mix64(h)), r1 = unitFloat(h = mix64(h));
    const uint32_t N = indirectRaysAt(o, stride);
    std::vector<glm::vec3> sum(G, glm::vec3(0));
    uint32_t escaped = 0;
    double inverse = 0;   // sum of 1 / hit distance over the rays that hit
    const HemisphereSet dirs(N, r0, r1, n, tx, bx, azimuths);
    // The texels the rays land on are read after all rays are cast, each prefetched when its hit
    // is known: a read of a large page misses the caches, and the next ray's traversal hides it.
    struct Seen {
      uint32_t triangle, page;
      size_t texel;
    };
    thread_local std::vector<Seen> seen;
    seen.clear();
    for (uint32_t k = 0; k < N; ++k) {
      const glm::vec3 d = dirs[k];
      const rad::RayScene::Hit hit = rays->intersectHit(org, d, 0.0f, 1e30f);
      if (hit.id == rad::RayScene::kMiss) {
        ++escaped;
        continue;
      }
      inverse += 1.0 / std::max(double(hit.t), 1e-30);
      if (hit.id == rad::RayScene::kBack) continue;
      const auto [hp, hi] = texelOf(hit.id, glm::vec2(hit.u, hit.v));
      for (size_t g = 0; g < G; ++g) __builtin_prefetch(&pages[hp].indirect[g][hi]);
      seen.push_back({hit.id, hp, hi});
    }
    for (const Seen& x : seen) {
      const glm::vec3 rho = albedo[x.triangle];
      for (size_t g = 0; g < G; ++g)
        sum[g] += rho * pages[x.page].indirect[g][x.texel];
    }
    rayCount += N;
    reach[page][i] = inverse > 0 ? float(double(N - escaped) / inverse) : std::numeric_limits<float>::infinity();
    for (size_t g = 0; g < G; ++g) {
      glm::vec3 e = sum[g] / float(N);
      if (int(g) == skyGroup) e += kPi * scene.sky * (float(escaped) / float(N));
      indirect[page][g][i] = e;
    }
  }

  // Ward's error of predicting the irradiance at point p with normal n (a texel's) from texel
  // j's: distance over j's reach plus the normals' divergence (Ward, Rubinstein, Clear 1988).
  float wardError(uint32_t page, glm::vec3 p, glm::vec3 n, uint32_t j) const {
    const uint32_t tj = points[page].triangle[j];
    const float r = reach[page][j];
    if (!(r > 0)) return std::numeric_limits<float>::infinity();
    return glm::length(p - position(tj, points[page].bary[j])) / r +
           std::sqrt(std::max(0.0f, 1.0f - glm::dot(n, tris.normal[tj])));
  }

  // Interpolates when the neighbours agree (spread within interpolationThreshold, no crease), or
  // when each lies within interpolationError of the texel by Ward's measure: then the spread is
  // the rays' noise and averaging the neighbours is the better estimate. On the finest strides a
  // texel at a chart's edge, whose outer neighbour is off the chart, may take the inner ones alone
  // by Ward's measure (near a joint R is small and it is gathered); on coarser strides that
  // extrapolation spread the light of a chart's inside over its joints (Cornell box, +2-3% bands).
  bool interpIndirect(uint32_t page, size_t i, const uint32_t* par, int n) {
    const PageSplat& pg = pages[page];
    uint32_t use[4];
    int m = 0;
    for (int k = 0; k < n; ++k) {
      const uint32_t j = par[k];
      if (done[page][j] && valid[page][j] && pg.chart[j] == pg.chart[i]) use[m++] = j;
    }
    if (m == 0 || (m < n && (stride > kExtrapolateStride || !(o.interpolationError > 0)))) return false;
    uint32_t own[4];
    const int f = sameFacet(page, i, use, m, own);
    bool ok = m == n && f == m && spreadSmall(page, indirect[page], par, n);
    if (!ok && o.interpolationError > 0) {
      // Ward's rule over the neighbours on the texel's facet (sameFacet): each must be within
      // the error; one across a facet edge is left out rather than forcing a gather (on curved
      // parts of flat facets most gathers were of texels beside a facet edge).
      const uint32_t ti = points[page].triangle[i];
      const glm::vec3 p = position(ti, points[page].bary[i]), ni = tris.normal[ti];
      ok = f > 0;
      for (int k = 0; k < f && ok; ++k) ok = wardError(page, p, ni, own[k]) <= o.interpolationError;
      if (ok) {
        std::copy(own, own + f, use);
        m = f;
      }
    }
    if (!ok) return false;
    float r = std::numeric_limits<float>::infinity();
    for (int k = 0; k < m; ++k) r = std::min(r, reach[page][use[k]]);
    reach[page][i] = r;   // finer levels judge against the nearest of them
    for (size_t g = 0; g < G; ++g) {
      glm::vec3 s(0);
      for (int k = 0; k < m; ++k) s += indirect[page][g][use[k]];
      indirect[page][g][i] = s / float(m);
    }
    return true;
  }

  // Mean luminance per group of direct + indirect over the given texels.
  std::vector<float> meanLevel(uint32_t page, const std::vector<uint32_t>& list) const {
    std::vector<double> s(G, 0.0);
    size_t n = 0;
    for (uint32_t i : list) {
      if (!valid[page][i]) continue;
      for (size_t g = 0; g < G; ++g) s[g] += luminance(direct[page][g][i] + indirect[page][g][i]);
      ++n;
    }
    std::vector<float> m(G, 0.0f);
    for (size_t g = 0; g < G; ++g) m[g] = n ? float(s[g] / double(n)) : 0.0f;
    return m;
  }

  // Runs one adaptive pass over every page, level by level. Per level, first the CPU decides
  // which texels interpolate (in parallel: they read coarser levels only), then the rest are
  // evaluated as one batch by `evalBatch(page, texels, rays)` (Embree in parallel, or GPU
  // hemicubes), each writing only its own texel: the result does not depend on scheduling.
  template <class EvalBatch, class Interp, class Skip>
  void adaptive(const char* stage, double base, double span, EvalBatch evalBatch, Interp interp, Skip skip,
                size_t& evaluated, size_t& interpolatedCount, double& rayCount, const Progress& progress) {
    const uint32_t step = latticeStep(o);
    for (uint32_t page = 0; page < pages.size(); ++page) {
      const PageSplat& pg = pages[page];
      done[page].assign(size_t(pg.width) * pg.height, 0);
      const auto levels = latticeLevels(points[page], pg.width, pg.height, step);
      uint32_t s = step;
      for (size_t L = 0; L < levels.size(); ++L, s = std::max(1u, s / 2)) {
        const std::vector<uint32_t>& list = levels[L];
        stride = s;
        enum : uint8_t { kSkipped, kInterpolated, kEvaluate };
        std::vector<uint8_t> what(list.size(), kSkipped);
        const size_t chunks = (list.size() + kChunk - 1) / kChunk;
        rad::parallelFor(chunks, o.threads, [&](size_t c) {
          uint32_t par[4];
          for (size_t k = c * kChunk; k < std::min(list.size(), (c + 1) * kChunk); ++k) {
            const uint32_t i = list[k];
            if (skip(page, i)) continue;
            if (L > 0) {
              const int np = parentsOf(i, pg.width, pg.height, s, par);
              if (np > 0 && interp(page, i, par, np)) {
                what[k] = kInterpolated;
                continue;
              }
            }
            what[k] = kEvaluate;
          }
        });
        std::vector<uint32_t> toEvaluate;
        for (size_t k = 0; k < list.size(); ++k) {
          if (what[k] == kInterpolated) ++interpolatedCount;
          if (what[k] == kEvaluate) toEvaluate.push_back(list[k]);
        }
        evalBatch(page, toEvaluate, rayCount);
        evaluated += toEvaluate.size();
        // Mark this level done only now: its texels never read each other.
        for (uint32_t i : list)
          if (!skip(page, i)) done[page][i] = 1;
        if (L == 0) floorLum[page] = meanLevel(page, list);
        report(progress, stage,
               base + span * (double(page) + double(L + 1) / double(levels.size())) / double(pages.size()));
      }
    }
  }

  // A batch on CPU threads: eval(page, texel, rays) per texel, chunks in parallel.
  template <class Eval>
  void cpuBatch(uint32_t page, const std::vector<uint32_t>& toEvaluate, double& rayCount, Eval eval) const {
    const size_t chunks = (toEvaluate.size() + kChunk - 1) / kChunk;
    std::vector<double> rays(chunks, 0);
    rad::parallelFor(chunks, o.threads, [&](size_t c) {
      for (size_t k = c * kChunk; k < std::min(toEvaluate.size(), (c + 1) * kChunk); ++k) eval(page, toEvaluate[k], rays[c]);
    });
    for (double r : rays) rayCount += r;   // whole numbers: exact in any order
  }

  // ---------------------------------------------------------------- pass 2 on the GPU
  std::unique_ptr<GpuGather> gpuGather;

  // After pass 1: the radiance atlas the hemicubes read, per page and group the irradiance a
  // hit on each texel reflects (direct + the coarse indirect), with the dilation seeds resolved
  // as texelOf resolves them, so that a fragment reads what a ray of the CPU back end would.
  void setUpGpu(gpu::Context& ctx) {
    std::vector<glm::uvec2> sizes;
    std::vector<std::vector<std::vector<glm::vec3>>> irr(pages.size());
    for (uint32_t p = 0; p < pages.size(); ++p) {
      const PageSplat& pg = pages[p];
      sizes.emplace_back(pg.width, pg.height);
      const size_t texels = size_t(pg.width) * pg.height;
      irr[p].assign(G, std::vector<glm::vec3>(texels));
      for (size_t i = 0; i < texels; ++i) {
        const size_t r = !pg.chart[i] && pg.seed[i] ? pg.seed[i] - 1 : i;
        for (size_t g = 0; g < G; ++g) irr[p][g][i] = pg.indirect[g][r];
      }
    }
    const double diag = mesh.boundsDiagonal > 0 ? mesh.boundsDiagonal : 1.0;
    // Near plane and far plane as the form-factor hemicubes set them (radiosity.cpp).
    gpuGather = std::make_unique<GpuGather>(ctx, tris, atlas, albedo, sizes, G, o.hemicubeResolution,
                                            float(2e-5 * diag), float(1e4 * diag));
    gpuGather->setRadiance(irr);
  }

  // The indirect pass of a batch of texels by GPU hemicubes: the eye eps above the texel's
  // point, the frame from its normal (as the CPU back end's rays).
  void gpuIndirect(uint32_t page, const std::vector<uint32_t>& toEvaluate) {
    std::vector<rad::Frame> frames(toEvaluate.size());
    for (size_t k = 0; k < toEvaluate.size(); ++k) {
      const uint32_t t = points[page].triangle[toEvaluate[k]];
      rad::Frame& f = frames[k];
      f.n = tris.normal[t];
      basis(f.n, f.t, f.b);
      f.eye = position(t, points[page].bary[toEvaluate[k]]) + eps * f.n;
    }
    const std::vector<glm::vec4> res = gpuGather->gather(frames);
    for (size_t k = 0; k < toEvaluate.size(); ++k)
      for (size_t g = 0; g < G; ++g) {
        const glm::vec4 v = res[k * G + g];
        glm::vec3 e(v);
        if (int(g) == skyGroup) e += kPi * scene.sky * v.w;
        indirect[page][g][toEvaluate[k]] = e;
      }
  }
};

}  // namespace

uint32_t indirectRaysAt(const GatherOptions& options, uint32_t stride) {
  const uint32_t k = options.indirectRaysStride ? std::max(1u, stride / options.indirectRaysStride) : 1u;
  return uint32_t(std::min<uint64_t>(uint64_t(options.indirectRays) * k, 1u << 20));
}

bool gatherOnGpu(const GatherOptions& options, const std::string& deviceType, size_t triangles) {
  return options.backend == GatherBackend::Gpu ||
         (options.backend == GatherBackend::Auto && deviceType != "cpu" && triangles <= options.gpuMaxTriangles);
}

std::vector<std::vector<std::vector<glm::vec3>>> finalGather(gpu::Context& gpu, const Scene& scene,
                                                             const PreparedMesh& mesh, const Atlas& atlas,
                                                             const RadiosityResult& radiosity,
                                                             std::vector<PageSplat>& pages,
                                                             const GatherOptions& options, LightmapReport& report,
                                                             const Progress& progress) {
  const auto t0 = Clock::now();
  const uint32_t res = options.hemicubeResolution;
  if (res < 8 || res > 1024 || res % 2)
    throw Error("GatherOptions::hemicubeResolution must be even in 8..1024 (got " + std::to_string(res) + ")");
  // 0 rays averaged 0 / 0 into every texel (a black lightmap, direct light included); a lattice
  // stride that is not a power of two skips texels between its levels.
  if (options.indirectRays == 0) throw Error("GatherOptions::indirectRays must be >= 1");
  if (options.interpolationStep == 0 || (options.interpolationStep & (options.interpolationStep - 1)) != 0)
    throw Error("GatherOptions::interpolationStep must be a power of two (got " + std::to_string(options.interpolationStep) + ")");
  // A raster hemicube per texel beats rays on a GPU; on a CPU device (lavapipe) the rasteriser
  // runs on the same cores as Embree and is much slower (docs/RADIOSITY.md, "Final gather").
  const bool onGpu = gatherOnGpu(options, gpu.info().type, mesh.triangles.size());
  report.backend = onGpu ? "gpu" : "cpu";
  Gather g{scene, mesh, atlas, pages, options};
  g.setUp(radiosity);
  const size_t G = g.G, P = pages.size();
  g.points.resize(P);
  g.direct.resize(P);
  g.indirect.resize(P);
  g.valid.resize(P);
  g.signature.resize(P);
  g.lightMask.resize(P);
  g.done.resize(P);
  g.reach.resize(P);
  g.floorLum.assign(P, std::vector<float>(g.G, 0.0f));
  // The per-texel arrays, each allocated and zeroed by its own task: first touches of fresh
  // memory cost about 2.5 s per GiB on the 2-core machine of the benchmarks (page faults).
  for (uint32_t p = 0; p < P; ++p) {
    const size_t texels = size_t(pages[p].width) * pages[p].height;
    rad::parallelFor(6, options.threads, [&](size_t task) {
      switch (task) {
        case 0: g.points[p] = texelPoints(mesh, atlas, pages[p], p, options.threads); break;
        case 1: g.direct[p].assign(G, std::vector<glm::vec3>(texels, glm::vec3(0))); break;
        case 2: g.indirect[p].assign(G, std::vector<glm::vec3>(texels, glm::vec3(0))); break;
        case 3:
          g.signature[p].assign(texels, 0);
          if (g.exactPunctual) g.lightMask[p].assign(texels, 0);
          break;
        case 4: g.reach[p].assign(texels, 0.0f); break;
        default: g.valid[p].assign(texels, 0); break;
      }
    });
    for (size_t i = 0; i < texels; ++i) report.texels += pages[p].chart[i] != 0;
  }
  size_t interpolatedDirect = 0;
  g.adaptive(
      "lightmap: direct light", 0.0, 0.3,
      [&](uint32_t p, const std::vector<uint32_t>& toEvaluate, double& r) {
        g.cpuBatch(p, toEvaluate, r, [&](uint32_t q, size_t i, double& rr) { g.evalDirect(q, i, rr); });
      },
      [&](uint32_t p, size_t i, const uint32_t* par, int n) { return g.interpDirect(p, i, par, n); },
      [](uint32_t, size_t) { return false; }, report.directEvaluated, interpolatedDirect, report.rays, progress);
  for (uint32_t p = 0; p < P; ++p) {
    for (size_t i = 0; i < g.valid[p].size(); ++i) report.invalid += pages[p].chart[i] && !g.valid[p][i];
    fillFromChart(pages[p], g.valid[p], g.direct[p]);
  }
  // What a hit on a touched texel reflects per unit albedo: its direct irradiance plus pi times
  // the coarse solution's indirect (the splat's lightmap value), in one array so that a ray
  // reads one place of a large page.
  // Texels no chart touches take their dilation source's value, so that a ray reads one array.
  for (uint32_t p = 0; p < P; ++p)
    for (size_t k = 0; k < G; ++k) {
      std::vector<glm::vec3>& v = pages[p].indirect[k];
      for (size_t i = 0; i < v.size(); ++i)
        if (pages[p].chart[i]) v[i] = g.direct[p][k][i] + kPi * v[i];
      for (size_t i = 0; i < v.size(); ++i)
        if (!pages[p].chart[i] && pages[p].seed[i]) v[i] = v[pages[p].seed[i] - 1];
    }
  if (onGpu) g.setUpGpu(gpu);
  g.adaptive(
      "lightmap: final gather", 0.3, 0.7,
      [&](uint32_t p, const std::vector<uint32_t>& toEvaluate, double& r) {
        if (onGpu) {
          g.gpuIndirect(p, toEvaluate);
          report.hemicubes += toEvaluate.size();
        } else {
          g.cpuBatch(p, toEvaluate, r, [&](uint32_t q, size_t i, double& rr) { g.evalIndirect(q, i, rr); });
        }
      },
      [&](uint32_t p, size_t i, const uint32_t* par, int n) { return g.interpIndirect(p, i, par, n); },
      [&](uint32_t p, size_t i) { return !g.valid[p][i]; }, report.gathered, report.interpolated, report.rays,
      progress);
  std::vector<std::vector<std::vector<glm::vec3>>> out(P);
  for (uint32_t p = 0; p < P; ++p) {
    out[p].assign(G, {});
    for (size_t k = 0; k < G; ++k) {
      out[p][k] = std::move(g.direct[p][k]);
      for (size_t i = 0; i < out[p][k].size(); ++i) out[p][k][i] += g.indirect[p][k][i];
    }
    report.unfilled += fillFromChart(pages[p], g.valid[p], out[p]);
  }
  if (g.gpuGather) report.secondsGpu += g.gpuGather->seconds();
  report.secondsGather += since(t0);
  return out;
}

}  // namespace radatlas::lightmap
