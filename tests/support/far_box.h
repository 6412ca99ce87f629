// A small box far from 0, as OBJ text (tests of Scene::origin).
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace farbox {

// A closed box 0.02 x 0.01 x 0.005 units at `at`: in world floats at 4.2e6 (a step of 0.5) it
// would collapse to a point.
struct Box {
  glm::dvec3 at;
  std::vector<glm::dvec3> v;
  std::vector<glm::uvec3> t;
  explicit Box(glm::dvec3 p) : at(p) {
    const glm::dvec3 s(0.02, 0.01, 0.005);
    for (int k = 0; k < 8; ++k) v.push_back(p + glm::dvec3(k & 1 ? s.x : 0, k & 2 ? s.y : 0, k & 4 ? s.z : 0));
    const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& f : q) {
      t.push_back({f[0], f[1], f[2]});
      t.push_back({f[0], f[2], f[3]});
    }
  }
  double area() const { return 2 * (0.02 * 0.01 + 0.02 * 0.005 + 0.01 * 0.005); }
};

inline std::string num(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

inline std::string objText(const Box& b) {
  std::string s;
  for (const glm::dvec3& p : b.v) s += "v " + num(p.x) + " " + num(p.y) + " " + num(p.z) + "\n";
  for (const glm::uvec3& t : b.t)
    s += "f " + std::to_string(t.x + 1) + " " + std::to_string(t.y + 1) + " " + std::to_string(t.z + 1) + "\n";
  return s;
}

}  // namespace farbox
