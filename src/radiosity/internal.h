// Internal pieces of the radiosity stage, shared by its .cpp files and its tests: the element
// set (triangle quadtrees), the Embree ray scene, hemicube geometry and the form-factor rows.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "gpu/context.h"
#include "radatlas/radiosity.h"

namespace radatlas::rad {

// ------------------------------------------------------------------ elements

/// The leaves of every triangle's quadtree with their world-space geometry. Element i of
/// `elements` has corners[i], normal[i] (the prepared triangle's geometric normal), area[i].
/// Order: by prepared triangle, then depth-first in the quadtree (children 0..3 as made by
/// childBary), so the same mesh and options always give the same list.
struct ElementSet {
  std::vector<Element> elements;
  std::vector<std::array<glm::vec3, 3>> corners;
  std::vector<glm::vec3> normal, centroid;
  std::vector<float> area;
  std::vector<uint32_t> material;   // Scene::materials index
  std::vector<uint8_t> level;       // quadtree depth below the prepared triangle
  // Per Scene::materials index: 1 when the material lets light through (letsLightThrough): its
  // elements are then neither occluders nor seen, by rays and hemicubes alike. Empty: every
  // material stops light.
  std::vector<uint8_t> seeThroughMaterial;
  bool seeThrough(size_t i) const {
    return material[i] < seeThroughMaterial.size() && seeThroughMaterial[material[i]] != 0;
  }
  size_t size() const { return elements.size(); }
};

/// ElementSet::seeThroughMaterial for `scene`: empty when every material stops light.
std::vector<uint8_t> seeThroughMaterials(const Scene& scene);

/// Bary corners of child k (0..3) of a sub-triangle: three corner children and the centre one.
std::array<glm::vec2, 3> childBary(const std::array<glm::vec2, 3>& b, int k);

/// Uniform quadtree subdivision of every prepared triangle until its longest edge is at most
/// maxEdge (depth capped at 12). Precondition: mesh arrays consistent (checked by the caller).
ElementSet buildElements(const PreparedMesh& mesh, float maxEdge);

/// Replaces every element with split[i] != 0 by its 4 children, in place of the parent (so the
/// relative order of the others is kept). Returns, per old element, its first new index.
std::vector<uint32_t> splitElements(const PreparedMesh& mesh, ElementSet& set, const std::vector<uint8_t>& split);

/// World position of a barycentric point (b1, b2) of prepared triangle t.
glm::vec3 baryToWorld(const PreparedMesh& mesh, uint32_t t, glm::vec2 b);

// ------------------------------------------------------------------ Embree

/// Embree 3 scene over the elements that stop light (ElementSet::seeThrough ones are left out, so
/// rays pass them); ids are element ids (the same as the hemicube item buffer).
class RayScene {
 public:
  explicit RayScene(const ElementSet& set);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;
  /// Nearest hit in (tnear, tfar) along o + t*d; returns the element id, kMiss, or kBack when
  /// the nearest surface faces away from the ray origin (it blocks but is not seen).
  uint32_t intersect(glm::vec3 o, glm::vec3 d, float tnear, float tfar) const;
  /// Rays in bulk (count <= any): ids into out. Threads: callers split the work.
  void intersectMany(const glm::vec3& o, const glm::vec3* dirs, size_t count, float tnear, float tfar,
                     uint32_t* out) const;
  bool occluded(glm::vec3 o, glm::vec3 d, float tnear, float tfar) const;
  /// Nearest hit with its barycentric coordinates (b1, b2) = (u, v) on element `id` (kMiss /
  /// kBack as for intersect) and its distance t.
  struct Hit {
    uint32_t id = kMiss;
    float u = 0, v = 0, t = 0;
  };
  Hit intersectHit(glm::vec3 o, glm::vec3 d, float tnear, float tfar) const;
  static constexpr uint32_t kMiss = 0xFFFFFFFFu, kBack = 0xFFFFFFFEu;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Sets flush-to-zero / denormals-are-zero for the calling thread (Embree's advice).
/// Per texture: the mean of its pixels in linear RGB (sRGB decoded), or -1 where it is not a
/// material's base-colour texture or cannot be read or decoded (src/radiosity/albedo.cpp).
std::vector<glm::vec3> textureMeans(const Scene& scene);
/// Per material: the reflectance light bounces with, albedo x its texture's mean (textureMeans;
/// the albedo alone where there is none), clamped to [0, 1].
std::vector<glm::vec3> reflectance(const Scene& scene, const std::vector<glm::vec3>& textureMeans);

void enableFlushToZero();

/// core/parallel.h's parallelFor with flush-to-zero set in every thread (Embree's advice): fn(i)
/// for i in [0, n) on `threads` threads (0 = hardware concurrency); each index once. Results must
/// be written by index so the outcome does not depend on scheduling.
void parallelFor(size_t n, unsigned threads, const std::function<void(size_t)>& fn);

/// Independent Monte Carlo estimate of the area-to-area form factor from the surface made of
/// elements `from` to the surface made of elements `to`: points uniform by area on `from`,
/// cosine-distributed directions, F = fraction of rays whose first hit is in `to` (front side).
/// Stratified, seeded: deterministic. Standard error about sqrt(F(1-F)/samples).
double monteCarloFormFactor(const ElementSet& set, const RayScene& rays, const std::vector<uint32_t>& from,
                            const std::vector<uint32_t>& to, size_t samples, uint64_t seed = 1);

// ------------------------------------------------------------------ hemicubes

/// Hemicube of resolution R: a top face R x R and four side faces R x R/2 (the upper halves),
/// stored as a strip R wide and 3R high: rows [0,R) top, then side s at rows R + s*R/2.
/// Delta form factors are fixed point: ints summing exactly to kFixedOne over the strip, so
/// that per-element sums are exact integer additions (deterministic in any order).
struct HemicubeLayout {
  static constexpr uint32_t kFixedOne = 1u << 30;
  uint32_t R = 0, width = 0, height = 0;
  std::vector<uint32_t> dff;                // width*height
  explicit HemicubeLayout(uint32_t resolution);
  size_t pixels() const { return size_t(width) * height; }
};

/// The hemicube frame of element i: eye just above the centroid, n the normal, t along the
/// first edge, b = cross(n, t).
struct Frame {
  glm::vec3 eye, t, b, n;
};
Frame frameOf(const ElementSet& set, size_t i, float offset);

/// Axes of hemicube face `face` (0 = top, 1..4 = the sides in strip order) of frame f: the
/// raster back ends (form factors, the lightmap's final gather) draw with these, the ray back
/// end casts pixelDirection, which uses the same axes.
void hemicubeFaceAxes(const Frame& f, int face, glm::vec3& forward, glm::vec3& right, glm::vec3& up);
/// The projection of one hemicube face, as shaders/hemicube_project.glsl reads it (the first 80
/// bytes of every hemicube push block): eye, right, up, forward; params = (sy, oy, near, far).
struct HemicubeFaceView {
  glm::vec4 eye, right, up, fwd, params;
};
HemicubeFaceView hemicubeFaceView(const Frame& f, int face, float nearPlane, float farPlane);
/// Sets the viewport and scissor of face `face` of the hemicube in tile (tx, ty) of a batch image
/// laid out by L (top face R x R, then the 4 half side faces below it).
void setHemicubeFaceViewport(VkCommandBuffer cmd, const HemicubeLayout& L, uint32_t tx, uint32_t ty, int face);

/// Direction (not normalised; its component along the face's forward axis is 1) of the centre
/// of strip pixel (x, y). Both visibility back ends use exactly this mapping.
glm::vec3 pixelDirection(const Frame& f, const HemicubeLayout& L, uint32_t x, uint32_t y);

/// Sparse form-factor rows: row i lists F_ij (gathering: from element i's hemicube) for the
/// elements j it sees, j increasing. sky[i] = fraction of i's hemicube that sees nothing.
struct FormFactorRows {
  std::vector<uint64_t> rowStart{0};
  std::vector<uint32_t> col;
  std::vector<float> value;
  std::vector<float> sky;
  size_t rows() const { return rowStart.size() - 1; }
  void append(const std::vector<std::pair<uint32_t, uint32_t>>& fixedEntries, uint32_t skyFixed);
  /// The rows after splitElements: element i with split[i] became elements first[i] .. first[i]+3,
  /// whose rows are the next 4 rows of `fresh` (in order); every other row keeps its form factors,
  /// a split column shared equally by its 4 children (midpoint children have equal areas).
  FormFactorRows afterSplit(const std::vector<uint8_t>& split, const std::vector<uint32_t>& first,
                            const FormFactorRows& fresh) const;
};

struct HemicubeParams {
  uint32_t resolution = 128;
  float eyeOffset = 1e-5f, nearPlane = 1e-4f, farPlane = 1e4f;
  unsigned threads = 0;
};

/// Form-factor rows for elements `which` (in that order) by Embree ray casting of every
/// hemicube pixel. Cost: which.size() * 3R^2 rays.
FormFactorRows hemicubeRowsCpu(const ElementSet& set, const RayScene& rays, const std::vector<uint32_t>& which,
                               const HemicubeParams& p);

/// The same rows rendered by the GPU: element triangles rasterised into an R32_UINT item strip
/// per hemicube (depth tested), many hemicubes per submission, reduced per element by a compute
/// shader with integer atomics.
class GpuHemicubes {
 public:
  GpuHemicubes(gpu::Context& ctx, const ElementSet& set, const HemicubeParams& p);
  ~GpuHemicubes();
  FormFactorRows rows(const std::vector<uint32_t>& which);
  double gpuSeconds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ------------------------------------------------------------------ solve units

/// What the solver works on (units.cpp): clusters of elements of unsplit small triangles (same
/// material, normal cone and cube of side maxEdge), every other element alone.
struct Units {
  std::vector<uint32_t> of;         // per element: its unit
  std::vector<uint32_t> rep;        // per unit: the element whose hemicube is the unit's row
  std::vector<float> area;          // per unit: sum of its elements' areas
  std::vector<uint32_t> material;   // per unit
  bool trivial = true;              // every unit is one element and of[i] == i
  size_t size() const { return area.size(); }
};

/// The units buildElements(mesh, maxEdge) would give, counted without building them. Cost: O(n).
uint64_t countUnits(const PreparedMesh& mesh, float maxEdge, glm::vec3 bmin);
/// Units of an element set (order: by first element). Deterministic. Cost: O(n) expected.
Units buildUnits(const ElementSet& set, float maxEdge, glm::vec3 bmin);
/// Rows with element columns -> rows with unit columns (entries of one unit summed, ascending).
FormFactorRows aggregateColumns(const FormFactorRows& rows, const Units& units);

// ------------------------------------------------------------------ solver

/// Per-group inputs of the gathering iteration B = Le + rho * (Hd + F B), per element, RGB.
struct GroupInput {
  std::vector<glm::vec3> exitance;   // pi * emission
  std::vector<glm::vec3> direct;     // irradiance from punctual lights and sky (Hd)
};

struct JacobiResult {
  std::vector<std::vector<glm::vec3>> B, H;   // per group, per element
  std::vector<double> residuals;                    // all groups together: the stopping rule
  std::vector<std::vector<double>> groupResiduals;  // per group, its own unshot / initial power
  size_t iterations = 0;
};

/// Jacobi iterations from B0 = Le + rho*Hd, all groups together, until the unshot power of the
/// last iteration summed over groups is below tolerance * sum of initial power, or `bounces`
/// iterations when bounces > 0, or maxIterations. gpuCtx == nullptr: on the CPU.
JacobiResult solveJacobi(gpu::Context* gpuCtx, const FormFactorRows& F, const std::vector<glm::vec3>& rho,
                         const std::vector<float>& area, const std::vector<GroupInput>& groups, double tolerance,
                         uint32_t bounces, uint32_t maxIterations, unsigned threads = 0);

}  // namespace radatlas::rad
