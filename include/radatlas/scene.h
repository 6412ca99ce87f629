// radatlas: the scene as imported, before any processing. Plain arrays, world space less
// Scene::origin (0 unless the model lies far from 0).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace radatlas {

/// An image used by a material. Either a path on disk (resolved, absolute or relative to the
/// working directory) or encoded bytes (PNG/JPEG) embedded by a glTF/GLB file.
struct Texture {
  std::string uri;                  // path on disk, or "" when embedded
  std::vector<uint8_t> encoded;     // embedded PNG/JPEG bytes, or empty
  std::string mimeType;             // "image/png", "image/jpeg", or ""
};

/// A diffuse material. Colours are linear RGB. Emission is in W/(sr m^2) (radiance, scene
/// units): a surface with emission e emits exitance pi*e per unit area.
struct Material {
  std::string name;
  glm::vec3 albedo{0.8f};           // diffuse reflectance (MTL Kd, glTF baseColorFactor.rgb)
  int albedoTexture = -1;           // index into Scene::textures, or -1
  glm::vec3 emission{0.0f};         // MTL Ke; glTF emissiveFactor * emissive_strength
  int emissionTexture = -1;         // index into Scene::textures, or -1
  // Share of the light reaching the surface that it stops, 1 for opaque: MTL d (or 1 - Tr); glTF
  // baseColorFactor.a under alphaMode BLEND, 1 under OPAQUE, 0 or 1 by alphaCutoff under MASK,
  // times 1 - KHR_materials_transmission's transmissionFactor. See letsLightThrough.
  float opacity = 1.0f;
  std::string lightGroup = "default";  // light group of this material's emission
};

/// Materials under this opacity (glass, cut-outs) let light through: see letsLightThrough.
constexpr float kSeeThroughOpacity = 0.5f;

/// Whether a material lets light through: opacity under kSeeThroughOpacity and no emission. Its
/// surfaces then neither block nor reflect light for every other surface (shadow rays, form
/// factors, the final gather and the sky pass them), and they receive light themselves. Light
/// passes whole, not attenuated by the opacity. Emitters always stop light: a light source stays
/// visible.
inline bool letsLightThrough(const Material& m) {
  return m.opacity < kSeeThroughOpacity && !(m.emission.x > 0.0f || m.emission.y > 0.0f || m.emission.z > 0.0f);
}

/// A punctual light (glTF KHR_lights_punctual, or a lights file).
/// Point/spot intensity is in candela (W/sr in scene units: lm are treated as W), directional
/// in lux (W/m^2 on a surface facing the light). Colour multiplies intensity.
struct Light {
  enum class Type { Point, Spot, Directional };
  Type type = Type::Point;
  std::string name;
  glm::vec3 position{0.0f};                // world space less Scene::origin, scene units (point, spot)
  glm::vec3 direction{0.0f, -1.0f, 0.0f};  // the direction light travels (spot, directional); any non-zero length
  glm::vec3 color{1.0f};
  float intensity = 1.0f;
  float innerConeAngle = 0.0f;      // radians, spot only (glTF's default: 0)
  float outerConeAngle = 0.7853982f;  // radians, spot only (glTF's default: pi/4, 45 degrees)
  float range = 0.0f;               // scene units; 0 means infinite (no range window), as in glTF
  std::string group = "default";    // light group (docs/LIGHTS.md)
};

/// One imported object: a triangle mesh in world space less Scene::origin (node transforms
/// already applied).
/// Corner arrays hold 3 entries per triangle (corner k of triangle t at 3*t+k), or are empty.
struct Object {
  std::string name;
  std::vector<glm::vec3> positions;
  std::vector<glm::uvec3> triangles;       // indices into positions
  std::vector<glm::vec3> cornerNormals;    // 3 per triangle, or empty
  // Material UVs, 3 per triangle, or empty: glTF's convention (v = 0 on the image's top row), so
  // TEXCOORD_0 as stored and OBJ vt as (u, 1 - v); texture placement (KHR_texture_transform,
  // MTL -s/-o) already applied.
  std::vector<glm::vec2> cornerUVs;
  /// Lightmap UVs a file already carries (glTF TEXCOORD_1, as radatlas writes them), 3 per
  /// triangle; empty unless every primitive of the object has them. Not used by the pipeline
  /// (it makes its own atlas); loadBake reads a bake's scene.glb through them.
  std::vector<glm::vec2> cornerLightmapUVs;
  std::vector<uint32_t> triangleMaterial;  // index into Scene::materials, 1 per triangle
  std::vector<uint32_t> triangleFace;      // index of the input polygon each triangle came from
};

/// A pinhole camera (the preview renderer's default view, e.g. the published Cornell camera).
/// eye and target in world space less Scene::origin (scene units); up need be neither unit nor orthogonal to the view,
/// only not parallel to it.
struct Camera {
  glm::vec3 eye{0.0f}, target{0.0f, 0.0f, -1.0f}, up{0.0f, 1.0f, 0.0f};
  float verticalFovDegrees = 40.0f;  // full vertical field of view, degrees, in (0, 180)
};

/// Everything an importer returns.
struct Scene {
  std::string source;                // file the scene came from, or "builtin:cornell"
  std::vector<Object> objects;
  std::vector<Material> materials;   // at least one (a default grey) when objects exist
  std::vector<Texture> textures;
  std::vector<Light> lights;
  glm::vec3 sky{0.0f};               // uniform sky radiance, W/(sr m^2)
  std::string unit;                  // length unit of positions when the file says it ("m": glTF), else ""
  /// World position of every position's (0, 0, 0): a point is at origin + position, lights and
  /// the camera too. Floats hold 24 bits: a model a few metres across placed 300 km from 0 (a
  /// georeferenced building) would keep 3 cm of its shape in world floats, so the importers
  /// subtract a whole-unit origin in double before they round to float: on each axis, the coordinate
  /// of the first vertex a face uses, rounded to an integer when its magnitude is at least 16384
  /// units (there a float's step is 1/512 unit), else 0. Exports add it back (OBJ: in the printed
  /// coordinates; glTF: as each node's translation).
  glm::dvec3 origin{0.0};

  /// World position of a scene position (origin + p), and back (rounded to float).
  glm::dvec3 world(const glm::vec3& p) const { return origin + glm::dvec3(p); }
  glm::vec3 local(const glm::dvec3& w) const { return glm::vec3(w - origin); }
  std::optional<Camera> camera;
  /// Import warnings, one line each, in file order (skipped points/lines, missing material
  /// libraries or textures, ...): things that were tolerated rather than refused.
  std::vector<std::string> warnings;
  /// Files the import read besides `source` (MTL libraries, glTF external buffers and images),
  /// so that a command can refuse to write over one of its inputs.
  std::vector<std::string> inputFiles;

  /// Sum of the objects' triangle counts. Cost: O(objects).
  size_t triangleCount() const {
    size_t n = 0;
    for (const Object& o : objects) n += o.triangles.size();
    return n;
  }
};

}  // namespace radatlas
