// Small meshes built in code for the atlas tests (no files needed).
#pragma once
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <vector>

#include <glm/glm.hpp>

#include "radatlas/mesh.h"
#include "radatlas/scene.h"

namespace radatlas::test {

/// A PreparedMesh straight from positions and triangles (already manifold): neighbours from
/// opposite half-edges, one object, one material unless `materials` is given.
inline PreparedMesh makePrepared(const std::vector<glm::vec3>& pos, const std::vector<glm::uvec3>& tris,
                                 const std::vector<uint32_t>& materials = {}) {
  PreparedMesh m;
  m.positions = pos;
  m.vertexWeld.resize(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) m.vertexWeld[i] = uint32_t(i);
  m.triangles = tris;
  m.neighbours.assign(tris.size(), glm::ivec3(-1));
  std::map<std::pair<uint32_t, uint32_t>, std::pair<uint32_t, int>> half;
  for (size_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k) half[{tris[t][k], tris[t][(k + 1) % 3]}] = {uint32_t(t), k};
  for (size_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      auto it = half.find({tris[t][(k + 1) % 3], tris[t][k]});
      if (it != half.end()) m.neighbours[t][k] = int(it->second.first);
    }
  m.triangleObject.assign(tris.size(), 0);
  m.triangleSource.resize(tris.size());
  for (size_t t = 0; t < tris.size(); ++t) m.triangleSource[t] = uint32_t(t);
  m.triangleMaterial = materials.empty() ? std::vector<uint32_t>(tris.size(), 0) : materials;
  for (const glm::uvec3& f : tris) {
    const glm::vec3 n = glm::normalize(glm::cross(pos[f.y] - pos[f.x], pos[f.z] - pos[f.x]));
    for (int k = 0; k < 3; ++k) m.cornerNormals.push_back(n);
    for (int k = 0; k < 3; ++k) m.cornerUVs.push_back(glm::vec2(0.0f));
  }
  m.sourceToPrepared.resize(1);
  for (size_t t = 0; t < tris.size(); ++t) m.sourceToPrepared[0].push_back(int32_t(t));
  m.inputTriangles = uint32_t(tris.size());
  return m;
}

/// A one-object Scene of these triangles: the default material, one face per triangle.
inline Scene oneObjectScene(const std::vector<glm::vec3>& pos, const std::vector<glm::uvec3>& tris) {
  Scene s;
  s.source = "test";
  Object o;
  o.name = "test";
  o.positions = pos;
  o.triangles = tris;
  o.triangleMaterial.assign(tris.size(), 0);
  o.triangleFace.resize(tris.size());
  for (size_t t = 0; t < tris.size(); ++t) o.triangleFace[t] = uint32_t(t);
  s.objects.push_back(o);
  s.materials.push_back(Material{});
  return s;
}

/// The same geometry as a one-object Scene (for export tests).
inline Scene makeScene(const PreparedMesh& m) { return oneObjectScene(m.positions, m.triangles); }

/// A (nu x nv)-quad grid over f(u, v), u, v in [0,1], each quad split along a diagonal
/// (alternating when `alternate`). periodicU wraps u (a tube).
inline void grid(int nu, int nv, const std::function<glm::vec3(double, double)>& f, std::vector<glm::vec3>& pos,
                 std::vector<glm::uvec3>& tris, bool periodicU = false, bool alternate = true) {
  const uint32_t base = uint32_t(pos.size());
  const int cols = periodicU ? nu : nu + 1;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < cols; ++i) pos.push_back(f(double(i) / nu, double(j) / nv));
  auto id = [&](int i, int j) { return base + uint32_t(j * cols + (periodicU ? i % nu : i)); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (!alternate || (i + j) % 2 == 0) tris.push_back({a, b, c}), tris.push_back({a, c, d});
      else tris.push_back({a, b, d}), tris.push_back({b, c, d});
    }
}

/// An open tube along z: `segments` quads around, `rings` along, radius r, length `length` (an
/// annulus: two boundary loops).
inline void tube(int segments, int rings, double r, double length, std::vector<glm::vec3>& pos,
                 std::vector<glm::uvec3>& tris) {
  const double twoPi = 2 * 3.14159265358979323846;
  grid(segments, rings, [&](double u, double v) {
    return glm::vec3(float(r * std::cos(twoPi * u)), float(r * std::sin(twoPi * u)), float(length * v));
  }, pos, tris, true);
}

/// test::tube as a prepared mesh.
inline PreparedMesh tubeMesh(int segments, int rings, double r, double length) {
  std::vector<glm::vec3> pos;
  std::vector<glm::uvec3> tris;
  tube(segments, rings, r, length, pos, tris);
  return makePrepared(pos, tris);
}

/// A closed UV sphere of radius r: `rings` latitude bands, `segments` longitudes, single poles.
inline void sphere(int rings, int segments, float r, std::vector<glm::vec3>& pos, std::vector<glm::uvec3>& tris) {
  const uint32_t base = uint32_t(pos.size());
  pos.push_back({0, 0, r});
  for (int j = 1; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      const double th = 3.14159265358979 * j / rings, ph = 2 * 3.14159265358979 * i / segments;
      pos.push_back(glm::vec3(float(r * std::sin(th) * std::cos(ph)), float(r * std::sin(th) * std::sin(ph)),
                              float(r * std::cos(th))));
    }
  pos.push_back({0, 0, -r});
  const uint32_t south = uint32_t(pos.size() - 1);
  auto id = [&](int j, int i) { return base + 1 + uint32_t((j - 1) * segments + (i % segments)); };
  for (int i = 0; i < segments; ++i) tris.push_back({base, id(1, i), id(1, i + 1)});
  for (int j = 1; j < rings - 1; ++j)
    for (int i = 0; i < segments; ++i) {
      tris.push_back({id(j, i), id(j + 1, i), id(j + 1, i + 1)});
      tris.push_back({id(j, i), id(j + 1, i + 1), id(j, i + 1)});
    }
  for (int i = 0; i < segments; ++i) tris.push_back({id(rings - 1, i), south, id(rings - 1, i + 1)});
}

}  // namespace radatlas::test
