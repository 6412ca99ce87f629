// radatlas io: format detection, dispatch and helpers shared by every importer.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/file.h"
#include "io/io_internal.h"

namespace radatlas {
namespace io {

void fail(const Input& in, const std::string& message) { throw Error(in.name + ": " + message); }

void failLine(const Input& in, size_t line, const std::string& message) {
  throw Error(in.name + ": line " + std::to_string(line) + ": " + message);
}

std::string_view checkText(const Input& in) {
  std::string_view b = in.bytes;
  if (b.size() >= 2 && ((uint8_t(b[0]) == 0xFE && uint8_t(b[1]) == 0xFF) ||
                        (uint8_t(b[0]) == 0xFF && uint8_t(b[1]) == 0xFE)))
    fail(in, "UTF-16 text is not supported (convert to UTF-8)");
  if (b.size() >= 3 && uint8_t(b[0]) == 0xEF && uint8_t(b[1]) == 0xBB && uint8_t(b[2]) == 0xBF)
    b.remove_prefix(3);
  // UTF-16 without a BOM: ASCII text interleaved with NULs.
  size_t n = std::min<size_t>(b.size(), 512), zeros = 0;
  for (size_t i = 0; i < n; ++i) zeros += b[i] == '\0';
  if (n >= 8 && zeros * 3 >= n) fail(in, "UTF-16 text is not supported (convert to UTF-8)");
  return b;
}

bool tryReadFile(const std::string& path, std::string& out) {
  // Regular files only, opened non-blocking: a reference naming a FIFO or device never blocks.
  if (!isRegularFile(path)) return false;
  try {
    out = readRegularFile(path);
    return true;
  } catch (const Error&) {
    return false;
  }
}

std::string readFile(const std::string& path) { return readRegularFile(path); }

std::string directoryOf(const std::string& path) {
  size_t s = path.find_last_of('/');
  return s == std::string::npos ? std::string() : path.substr(0, s + 1);
}

std::string stemOf(const std::string& path) {
  size_t s = path.find_last_of('/');
  std::string base = s == std::string::npos ? path : path.substr(s + 1);
  size_t d = base.find_last_of('.');
  if (d != std::string::npos && d > 0) base.resize(d);
  return base;
}

std::string sniffImageMime(const void* data, size_t size) {
  const uint8_t* b = static_cast<const uint8_t*>(data);
  if (size >= 8 && std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0) return "image/png";
  if (size >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return "image/jpeg";
  return "";
}

void noteSkipped(const Input& in, Scene& scene, std::string& skipped, size_t n, const char* what) {
  if (!n) return;
  std::string s = std::to_string(n) + " " + what;
  scene.warnings.push_back(in.name + ": skipped " + s);
  skipped += (skipped.empty() ? "" : ", ") + s;
}

void finishScene(const Input& in, Scene& scene, const std::string& skipped) {
  scene.objects.erase(std::remove_if(scene.objects.begin(), scene.objects.end(),
                                     [](const Object& o) { return o.triangles.empty(); }),
                      scene.objects.end());
  if (scene.objects.empty())
    fail(in, skipped.empty() ? std::string("no triangles") : "no triangles (skipped " + skipped + ")");
  // A triangle whose material index is not in the list gets the default grey material.
  uint32_t defaultId = std::numeric_limits<uint32_t>::max();
  for (Object& o : scene.objects) {
    o.triangleMaterial.resize(o.triangles.size(), std::numeric_limits<uint32_t>::max());
    o.triangleFace.resize(o.triangles.size(), 0);
    for (uint32_t& m : o.triangleMaterial) {
      if (m < scene.materials.size() && m != defaultId) continue;
      if (defaultId == std::numeric_limits<uint32_t>::max()) {
        defaultId = uint32_t(scene.materials.size());
        Material d;
        d.name = "default";
        scene.materials.push_back(d);
      }
      m = defaultId;
    }
  }
}

namespace {

std::string lowerExtension(const std::string& name) {
  size_t s = name.find_last_of('/');
  size_t d = name.find_last_of('.');
  if (d == std::string::npos || (s != std::string::npos && d < s)) return "";
  std::string e = name.substr(d + 1);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

bool startsWith(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

SceneFormat sniff(std::string_view b) {
  if (b.size() >= 4 && std::memcmp(b.data(), "glTF", 4) == 0) return SceneFormat::Glb;
  if (startsWith(b, "ply\n") || startsWith(b, "ply\r\n")) return SceneFormat::Ply;
  if (b.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, b.data() + 80, 4);
    if (84 + 50 * uint64_t(n) == b.size()) return SceneFormat::Stl;
  }
  std::string_view head = b.substr(0, 4096);
  size_t i = 0;
  while (i < head.size() && std::isspace(static_cast<unsigned char>(head[i]))) ++i;
  head.remove_prefix(i);
  if (startsWith(head, "solid")) return SceneFormat::Stl;
  if (startsWith(head, "{") && head.find("\"asset\"") != std::string_view::npos) return SceneFormat::Gltf;
  // OFF: the first word that is not a comment ends in "OFF".
  {
    LineReader lr(head);
    std::string_view line;
    while (lr.next(line)) {
      Cursor c(line);
      std::string_view t = c.token();
      if (t.empty() || t[0] == '#') continue;
      if (t.size() >= 3 && t.size() <= 8 && t.substr(t.size() - 3) == "OFF") return SceneFormat::Off;
      break;
    }
  }
  // OBJ: its keywords start the lines.
  {
    LineReader lr(head);
    std::string_view line;
    int hits = 0;
    while (lr.next(line)) {
      Cursor c(line);
      std::string_view t = c.token();
      if (t == "v" || t == "vt" || t == "vn" || t == "f" || t == "o" || t == "g" || t == "mtllib" ||
          t == "usemtl")
        ++hits;
      else if (!t.empty() && t[0] != '#' && t != "s" && t != "l" && t != "p")
        return hits ? SceneFormat::Obj : SceneFormat::Unknown;
      if (hits >= 2) return SceneFormat::Obj;
    }
    if (hits) return SceneFormat::Obj;
  }
  return SceneFormat::Unknown;
}

}  // namespace
}  // namespace io

SceneFormat detectSceneFormat(const std::string& name, const void* data, size_t size) {
  std::string_view b(static_cast<const char*>(data), size);
  std::string ext = io::lowerExtension(name);
  SceneFormat byContent = io::sniff(b);
  // Unmistakable magic wins over a wrong extension.
  if (byContent == SceneFormat::Glb || byContent == SceneFormat::Ply) return byContent;
  if (ext == "obj") return SceneFormat::Obj;
  if (ext == "ply") return SceneFormat::Ply;
  if (ext == "off") return SceneFormat::Off;
  if (ext == "stl") return SceneFormat::Stl;
  if (ext == "gltf") return SceneFormat::Gltf;
  if (ext == "glb") return SceneFormat::Glb;
  return byContent;
}

Scene importSceneFromMemory(const std::string& name, const void* data, size_t size,
                            const ImportOptions& options) {
  io::Input in;
  in.name = name;
  in.bytes = std::string_view(static_cast<const char*>(data), size);
  in.options = &options;
  SceneFormat f = detectSceneFormat(name, data, size);
  if (f == SceneFormat::Unknown) {
    std::string ext = io::lowerExtension(name);
    if (size == 0 && ext.empty()) io::fail(in, "empty file");
    io::fail(in, "unsupported format" + (ext.empty() ? std::string() : " '." + ext + "'") +
                     " (supported: obj, ply, off, stl, gltf, glb)");
  }
  if (size == 0) io::fail(in, "empty file");
  Scene s;
  switch (f) {
    case SceneFormat::Obj: s = io::importObj(in); break;
    case SceneFormat::Ply: s = io::importPly(in); break;
    case SceneFormat::Off: s = io::importOff(in); break;
    case SceneFormat::Stl: s = io::importStl(in); break;
    case SceneFormat::Gltf: s = io::importGltf(in, false); break;
    case SceneFormat::Glb: s = io::importGltf(in, true); break;
    case SceneFormat::Unknown: break;
  }
  s.source = name;
  return s;
}

Scene importScene(const std::string& path, const ImportOptions& options) {
  std::string data = io::readFile(path);
  try {
    return importSceneFromMemory(path, data.data(), data.size(), options);
  } catch (const std::bad_alloc&) {
    throw Error(path + ": out of memory while importing", Error::System);
  } catch (const std::length_error&) {
    throw Error(path + ": out of memory while importing", Error::System);
  }
}

}  // namespace radatlas
