// radatlas io: Wavefront OBJ and MTL.
//
// Objects: one Object per `o` statement name; a file without any `o` gets one Object per `g`
// name instead (so both the Blender style "o per object" and the older "g per part" files give
// meaningful objects). Statements with the same name go to the same Object. Faces before the
// first o/g go to an Object named after the file.
#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

#include "io/io_internal.h"

namespace radatlas::io {
namespace {

constexpr uint32_t kNone = UINT32_MAX;

struct ObjGroup {
  std::string name;
  // 3 corners per triangle, global (0-based) indices into the file's v/vt/vn lists.
  std::vector<uint32_t> v, vt, vn;
  std::vector<uint32_t> material, face;
  uint32_t faces = 0;
  size_t cornersWithUV = 0, cornersWithNormal = 0;
};

// A map statement's -s (scale) and -o (origin offset) of u and v: the texture reads u * s + o,
// as three.js's MTLLoader (repeat, offset) and Blender's importer read them.
struct MapPlacement {
  double su = 1, sv = 1, ou = 0, ov = 0;
  bool identity() const { return su == 1 && sv == 1 && ou == 0 && ov == 0; }
  bool operator==(const MapPlacement&) const = default;
};

struct MtlState {
  std::map<std::string, uint32_t> byName;
  std::map<std::string, int> textureByPath;
  // Per material index: the placement of its map_Kd, or of its map_Ke when it has no map_Kd.
  std::map<uint32_t, MapPlacement> albedoPlacement, emissionPlacement;
};

// The line without a trailing comment. '#' starts one only where it starts a word, since
// material and file names (usemtl, mtllib, map_Kd) may contain it: "usemtl red#2".
std::string_view withoutComment(std::string_view line) {
  for (size_t i = 0; i < line.size(); ++i)
    if (line[i] == '#' && (i == 0 || isSpace(line[i - 1]))) return line.substr(0, i);
  return line;
}

// Replaces Windows separators and resolves `file` against `dir`.
std::string resolvePath(const std::string& dir, std::string file) {
  std::replace(file.begin(), file.end(), '\\', '/');
  if (!file.empty() && file[0] == '/') return file;
  return dir + file;
}

// MTL map statement: options (-s 1 1 1, -bm 0.5, -clamp on, ...) then the file name, which
// may contain spaces.
std::string mapFileName(Cursor c, MapPlacement* place = nullptr) {
  static const std::map<std::string_view, int> argc = {
      {"-blendu", 1}, {"-blendv", 1}, {"-cc", 1},      {"-clamp", 1}, {"-mm", 2},  {"-o", 3},
      {"-s", 3},      {"-t", 3},      {"-texres", 1},  {"-bm", 1},    {"-boost", 1}, {"-imfchan", 1},
      {"-type", 1}};
  for (;;) {
    c.skipSpace();
    if (c.p >= c.end || *c.p != '-') break;
    Cursor save = c;
    std::string_view opt = c.token();
    auto it = argc.find(opt);
    if (it == argc.end()) {
      c = save;
      break;
    }
    int n = it->second;
    double val[3] = {0, 0, 0};
    int got = 0;
    for (int k = 0; k < n; ++k) {
      // -o/-s/-t take 1 to 3 numbers
      Cursor peek = c;
      double d;
      const bool number = parseReal(peek, d) == NumberResult::Ok;
      if ((opt == "-o" || opt == "-s" || opt == "-t") && k > 0 && !number) break;
      if (number && std::isfinite(d)) val[got++] = d;
      c.token();
    }
    // One number gives v the same scale (the format's default for v is u's) or no offset.
    if (place && opt == "-s" && got > 0) place->su = val[0], place->sv = got > 1 ? val[1] : val[0];
    if (place && opt == "-o" && got > 0) place->ou = val[0], place->ov = got > 1 ? val[1] : 0.0;
  }
  return std::string(c.rest());
}

int addTexture(const Input& in, Scene& scene, MtlState& st, const std::string& path, const std::string& where) {
  auto it = st.textureByPath.find(path);
  if (it != st.textureByPath.end()) return it->second;
  Texture t;
  t.uri = path;
  if (in.options->readExternalFiles) {
    std::string bytes;
    if (!tryReadFile(path, bytes)) {
      scene.warnings.push_back(where + ": texture '" + path + "' not found; ignored");
      st.textureByPath[path] = -1;
      return -1;
    }
    t.mimeType = sniffImageMime(bytes.data(), bytes.size());
    if (in.options->loadTextures) t.encoded.assign(bytes.begin(), bytes.end());
  }
  int id = int(scene.textures.size());
  scene.textures.push_back(std::move(t));
  st.textureByPath[path] = id;
  return id;
}

void parseMtl(const Input& obj, const std::string& mtlPath, std::string_view text, Scene& scene, MtlState& st) {
  Input in{mtlPath, text, obj.options};
  text = checkText(in);
  scene.inputFiles.push_back(mtlPath);
  const std::string dir = directoryOf(mtlPath);
  LineReader lr(text, true);
  std::string_view line;
  Material* m = nullptr;
  auto color = [&](Cursor& c, glm::vec3& out) {
    float v[3];
    int n = 0;
    for (; n < 3; ++n) {
      NumberResult r = parseFloat(c, v[n]);
      if (r == NumberResult::Missing) break;
      if (r == NumberResult::Bad) failLine(in, lr.lineNumber(), "bad colour value");
    }
    if (n == 0) {
      std::string_view t = c.token();
      if (t == "spectral" || t == "xyz") {
        scene.warnings.push_back(mtlPath + ": line " + std::to_string(lr.lineNumber()) + ": " +
                                 std::string(t) + " colours are not supported; ignored");
        return;
      }
      failLine(in, lr.lineNumber(), "colour needs 1 or 3 numbers");
    }
    out = n == 3 ? glm::vec3(v[0], v[1], v[2]) : glm::vec3(v[0]);
  };
  bool sawD = false;
  while (lr.next(line)) {
    Cursor c(withoutComment(line));
    std::string_view key = c.token();
    if (key.empty()) continue;
    if (key == "newmtl") {
      std::string name(c.rest());
      auto it = st.byName.find(name);
      if (it != st.byName.end()) {
        m = &scene.materials[it->second];  // a redefinition replaces the earlier one
        *m = Material();
        m->name = name;
      } else {
        st.byName[name] = uint32_t(scene.materials.size());
        scene.materials.emplace_back();
        m = &scene.materials.back();
        m->name = name;
      }
      sawD = false;
      continue;
    }
    if (!m) continue;  // statements before any newmtl have nothing to apply to
    std::string where = mtlPath + ": line " + std::to_string(lr.lineNumber());
    if (key == "Kd") {
      color(c, m->albedo);
      // A reflectance outside [0, 1] is not physical (above 1 the surface would create light).
      const glm::vec3 clamped = glm::clamp(m->albedo, 0.0f, 1.0f);
      if (clamped != m->albedo) {
        char b[160];
        std::snprintf(b, sizeof b, ": Kd %g %g %g clamped to [0, 1] (material '%.40s')", m->albedo.x, m->albedo.y,
                      m->albedo.z, m->name.c_str());
        scene.warnings.push_back(where + b);
        m->albedo = clamped;
      }
    } else if (key == "Ke") {
      color(c, m->emission);
      // Radiance this large overflows float once multiplied by areas and form factors, after
      // seconds of work; refused here, where the file and line are known.
      if (std::max({m->emission.x, m->emission.y, m->emission.z}) > kMaxEmission)
        failLine(in, lr.lineNumber(), "Ke beyond the supported range (<= 1e20)");
      const glm::vec3 clamped = glm::max(m->emission, glm::vec3(0.0f));
      if (clamped != m->emission) {
        scene.warnings.push_back(where + ": negative Ke clamped to 0 (material '" + m->name.substr(0, 40) + "')");
        m->emission = clamped;
      }
    } else if (key == "d" || key == "Tr") {
      c.skipSpace();
      if (key == "d" && c.p < c.end && *c.p == '-') c.token();  // "-halo"
      float v;
      if (parseFloat(c, v) != NumberResult::Ok) failLine(in, lr.lineNumber(), "bad " + std::string(key) + " value");
      if (key == "d") {
        m->opacity = v;
        sawD = true;
      } else if (!sawD) {
        m->opacity = 1.0f - v;  // Tr is transparency; d wins when both are given
      }
    } else if (key == "map_Kd" || key == "map_Ke") {
      MapPlacement place;
      std::string f = mapFileName(c, &place);
      if (f.empty()) failLine(in, lr.lineNumber(), std::string(key) + " without a file name");
      int t = addTexture(obj, scene, st, resolvePath(dir, f), where);
      (key == "map_Kd" ? m->albedoTexture : m->emissionTexture) = t;
      const uint32_t mi = uint32_t(m - scene.materials.data());
      (key == "map_Kd" ? st.albedoPlacement : st.emissionPlacement)[mi] = place;
    }
  }
}

// Parses one face corner "v", "v/vt", "v//vn" or "v/vt/vn". Indices are 1-based, negative
// ones count back from the current end. Returns false on syntax error.
bool corner(std::string_view tok, int64_t out[3]) {
  const char* p = tok.data();
  const char* end = p + tok.size();
  out[1] = out[2] = 0;
  if (!parseInt(p, end, out[0])) return false;
  if (p == end) return true;
  if (*p++ != '/') return false;
  if (p < end && *p != '/') {
    if (!parseInt(p, end, out[1])) return false;
  }
  if (p == end) return true;
  if (*p++ != '/') return false;
  if (p == end) return false;
  if (!parseInt(p, end, out[2])) return false;
  return p == end;
}

}  // namespace

Scene importObj(const Input& in) {
  std::string_view text = checkText(in);
  Scene scene;
  MtlState mtl;
  std::vector<glm::dvec3> pos;  // in double until Scene::origin is known
  bool haveFace = false;
  glm::dvec3 firstUsed(0.0);  // the first vertex of the first face (originOf)
  std::vector<glm::vec2> uv;
  std::vector<glm::vec3> nrm;
  // A generous guess from the size; capped by the file so a bad file cannot make it huge.
  pos.reserve(std::min<size_t>(text.size() / 40, size_t(1) << 24));

  // Does the file name objects with `o`? Then `g` only names groups inside objects.
  bool hasO = false;
  {
    const char* p = text.data();
    const char* end = p + text.size();
    for (const char* q = p; q < end; ++q) {
      if ((q == p || q[-1] == '\n' || q[-1] == '\r') && *q == 'o' && q + 1 < end && isSpace(q[1])) {
        hasO = true;
        break;
      }
    }
  }

  std::vector<ObjGroup> groups;
  std::map<std::string, size_t> groupByName;
  size_t current = SIZE_MAX;
  auto select = [&](const std::string& name) {
    auto it = groupByName.find(name);
    if (it != groupByName.end()) {
      current = it->second;
      return;
    }
    groupByName[name] = groups.size();
    current = groups.size();
    groups.emplace_back();
    groups.back().name = name;
  };

  uint32_t material = kNone;
  std::map<std::string, bool> warnedMaterial;
  size_t lines = 0, points = 0, shortFaces = 0, freeform = 0;
  std::vector<int64_t> corners;  // v, vt, vn per corner
  std::vector<uint32_t> polyV, tri;
  const std::string dir = directoryOf(in.name);

  LineReader lr(text, true);
  std::string_view line;
  while (lr.next(line)) {
    Cursor c(withoutComment(line));
    if (c.atEnd()) continue;
    std::string_view key = c.token();
    const size_t ln = lr.lineNumber();
    if (key == "v") {
      double x[3];
      for (double& f : x) {
        const char* at = c.p;
        NumberResult r = parseCoordinate(c, f);
        if (r == NumberResult::Missing) failLine(in, ln, "vertex needs 3 coordinates");
        if (r == NumberResult::Bad) {
          Cursor t(std::string_view(at, size_t(c.end - at)));
          failLine(in, ln, "bad or non-finite vertex coordinate " + quoteToken(t.token()));
        }
        if (!coordinateInRange(f)) failLine(in, ln, coordinateRangeMessage());
      }
      pos.emplace_back(x[0], x[1], x[2]);
    } else if (key == "vt") {
      // OBJ's v runs up from the image's bottom row, Object::cornerUVs' down from its top row:
      // 1 - v in double, so that the exporter's 1 - v (written in double) reads back exact.
      double t[2] = {0.0, 0.0};
      for (int k = 0; k < 2; ++k) {
        NumberResult r = parseReal(c, t[k]);
        if (r == NumberResult::Missing && k == 1) break;
        if (r != NumberResult::Ok || !(std::fabs(t[k]) <= 3.4e38)) failLine(in, ln, "bad texture coordinate");
      }
      uv.emplace_back(float(t[0]), float(1.0 - t[1]));
    } else if (key == "vn") {
      float x[3];
      for (float& f : x)
        if (parseFloat(c, f) != NumberResult::Ok) failLine(in, ln, "normal needs 3 finite numbers");
      nrm.emplace_back(x[0], x[1], x[2]);
    } else if (key == "f" || key == "fo") {
      corners.clear();
      for (;;) {
        std::string_view t = c.token();
        if (t.empty()) break;
        int64_t idx[3];
        if (!corner(t, idx)) failLine(in, ln, "bad face corner " + quoteToken(t));
        const size_t counts[3] = {pos.size(), uv.size(), nrm.size()};
        static const char* what[3] = {"vertex", "texture coordinate", "normal"};
        static const char* whats[3] = {"vertices", "texture coordinates", "normals"};
        for (int k = 0; k < 3; ++k) {
          if (k > 0 && idx[k] == 0) {
            corners.push_back(-1);
            continue;
          }
          int64_t i = idx[k] < 0 ? int64_t(counts[k]) + idx[k] : idx[k] - 1;
          if (idx[k] == 0 || i < 0 || i >= int64_t(counts[k]))
            failLine(in, ln, std::string(what[k]) + " index " + std::to_string(idx[k]) + " out of range (" +
                                 std::to_string(counts[k]) + " " + whats[k] + ")");
          corners.push_back(i);
        }
      }
      const size_t n = corners.size() / 3;
      if (n < 3) {
        ++shortFaces;
        continue;
      }
      if (current == SIZE_MAX) select(stemOf(in.name));
      ObjGroup& g = groups[current];
      polyV.resize(n);
      for (size_t k = 0; k < n; ++k) polyV[k] = uint32_t(corners[3 * k]);
      if (!haveFace) haveFace = true, firstUsed = pos[polyV[0]];
      tri.clear();
      triangulateIndexed(pos, polyV.data(), n, tri);
      for (uint32_t k : tri) {
        g.v.push_back(polyV[k]);
        int64_t t = corners[3 * k + 1], nn = corners[3 * k + 2];
        g.vt.push_back(t < 0 ? kNone : uint32_t(t));
        g.vn.push_back(nn < 0 ? kNone : uint32_t(nn));
        g.cornersWithUV += t >= 0;
        g.cornersWithNormal += nn >= 0;
      }
      for (size_t k = 0; k < tri.size() / 3; ++k) {
        g.material.push_back(material);
        g.face.push_back(g.faces);
      }
      ++g.faces;
    } else if (key == "o") {
      std::string name(c.rest());
      select(name.empty() ? stemOf(in.name) : name);
    } else if (key == "g") {
      if (!hasO) {
        std::string name(c.rest());
        select(name.empty() ? "default" : name);
      }
    } else if (key == "usemtl") {
      std::string name(c.rest());
      auto it = mtl.byName.find(name);
      if (it != mtl.byName.end()) {
        material = it->second;
      } else {
        material = kNone;  // finishScene gives these triangles the default material
        if (!warnedMaterial[name])
          scene.warnings.push_back(in.name + ": line " + std::to_string(ln) + ": material '" + name +
                                   "' is not defined; using the default material");
        warnedMaterial[name] = true;
      }
    } else if (key == "mtllib") {
      std::string all(c.rest());
      // File names may contain spaces: try the whole remainder first, then word by word.
      std::vector<std::string> names;
      std::string whole = resolvePath(dir, all);
      std::string probe;
      if (in.options->readExternalFiles && tryReadFile(whole, probe)) {
        parseMtl(in, whole, probe, scene, mtl);
        continue;
      }
      Cursor w(all);
      for (std::string_view t = w.token(); !t.empty(); t = w.token()) names.emplace_back(t);
      for (const std::string& nm : names) {
        std::string path = resolvePath(dir, nm);
        std::string bytes;
        if (!in.options->readExternalFiles) {
          scene.warnings.push_back(in.name + ": line " + std::to_string(ln) + ": material library '" + nm +
                                   "' not read (external files disabled)");
        } else if (tryReadFile(path, bytes)) {
          parseMtl(in, path, bytes, scene, mtl);
        } else {
          scene.warnings.push_back(in.name + ": line " + std::to_string(ln) + ": material library '" + nm +
                                   "' not found");
        }
      }
    } else if (key == "l") {
      ++lines;
    } else if (key == "p") {
      ++points;
    } else if (key == "curv" || key == "curv2" || key == "surf") {
      ++freeform;
    }
    // s, mg, usemap, maplib, cstype, deg, parm, trim, hole, end, ... do not change geometry here.
  }

  std::string skipped;
  noteSkipped(in, scene, skipped, lines, "line elements (l)");
  noteSkipped(in, scene, skipped, points, "point elements (p)");
  noteSkipped(in, scene, skipped, shortFaces, "faces with fewer than 3 vertices");
  noteSkipped(in, scene, skipped, freeform, "free-form curves/surfaces");

  scene.origin = originOf(firstUsed);
  // Corner UVs are the ones the base colour map reads (or, without one, the emission map): its
  // -s and -o applied here, so that the preview and the exported files show the map as placed.
  std::vector<MapPlacement> placement(scene.materials.size());
  for (uint32_t mi = 0; mi < scene.materials.size(); ++mi) {
    const Material& mat = scene.materials[mi];
    const auto a = mtl.albedoPlacement.find(mi), e = mtl.emissionPlacement.find(mi);
    if (mat.albedoTexture >= 0 && a != mtl.albedoPlacement.end()) placement[mi] = a->second;
    else if (mat.emissionTexture >= 0 && e != mtl.emissionPlacement.end()) placement[mi] = e->second;
    if (mat.albedoTexture >= 0 && mat.emissionTexture >= 0 && a != mtl.albedoPlacement.end() &&
        e != mtl.emissionPlacement.end() && !(a->second == e->second))
      scene.warnings.push_back(in.name + ": material '" + mat.name + "': map_Ke has other -s/-o than map_Kd; both "
                               "are read with map_Kd's");
  }
  // Each group becomes an Object with its own compact vertex list.
  std::vector<uint32_t> remap(pos.size(), kNone), stamp(pos.size(), kNone);
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    ObjGroup& g = groups[gi];
    if (g.v.empty()) continue;
    Object o;
    o.name = g.name;
    const size_t nc = g.v.size();
    o.triangles.resize(nc / 3);
    for (size_t k = 0; k < nc; ++k) {
      uint32_t v = g.v[k];
      if (stamp[v] != gi) {
        stamp[v] = uint32_t(gi);
        remap[v] = uint32_t(o.positions.size());
        o.positions.push_back(glm::vec3(pos[v] - scene.origin));
      }
      o.triangles[k / 3][k % 3] = remap[v];
    }
    if (g.cornersWithUV == nc) {
      o.cornerUVs.resize(nc);
      for (size_t k = 0; k < nc; ++k) {
        glm::vec2 q = uv[g.vt[k]];  // v already turned down (the "vt" statement)
        const uint32_t mi = g.material[k / 3];
        if (mi < placement.size() && !placement[mi].identity()) {
          // -s and -o act on the file's upward v: 1 - ((1 - v) s + o).
          const MapPlacement& pl = placement[mi];
          q = glm::vec2(float(q.x * pl.su + pl.ou), float(1.0 - ((1.0 - q.y) * pl.sv + pl.ov)));
          if (!std::isfinite(q.x) || !std::isfinite(q.y))
            fail(in, "object '" + g.name + "': a texture coordinate is out of the float range after map -s/-o");
        }
        o.cornerUVs[k] = q;
      }
    } else if (g.cornersWithUV) {
      scene.warnings.push_back(in.name + ": object '" + g.name +
                               "': only some faces have texture coordinates; its UVs are dropped");
    }
    if (g.cornersWithNormal == nc) {
      o.cornerNormals.resize(nc);
      for (size_t k = 0; k < nc; ++k) o.cornerNormals[k] = nrm[g.vn[k]];
    } else if (g.cornersWithNormal) {
      scene.warnings.push_back(in.name + ": object '" + g.name +
                               "': only some faces have normals; its normals are dropped");
    }
    o.triangleMaterial = std::move(g.material);
    o.triangleFace = std::move(g.face);
    scene.objects.push_back(std::move(o));
    g = ObjGroup();
  }
  finishScene(in, scene, skipped);
  return scene;
}

}  // namespace radatlas::io
