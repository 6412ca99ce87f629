// make-lit-room: writes the lit-room benchmark scene of issue 12 as OBJ + MTL and a lights file.
//
//   make-lit-room OUT.obj [--mesh PATH] [--lights OUT.json] [--camera]
//
// A 4 x 3 x 4 m room (x and z in [-2, 2], y in [0, 3], metres), its six faces facing inwards,
// each its own object; a table (1.2 x 0.8 m top at 0.75 m, four legs) left of the centre; a
// 0.5 m cube 1 mm in front of the back wall (z = -2); a detailed object of about 0.5 m standing on
// the floor (--mesh: any mesh radatlas imports, e.g. /work/shared/corpus/meshes/bunny00.off,
// scaled so that its largest extent is 0.5 m, reoriented outwards when its signed volume is
// negative; without --mesh a procedural bumpy sphere of 20,480 triangles); a one-sided ceiling
// panel (0.6 x 0.6 m, 1 mm under the ceiling, facing down, emission (10, 10, 9) W/(sr m^2)) and a
// warm wall panel (0.8 x 0.6 m, 1 mm in front of the left wall x = -2, facing +x, emission
// (4, 2.4, 1)), both in light group "default" (OBJ has no light groups). The lights file adds a
// point light "lamp" (2 W/sr, warm white) 0.9 m above the table, in group "lamp".
// --camera prints the camera the benchmark uses (for compare-reference --camera and
// radatlas render --camera): from near the front wall at eye height towards the back.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "radatlas/export.h"
#include "radatlas/io.h"

using namespace radatlas;

