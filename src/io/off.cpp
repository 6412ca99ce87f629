// radatlas io: OFF (Geomview), with the ST / C / N prefixes: STOFF, COFF, NOFF, CNOFF, ...
//
// One vertex per line (x y z, then nx ny nz with N, colour with C, s t last with ST) and one
// face per line ("n i0 ... i(n-1)" then an optional colour, ignored). '#' starts a comment
// anywhere; the counts line may come after comment lines, or on the keyword's line.
#include "io/io_internal.h"

namespace radatlas::io {

Scene importOff(const Input& in) {
  std::string_view text = checkText(in);
  LineReader lr(text);
  std::string_view line;
  // Next line with content, comments removed.
  auto nextLine = [&](Cursor& c) {
    while (lr.next(line)) {
      size_t h = line.find('#');
      if (h != std::string_view::npos) line = line.substr(0, h);
      c = Cursor(line);
      if (!c.atEnd()) return true;
    }
    return false;
  };
  Cursor c{std::string_view()};
  if (!nextLine(c)) fail(in, "empty file (no OFF header)");
  bool hasST = false, hasC = false, hasN = false;
  {
    Cursor peek = c;
    std::string_view kw = peek.token();
    if (kw.size() >= 3 && kw.substr(kw.size() - 3) == "OFF") {
      std::string_view pre = kw.substr(0, kw.size() - 3);
      if (pre.substr(0, 2) == "ST") hasST = true, pre.remove_prefix(2);
      if (pre.substr(0, 1) == "C") hasC = true, pre.remove_prefix(1);
      if (pre.substr(0, 1) == "N") hasN = true, pre.remove_prefix(1);
      if (pre == "4" || pre == "n" || pre == "4n")
        fail(in, "OFF variant " + quoteToken(kw) + " (not 3D) is not supported");
      if (!pre.empty()) fail(in, "unknown OFF keyword " + quoteToken(kw));
      c = peek;
      Cursor after = c;
      if (after.token() == "BINARY") fail(in, "binary OFF is not supported");
      if (c.atEnd() && !nextLine(c)) fail(in, "file ends before the OFF counts line");
    } else if (kw.empty() || !(kw[0] >= '0' && kw[0] <= '9')) {
      fail(in, "not an OFF file (no OFF keyword)");
    }
    (void)hasC;  // colours are ignored; the ST coordinates are found from the end of the line
  }
  int64_t counts[3] = {0, 0, 0};
  for (int k = 0; k < 2; ++k) {
    std::string_view t = c.token();
    const char* p = t.data();
    if (t.empty() || !parseInt(p, t.data() + t.size(), counts[k]) || p != t.data() + t.size() || counts[k] < 0)
      failLine(in, lr.lineNumber(), "bad OFF counts line (expected vertex and face counts)");
  }
  // Each vertex line takes at least 6 bytes ("0 0 0\n"), each face line at least 2.
  const size_t left = size_t(text.data() + text.size() - lr.position());
  if (uint64_t(counts[0]) > left / 6 + 1)
    fail(in, "header declares " + std::to_string(counts[0]) + " vertices but the file has " +
                 std::to_string(text.size()) + " bytes");
  if (uint64_t(counts[1]) > left / 2 + 1)
    fail(in, "header declares " + std::to_string(counts[1]) + " faces but the file has " +
                 std::to_string(text.size()) + " bytes");

  Scene scene;
  Object o;
  o.name = stemOf(in.name);
  std::vector<glm::dvec3> positions(static_cast<size_t>(counts[0]));  // in double until Scene::origin is known
  std::vector<glm::vec3> normals(hasN ? size_t(counts[0]) : 0);
  std::vector<glm::vec2> uvs(hasST ? size_t(counts[0]) : 0);
  for (int64_t i = 0; i < counts[0]; ++i) {
    if (!nextLine(c)) fail(in, "file ends after " + std::to_string(i) + " of " + std::to_string(counts[0]) + " vertices");
    double v[3];
    for (double& x : v) {
      if (parseCoordinate(c, x) != NumberResult::Ok) failLine(in, lr.lineNumber(), "vertex needs 3 finite coordinates");
      if (!coordinateInRange(x)) failLine(in, lr.lineNumber(), coordinateRangeMessage());
    }
    positions[size_t(i)] = glm::dvec3(v[0], v[1], v[2]);
    if (hasN) {
      float n[3];
      for (float& x : n)
        if (parseFloat(c, x) != NumberResult::Ok) failLine(in, lr.lineNumber(), "vertex needs a finite normal (NOFF)");
      normals[size_t(i)] = glm::vec3(n[0], n[1], n[2]);
    }
    if (hasST) {
      std::vector<float> rest;
      float x;
      NumberResult r;
      while ((r = parseFloat(c, x)) == NumberResult::Ok) rest.push_back(x);
      if (r == NumberResult::Bad || rest.size() < 2)
        failLine(in, lr.lineNumber(), "vertex needs texture coordinates (STOFF)");
      uvs[size_t(i)] = glm::vec2(rest[rest.size() - 2], rest.back());
    }
  }
  std::vector<uint32_t> idx, tri;
  size_t shortFaces = 0;
  o.triangles.reserve(size_t(counts[1]));
  for (int64_t f = 0; f < counts[1]; ++f) {
    if (!nextLine(c)) fail(in, "file ends after " + std::to_string(f) + " of " + std::to_string(counts[1]) + " faces");
    const size_t ln = lr.lineNumber();
    std::string_view t = c.token();
    const char* p = t.data();
    int64_t n;
    if (!parseInt(p, t.data() + t.size(), n) || p != t.data() + t.size() || n < 0)
      failLine(in, ln, "bad face vertex count " + quoteToken(t));
    if (uint64_t(n) > line.size()) failLine(in, ln, "face declares " + std::to_string(n) + " vertices");
    idx.resize(size_t(n));
    for (int64_t k = 0; k < n; ++k) {
      t = c.token();
      p = t.data();
      int64_t v;
      if (t.empty()) failLine(in, ln, "face has " + std::to_string(k) + " of " + std::to_string(n) + " indices");
      if (!parseInt(p, t.data() + t.size(), v) || p != t.data() + t.size())
        failLine(in, ln, "bad face index " + quoteToken(t));
      if (v < 0 || v >= counts[0])
        failLine(in, ln, "vertex index " + std::to_string(v) + " out of range (" + std::to_string(counts[0]) + " vertices)");
      idx[size_t(k)] = uint32_t(v);
    }
    if (n < 3) {
      ++shortFaces;
      continue;
    }
    if (o.triangles.empty()) scene.origin = originOf(positions[idx[0]]);  // the first face's first vertex
    tri.clear();
    triangulateIndexed(positions, idx.data(), idx.size(), tri);
    for (size_t k = 0; k < tri.size(); k += 3) {
      glm::uvec3 T(idx[tri[k]], idx[tri[k + 1]], idx[tri[k + 2]]);
      o.triangles.push_back(T);
      o.triangleFace.push_back(uint32_t(f));
      o.triangleMaterial.push_back(UINT32_MAX);
      for (int j = 0; j < 3; ++j) {
        if (hasN) o.cornerNormals.push_back(normals[T[j]]);
        if (hasST) o.cornerUVs.push_back(uvs[T[j]]);
      }
    }
  }
  // Lines past the declared counts most often mean a stale count in the header: said, not dropped silently.
  size_t extra = 0;
  while (nextLine(c)) ++extra;
  if (extra)
    scene.warnings.push_back(in.name + ": " + std::to_string(extra) + (extra == 1 ? " line" : " lines") +
                             " after the declared vertices and faces ignored");
  std::string skipped;
  noteSkipped(in, scene, skipped, shortFaces, "faces with fewer than 3 vertices");
  o.positions = localPositions(positions, scene.origin);
  scene.objects.push_back(std::move(o));
  finishScene(in, scene, skipped);
  return scene;
}

}  // namespace radatlas::io
