// radatlas io: STL, ASCII and binary.
//
// A file is binary when its size is exactly 84 + 50 * (the triangle count at byte 80), even when
// it starts with "solid" (many exporters write that into the binary header); otherwise text
// starting with "solid" is ASCII. Every facet keeps its own 3 vertices (STL shares none): the
// mesh stage welds. Facet normals are not kept (they are often zero or stale); cornerNormals
// stays empty. Each ASCII "solid" becomes an Object.
#include "io/io_internal.h"

namespace radatlas::io {
namespace {

void addFacet(Object& o, const glm::vec3* v, size_t n, uint32_t face, std::vector<uint32_t>& tri,
              std::vector<uint32_t>& idx) {
  const uint32_t base = uint32_t(o.positions.size());
  o.positions.insert(o.positions.end(), v, v + n);
  idx.resize(n);
  for (size_t k = 0; k < n; ++k) idx[k] = base + uint32_t(k);
  tri.clear();
  triangulateIndexed(o.positions, idx.data(), n, tri);
  for (size_t k = 0; k < tri.size(); k += 3) {
    o.triangles.emplace_back(idx[tri[k]], idx[tri[k + 1]], idx[tri[k + 2]]);
    o.triangleFace.push_back(face);
    o.triangleMaterial.push_back(UINT32_MAX);
  }
}

Scene binaryStl(const Input& in) {
  const std::string_view b = in.bytes;
  uint32_t n;
  std::memcpy(&n, b.data() + 80, 4);
  const uint64_t need = 84 + 50 * uint64_t(n);
  if (need > b.size())
    fail(in, "binary STL declares " + std::to_string(n) + " triangles (" + std::to_string(need) +
                 " bytes) but the file has " + std::to_string(b.size()) + " bytes");
  Scene scene;
  if (need < b.size())
    scene.warnings.push_back(in.name + ": " + std::to_string(b.size() - need) +
                             " bytes after the last binary STL triangle ignored");
  Object o;
  o.name = stemOf(in.name);
  o.positions.resize(size_t(3) * n);
  OriginShift shift;
  o.triangles.resize(n);
  o.triangleFace.resize(n);
  o.triangleMaterial.assign(n, UINT32_MAX);
  for (uint32_t t = 0; t < n; ++t) {
    const char* rec = b.data() + 84 + size_t(50) * t;
    float f[9];
    std::memcpy(f, rec + 12, sizeof f);
    for (int k = 0; k < 9; ++k) {
      if (!std::isfinite(f[k])) fail(in, "triangle " + std::to_string(t) + " has a non-finite coordinate");
      if (!coordinateInRange(f[k])) fail(in, "triangle " + std::to_string(t) + ": " + coordinateRangeMessage());
    }
    for (int k = 0; k < 3; ++k) o.positions[3 * size_t(t) + k] = shift.local(glm::dvec3(f[3 * k], f[3 * k + 1], f[3 * k + 2]));
    o.triangles[t] = glm::uvec3(3 * t, 3 * t + 1, 3 * t + 2);
    o.triangleFace[t] = t;
  }
  scene.objects.push_back(std::move(o));
  scene.origin = shift.origin();
  finishScene(in, scene);
  return scene;
}

Scene asciiStl(const Input& in) {
  std::string_view text = checkText(in);
  Scene scene;
  LineReader lr(text);
  std::string_view line;
  Object* o = nullptr;
  std::vector<glm::vec3> loop;  // less shift.origin()
  OriginShift shift;
  std::vector<uint32_t> tri, idx;
  bool inLoop = false;
  uint32_t face = 0;
  size_t shortLoops = 0;
  auto startSolid = [&](std::string_view name) {
    scene.objects.emplace_back();
    o = &scene.objects.back();
    o->name = name.empty() ? stemOf(in.name) : std::string(name);
    face = 0;
  };
  while (lr.next(line)) {
    Cursor c(line);
    std::string_view key = c.token();
    if (key.empty()) continue;
    const size_t ln = lr.lineNumber();
    if (key == "solid") {
      startSolid(c.rest());
    } else if (key == "facet" || key == "endfacet") {
      // the facet normal is not kept
    } else if (key == "outer") {
      if (c.token() != "loop") failLine(in, ln, "expected 'outer loop'");
      if (!o) startSolid("");
      loop.clear();
      inLoop = true;
    } else if (key == "vertex") {
      if (!inLoop) failLine(in, ln, "vertex outside 'outer loop'");
      double v[3];
      for (double& x : v) {
        if (parseCoordinate(c, x) != NumberResult::Ok) failLine(in, ln, "vertex needs 3 finite coordinates");
        if (!coordinateInRange(x)) failLine(in, ln, coordinateRangeMessage());
      }
      loop.push_back(shift.local(glm::dvec3(v[0], v[1], v[2])));
      // A loop is a facet: more than a few thousand vertices means garbage, not geometry.
      if (loop.size() > 65536) failLine(in, ln, "facet with more than 65536 vertices");
    } else if (key == "endloop") {
      if (!inLoop) failLine(in, ln, "endloop without 'outer loop'");
      inLoop = false;
      if (loop.size() < 3) {
        ++shortLoops;
        continue;
      }
      if (!o) startSolid("");  // "endsolid" came inside the loop
      addFacet(*o, loop.data(), loop.size(), face++, tri, idx);
    } else if (key == "endsolid") {
      o = nullptr;
    } else {
      failLine(in, ln, "unexpected " + quoteToken(key) + " in ASCII STL");
    }
  }
  if (inLoop) fail(in, "file ends inside a facet");
  std::string skipped;
  noteSkipped(in, scene, skipped, shortLoops, "facets with fewer than 3 vertices");
  scene.origin = shift.origin();
  finishScene(in, scene, skipped);
  return scene;
}

}  // namespace

Scene importStl(const Input& in) {
  const std::string_view b = in.bytes;
  if (b.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, b.data() + 80, 4);
    if (84 + 50 * uint64_t(n) == b.size()) return binaryStl(in);
  }
  size_t i = 0;
  while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i]))) ++i;
  if (b.substr(i, 5) == "solid") {
    // Text unless it has bytes no text file has; a binary file with a "solid" header and a wrong
    // size is reported as binary so the message is about its size.
    size_t n = std::min<size_t>(b.size(), 1024), bad = 0;
    for (size_t k = 0; k < n; ++k) {
      unsigned char ch = static_cast<unsigned char>(b[k]);
      bad += ch < 9 || (ch > 13 && ch < 32);
    }
    if (bad == 0 || b.size() < 84) return asciiStl(in);
  }
  if (b.size() < 84) fail(in, "too short for a binary STL (" + std::to_string(b.size()) + " bytes, need 84)");
  return binaryStl(in);
}

}  // namespace radatlas::io