namespace {

constexpr const char* kCamera = "0.0,1.55,1.9,0.0,0.9,-1.0,0,1,0,65";

uint32_t addMaterial(Scene& s, const std::string& name, glm::vec3 albedo, glm::vec3 emission = glm::vec3(0)) {
  Material m;
  m.name = name;
  m.albedo = albedo;
  m.emission = emission;
  s.materials.push_back(m);
  return uint32_t(s.materials.size() - 1);
}

// Quad a b c d, counter-clockwise seen from its front.
void quad(Object& o, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, uint32_t m) {
  const uint32_t base = uint32_t(o.positions.size());
  o.positions.insert(o.positions.end(), {a, b, c, d});
  const uint32_t face = o.triangleFace.empty() ? 0u : o.triangleFace.back() + 1;
  o.triangles.push_back({base, base + 1, base + 2});
  o.triangles.push_back({base, base + 2, base + 3});
  o.triangleMaterial.insert(o.triangleMaterial.end(), {m, m});
  o.triangleFace.insert(o.triangleFace.end(), {face, face});
}

// Closed box [lo, hi], faces outwards.
void box(Object& o, glm::vec3 lo, glm::vec3 hi, uint32_t m) {
  const float x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
  quad(o, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}, m);   // +y
  quad(o, {x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, m);   // -y
  quad(o, {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, m);   // +z
  quad(o, {x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}, m);   // -z
  quad(o, {x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}, m);   // +x
  quad(o, {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}, m);   // -x
}

Object named(const char* name) {
  Object o;
  o.name = name;
  return o;
}

// Icosphere subdivided 5 times (20,480 triangles), radius modulated so that it is not smooth.
Object proceduralObject(uint32_t m) {
  Object o = named("detail");
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<glm::vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                              {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<glm::uvec3> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                               {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                               {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& p : v) p = glm::normalize(p);
  for (int level = 0; level < 5; ++level) {
    std::vector<glm::uvec3> g;
    std::vector<std::pair<uint64_t, uint32_t>> mids;
    auto mid = [&](uint32_t a, uint32_t b) {
      const uint64_t key = uint64_t(std::min(a, b)) << 32 | std::max(a, b);
      for (auto& [k, i] : mids)
        if (k == key) return i;
      v.push_back(glm::normalize(v[a] + v[b]));
      mids.emplace_back(key, uint32_t(v.size() - 1));
      return uint32_t(v.size() - 1);
    };
    for (const auto& tri : f) {
      const uint32_t a = mid(tri.x, tri.y), b = mid(tri.y, tri.z), c = mid(tri.z, tri.x);
      g.insert(g.end(), {{tri.x, a, c}, {tri.y, b, a}, {tri.z, c, b}, {a, b, c}});
    }
    f = g;
  }
  for (auto& p : v) p *= 0.25f * (1.0f + 0.12f * std::sin(7 * p.x) * std::sin(9 * p.y) * std::sin(5 * p.z));
  o.positions = v;
  o.triangles = f;
  o.triangleMaterial.assign(f.size(), m);
  for (uint32_t i = 0; i < f.size(); ++i) o.triangleFace.push_back(i);
  return o;
}

// A mesh from a file as one object: scaled to 0.5 m, standing on the floor at `at`.
Object fileObject(const std::string& path, uint32_t m) {
  Scene s = importScene(path);
  Object o = named("detail");
  for (const Object& in : s.objects) {
    const uint32_t base = uint32_t(o.positions.size());
    o.positions.insert(o.positions.end(), in.positions.begin(), in.positions.end());
    for (const glm::uvec3& t : in.triangles) o.triangles.push_back(t + glm::uvec3(base));
  }
  double volume = 0;
  for (const glm::uvec3& t : o.triangles)
    volume += glm::dot(glm::dvec3(o.positions[t.x]), glm::cross(glm::dvec3(o.positions[t.y]), glm::dvec3(o.positions[t.z])));
  if (volume < 0)
    for (glm::uvec3& t : o.triangles) std::swap(t.y, t.z);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const glm::vec3& p : o.positions) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
  const glm::vec3 size = hi - lo;
  const float scale = 0.5f / std::max({size.x, size.y, size.z, 1e-30f});
  const glm::vec3 centre((lo.x + hi.x) / 2, lo.y, (lo.z + hi.z) / 2);
  for (glm::vec3& p : o.positions) p = (p - centre) * scale;
  o.triangleMaterial.assign(o.triangles.size(), m);
  for (uint32_t i = 0; i < o.triangles.size(); ++i) o.triangleFace.push_back(i);
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out, mesh, lights;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--camera") {
      std::printf("%s\n", kCamera);
      return 0;
    } else if ((a == "--mesh" || a == "--lights") && i + 1 < argc) {
      (a == "--mesh" ? mesh : lights) = argv[++i];
    } else if (a.rfind("--", 0) == 0 || !out.empty()) {
      std::fprintf(stderr, "make-lit-room: unknown or extra argument '%s' (usage: make-lit-room OUT.obj [--mesh PATH] "
                           "[--lights OUT.json] | --camera)\n", a.c_str());
      return 2;
    } else {
      out = a;
    }
  }
  if (out.empty()) {
    std::fprintf(stderr, "make-lit-room: usage: make-lit-room OUT.obj [--mesh PATH] [--lights OUT.json] | --camera\n");
    return 2;
  }
  try {
    Scene s;
    const uint32_t wall = addMaterial(s, "wall", {0.75f, 0.75f, 0.72f}), floorM = addMaterial(s, "floor", {0.55f, 0.45f, 0.35f}),
                   ceilingM = addMaterial(s, "ceiling", {0.8f, 0.8f, 0.8f}), wood = addMaterial(s, "wood", {0.5f, 0.32f, 0.2f}),
                   cubeM = addMaterial(s, "cube", {0.3f, 0.45f, 0.7f}), detailM = addMaterial(s, "detail", {0.7f, 0.7f, 0.65f}),
                   panel = addMaterial(s, "panel", {0.8f, 0.8f, 0.8f}, {10.0f, 10.0f, 9.0f}),
                   warm = addMaterial(s, "warm panel", {0.8f, 0.8f, 0.8f}, {4.0f, 2.4f, 1.0f});
    const float X = 2, Y = 3, Z = 2;
    Object floor = named("floor"), ceiling = named("ceiling"), back = named("back wall"), front = named("front wall"),
           left = named("left wall"), right = named("right wall");
    quad(floor, {-X, 0, -Z}, {-X, 0, Z}, {X, 0, Z}, {X, 0, -Z}, floorM);       // +y
    quad(ceiling, {-X, Y, -Z}, {X, Y, -Z}, {X, Y, Z}, {-X, Y, Z}, ceilingM);   // -y
    quad(back, {-X, 0, -Z}, {X, 0, -Z}, {X, Y, -Z}, {-X, Y, -Z}, wall);         // z = -Z, faces +z
    quad(front, {-X, 0, Z}, {-X, Y, Z}, {X, Y, Z}, {X, 0, Z}, wall);            // z = +Z, faces -z
    quad(left, {-X, 0, -Z}, {-X, Y, -Z}, {-X, Y, Z}, {-X, 0, Z}, wall);         // x = -X, faces +x
    quad(right, {X, 0, -Z}, {X, 0, Z}, {X, Y, Z}, {X, Y, -Z}, wall);            // x = +X, faces -x
    Object table = named("table");
    const glm::vec3 tc(-0.5f, 0.0f, -0.3f);
    box(table, tc + glm::vec3(-0.6f, 0.71f, -0.4f), tc + glm::vec3(0.6f, 0.75f, 0.4f), wood);
    for (float sx : {-1.0f, 1.0f})
      for (float sz : {-1.0f, 1.0f}) {
        const glm::vec3 c = tc + glm::vec3(sx * 0.52f, 0.0f, sz * 0.32f);
        box(table, c + glm::vec3(-0.03f, 0.0f, -0.03f), c + glm::vec3(0.03f, 0.71f, 0.03f), wood);
      }
    Object cube = named("cube");
    box(cube, {0.7f, 0.0f, -Z + 0.001f}, {1.2f, 0.5f, -Z + 0.501f}, cubeM);
    Object detail = mesh.empty() ? proceduralObject(detailM) : fileObject(mesh, detailM);
    for (glm::vec3& p : detail.positions) p += glm::vec3(0.9f, 0.0f, 0.5f);
    Object light = named("ceiling panel"), warmPanel = named("warm panel");
    const float y = Y - 0.001f;
    quad(light, {-0.3f, y, -0.3f}, {0.3f, y, -0.3f}, {0.3f, y, 0.3f}, {-0.3f, y, 0.3f}, panel);   // faces -y
    const float x = -X + 0.001f;
    quad(warmPanel, {x, 1.2f, -0.4f}, {x, 1.8f, -0.4f}, {x, 1.8f, 0.4f}, {x, 1.2f, 0.4f}, warm);  // faces +x
    s.objects = {floor, ceiling, back, front, left, right, table, cube, detail, light, warmPanel};
    s.source = out;
    ExportOptions eo;
    writeObj(out, s, eo);
    if (!lights.empty()) {
      std::ofstream f(lights);
      f << "{\n  \"lights\": [\n    {\"type\": \"point\", \"name\": \"lamp\", \"position\": [" << tc.x << ", 1.65, " << tc.z
        << "], \"color\": [1, 0.85, 0.7], \"intensity\": 2, \"group\": \"lamp\"}\n  ]\n}\n";
      if (!f) throw Error(lights + ": cannot write");
    }
    std::printf("make-lit-room: %s: %zu triangles (detail: %zu, %s)%s%s\n", out.c_str(), s.triangleCount(),
                detail.triangles.size(), mesh.empty() ? "procedural" : mesh.c_str(), lights.empty() ? "" : ", lights ",
                lights.c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "make-lit-room: %s\n", e.what());
    return e.kind() == radatlas::Error::Input ? 2 : 3;
  }
  return 0;
}
