// radatlas io: OBJ and glTF/GLB export of a scene with lightmap UVs.
#include "radatlas/export.h"

#include "core/file.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <tuple>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "io/io_internal.h"

namespace radatlas {
namespace {

using nlohmann::json;

// Nine significant digits (%.9g). Not the shortest text that reads back as the same float: a
// reader that parses into double (atlas-metrics does, and snaps to 1/65536 texel) must land
// within a few 1e-6 texels of the float, or a UV placed exactly on a texel corner (the point charts
// of degenerate triangles) moves into a texel. Measured: the shortest form put 20 texel conflicts
// and 180 bleed texels into poolTable's atlas.
void appendFloat(std::string& out, float v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);
  out.append(buf, r.ptr);
}

// One OBJ line: the tag, then the values in appendFloat's digits.
void appendLine(std::string& out, const char* tag, std::initializer_list<float> values) {
  out += tag;
  for (float v : values) out += ' ', appendFloat(out, v);
  out += '\n';
}

// Corner k of triangle t's normal as written: the object's, or where that is zero or not finite
// the unit face normal ((0, 0, 1) for a triangle of no area); made unit when `unit` (glTF
// requires it).
glm::vec3 writtenNormal(const Object& o, size_t t, int k, bool unit) {
  glm::vec3 v = o.cornerNormals[3 * t + size_t(k)];
  float l = glm::length(v);
  if (!(l > 1e-20f) || !std::isfinite(l)) {
    const glm::uvec3 T = o.triangles[t];
    v = glm::cross(o.positions[T.y] - o.positions[T.x], o.positions[T.z] - o.positions[T.x]);
    l = glm::length(v);
    unit = true;
  }
  if (!unit) return v;
  return l > 1e-30f && std::isfinite(l) ? v / l : glm::vec3(0, 0, 1);
}

// Normals by their bits: equal floats, one vn.
struct NormalBitsHash {
  size_t operator()(const std::array<uint32_t, 3>& b) const {
    return size_t((uint64_t(b[0]) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(b[1]) << 21) ^ b[2]);
  }
};

// origin + v (Scene::origin, a whole number), with the digits v's 9 carry beyond the origin's, up
// to 15. v's shortest decimal form is added, not its binary value, so that 0.17 from the origin
// prints as ...0.17 rather than with the float's binary tail.
void appendOffset(std::string& out, double origin, float v) {
  if (origin == 0.0) return appendFloat(out, v);
  char buf[40];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round trip
  *r.ptr = 0;
  const double w = origin + std::strtod(buf, nullptr);
  const int digitsOrigin = int(std::floor(std::log10(std::abs(origin)))) + 1;
  const int digitsV = v != 0.0f ? int(std::floor(std::log10(std::abs(double(v))))) + 1 : digitsOrigin;
  // At most 15: a double's decimal digits; more would print the binary tail of the sum.
  const int precision = std::clamp(9 + std::max(0, digitsOrigin - digitsV), 9, 15);
  r = std::to_chars(buf, buf + sizeof buf, w, std::chars_format::general, precision);
  out.append(buf, r.ptr);
}

void appendUint(std::string& out, uint64_t v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

std::string lowerExt(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

const std::vector<std::vector<glm::vec2>>* checkedLightmapUVs(const std::string& path, const Scene& scene,
                                                             const ExportOptions& options) {
  const auto* uv = options.lightmapUVs;
  if (!uv) return nullptr;
  if (uv->size() != scene.objects.size())
    throw Error(path + ": lightmap UVs for " + std::to_string(uv->size()) + " objects, scene has " +
                std::to_string(scene.objects.size()));
  for (size_t o = 0; o < uv->size(); ++o) {
    if ((*uv)[o].size() != 3 * scene.objects[o].triangles.size())
      throw Error(path + ": object " + std::to_string(o) + ": " + std::to_string((*uv)[o].size()) +
                  " lightmap UVs, expected 3 per triangle (" + std::to_string(3 * scene.objects[o].triangles.size()) + ")");
    for (const glm::vec2& t : (*uv)[o])
      if (!std::isfinite(t.x) || !std::isfinite(t.y)) throw Error(path + ": non-finite lightmap UV");
  }
  return uv;
}

const std::vector<std::vector<uint32_t>>* checkedLightmapPages(const std::string& path, const Scene& scene,
                                                               const ExportOptions& options) {
  const auto* pages = options.lightmapPages;
  if (!pages) return nullptr;
  if (pages->size() != scene.objects.size())
    throw Error(path + ": ExportOptions::lightmapPages has " + std::to_string(pages->size()) + " objects, the scene " +
                std::to_string(scene.objects.size()));
  for (size_t o = 0; o < pages->size(); ++o)
    if ((*pages)[o].size() != scene.objects[o].triangles.size())
      throw Error(path + ": ExportOptions::lightmapPages: object " + std::to_string(o) + " has " +
                  std::to_string((*pages)[o].size()) + " pages for " + std::to_string(scene.objects[o].triangles.size()) +
                  " triangles");
  return pages;
}

void checkScene(const std::string& path, const Scene& scene) {
  for (int a = 0; a < 3; ++a)
    if (!(std::abs(scene.origin[a]) <= 1e30)) throw Error(path + ": the scene's origin is not finite or beyond 1e30");
  for (const Object& o : scene.objects) {
    if (o.triangleMaterial.size() != o.triangles.size())
      throw Error(path + ": object '" + o.name + "' has " + std::to_string(o.triangleMaterial.size()) +
                  " material ids for " + std::to_string(o.triangles.size()) + " triangles");
    for (uint32_t m : o.triangleMaterial)
      if (m >= scene.materials.size()) throw Error(path + ": object '" + o.name + "' uses a missing material");
    for (const glm::uvec3& t : o.triangles)
      if (t.x >= o.positions.size() || t.y >= o.positions.size() || t.z >= o.positions.size())
        throw Error(path + ": object '" + o.name + "' has a vertex index out of range");
    // A NaN or inf would be written as text no reader takes (OBJ) or as an invalid accessor (glTF).
    for (size_t v = 0; v < o.positions.size(); ++v)
      if (!std::isfinite(o.positions[v].x + o.positions[v].y + o.positions[v].z))
        throw Error(path + ": object '" + o.name + "' vertex " + std::to_string(v) + " has a non-finite position");
    for (const glm::vec2& q : o.cornerUVs)
      if (!std::isfinite(q.x + q.y)) throw Error(path + ": object '" + o.name + "' has a non-finite material UV");
    if (!o.cornerUVs.empty() && o.cornerUVs.size() != 3 * o.triangles.size())
      throw Error(path + ": object '" + o.name + "' has a wrong number of corner UVs");
    if (!o.cornerNormals.empty() && o.cornerNormals.size() != 3 * o.triangles.size())
      throw Error(path + ": object '" + o.name + "' has a wrong number of corner normals");
  }
}

// OBJ/MTL names end at the line end: control characters would break the file.
std::string objName(const std::string& name, const std::string& fallback) {
  std::string n = name.empty() ? fallback : name;
  for (char& c : n)
    if (static_cast<unsigned char>(c) < 32) c = '_';
  return n;
}

// A texture path as the MTL beside `objPath` should name it: relative to the MTL's directory
// when possible, else absolute.
std::string mtlTexturePath(const std::string& objPath, const std::string& uri) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path abs = fs::absolute(uri, ec);
  if (ec) return uri;
  fs::path rel = fs::relative(abs, fs::absolute(fs::path(objPath), ec).parent_path(), ec);
  return ec || rel.empty() ? abs.string() : rel.string();
}

}  // namespace

std::vector<uint32_t> gltfTriangleOrder(const Object& object, const std::vector<uint32_t>& pages) {
  // Primitives by (material, page) in first-use order; triangles in input order within each.
  std::vector<std::pair<uint32_t, uint32_t>> keys;
  std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> byKey;
  for (uint32_t t = 0; t < object.triangles.size(); ++t) {
    const auto key = std::make_pair(t < object.triangleMaterial.size() ? object.triangleMaterial[t] : 0u,
                                    t < pages.size() ? pages[t] : 0u);
    auto& v = byKey[key];
    if (v.empty()) keys.push_back(key);
    v.push_back(t);
  }
  std::vector<uint32_t> order;
  order.reserve(object.triangles.size());
  for (const auto& k : keys) order.insert(order.end(), byKey[k].begin(), byKey[k].end());
  return order;
}

void writeObj(const std::string& path, const Scene& scene, const ExportOptions& options) {
  checkScene(path, scene);
  const auto* lm = checkedLightmapUVs(path, scene, options);
  const auto* pages = lm ? checkedLightmapPages(path, scene, options) : nullptr;
  const std::string mtlName = std::filesystem::path(path).stem().string() + ".mtl";
  auto writeMtl = [&] {
    if (!options.objWriteMtl || scene.materials.empty()) return;
    std::string mtl = "# radatlas materials\n";
    for (size_t mi = 0; mi < scene.materials.size(); ++mi) {
      const Material& m = scene.materials[mi];
      mtl += "newmtl " + objName(m.name, "material" + std::to_string(mi)) + "\nKd ";
      for (int c = 0; c < 3; ++c) appendFloat(mtl, m.albedo[c]), mtl += c < 2 ? " " : "\nKe ";
      for (int c = 0; c < 3; ++c) appendFloat(mtl, m.emission[c]), mtl += c < 2 ? " " : "\nd ";
      appendFloat(mtl, m.opacity);
      mtl += '\n';
      if (m.albedoTexture >= 0 && size_t(m.albedoTexture) < scene.textures.size() &&
          !scene.textures[m.albedoTexture].uri.empty())
        mtl += "map_Kd " + mtlTexturePath(path, scene.textures[m.albedoTexture].uri) + "\n";
    }
    writeFileAtomic(std::filesystem::path(path).replace_filename(mtlName).string(), mtl.data(), mtl.size());
  };
  // Streamed in pieces of about kPiece bytes: a million-triangle mesh is some 150 MB of text.
  constexpr size_t kPiece = size_t(1) << 20;
  writeFileAtomicStreamed(path, [&](const FileSink& write) {
    std::string out;
    out.reserve(kPiece + 4096);
    auto piece = [&] {
      if (out.size() >= kPiece) write(out.data(), out.size()), out.clear();
    };
    out += "# radatlas ";
    out += version();
    out += lm ? " export: vt = lightmap UVs\n" : " export\n";
    if (pages) out += "# vt lie in [0,1] of their atlas page: the faces after `g lightmap_page_P` use page P\n";
    if (options.objWriteMtl && !scene.materials.empty()) out += "mtllib " + mtlName + "\n";
    uint64_t vBase = 1, tBase = 1, nBase = 1;
    for (size_t oi = 0; oi < scene.objects.size(); ++oi) {
      const Object& o = scene.objects[oi];
      out += "o " + objName(o.name, "object" + std::to_string(oi)) + "\n";
      for (const glm::vec3& p : o.positions) {
        out += "v ";
        appendOffset(out, scene.origin.x, p.x);
        out += ' ';
        appendOffset(out, scene.origin.y, p.y);
        out += ' ';
        appendOffset(out, scene.origin.z, p.z);
        out += '\n';
        piece();
      }
      const std::vector<glm::vec2>* uv = lm ? &(*lm)[oi] : (o.cornerUVs.empty() ? nullptr : &o.cornerUVs);
      // OBJ's v runs up from the image's bottom row; radatlas's UVs (material and lightmap alike)
      // run down from the top row, as glTF's and the lightmap images' rows do.
      if (uv)
        for (const glm::vec2& t : *uv) {
          // 1 - v is exact in double; its shortest double text reads back (as double, or through
          // the importer's 1 - v) to the float v exactly.
          char buf[40];
          out += "vt ";
          appendFloat(out, t.x);
          const auto r = std::to_chars(buf, buf + sizeof buf, 1.0 - double(t.y));
          out += ' ';
          out.append(buf, r.ptr);
          out += '\n';
          piece();
        }
      // Normals (the file's vn, kept through import): one vn per distinct value, in order of first
      // use (writtenNormal).
      size_t nCount = 0;
      std::vector<uint32_t> nIndex;
      if (o.cornerNormals.size() == 3 * o.triangles.size() && !o.triangles.empty()) {
        nIndex.resize(o.cornerNormals.size());
        std::unordered_map<std::array<uint32_t, 3>, uint32_t, NormalBitsHash> seen;
        for (size_t t = 0; t < o.triangles.size(); ++t)
          for (int k = 0; k < 3; ++k) {
            const glm::vec3 n = writtenNormal(o, t, k, false);
            std::array<uint32_t, 3> bits;
            std::memcpy(bits.data(), &n, sizeof n);
            const auto [it, fresh] = seen.try_emplace(bits, uint32_t(seen.size()));
            if (fresh) {
              appendLine(out, "vn", {n.x, n.y, n.z});
              piece();
            }
            nIndex[3 * t + k] = it->second;
          }
        nCount = seen.size();
      }
      uint32_t current = UINT32_MAX, currentPage = UINT32_MAX;
      for (size_t t = 0; t < o.triangles.size(); ++t) {
        // Pages in runs, as materials: the faces keep their order.
        if (pages && (*pages)[oi][t] != currentPage) {
          currentPage = (*pages)[oi][t];
          out += "g lightmap_page_" + std::to_string(currentPage) + "\n";
        }
        if (options.objWriteMtl && o.triangleMaterial[t] != current) {
          current = o.triangleMaterial[t];
          out += "usemtl " + objName(scene.materials[current].name, "material" + std::to_string(current)) + "\n";
        }
        out += 'f';
        for (int k = 0; k < 3; ++k) {
          out += ' ';
          appendUint(out, vBase + o.triangles[t][k]);
          if (uv) {
            out += '/';
            appendUint(out, tBase + 3 * t + k);
          }
          if (!nIndex.empty()) {
            out += uv ? "/" : "//";
            appendUint(out, nBase + nIndex[3 * t + k]);
          }
        }
        out += '\n';
        piece();
      }
      vBase += o.positions.size();
      if (uv) tBase += uv->size();
      nBase += nCount;
    }
    write(out.data(), out.size());
    // The MTL once every OBJ byte is written (before the OBJ is renamed into place): an OBJ that
    // fails to write leaves the old MTL, not a new one beside the old OBJ; an MTL that fails
    // removes the OBJ's temporary.
    writeMtl();
  });
}

namespace {

class GltfBuilder {
 public:
  std::vector<uint8_t> bin;
  json views = json::array(), accessors = json::array(), images = json::array(), textures = json::array(),
       samplers = json::array();

  int view(const void* data, size_t size, int target) {
    while (bin.size() % 4) bin.push_back(0);
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
    if (target) v["target"] = target;
    const uint8_t* b = static_cast<const uint8_t*>(data);
    bin.insert(bin.end(), b, b + size);
    views.push_back(v);
    return int(views.size() - 1);
  }

  int accessor(const void* data, size_t count, const char* type, int comps, int componentType, int target,
               bool minmax = false) {
    const size_t csize = componentType == 5126 || componentType == 5125 ? 4 : 2;
    json a = {{"bufferView", view(data, count * comps * csize, target)},
              {"componentType", componentType},
              {"count", count},
              {"type", type}};
    if (minmax && componentType == 5126) {
      const float* f = static_cast<const float*>(data);
      std::vector<float> lo(comps, 0.0f), hi(comps, 0.0f);
      for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < comps; ++c) {
          float v = f[i * comps + c];
          if (i == 0 || v < lo[c]) lo[c] = v;
          if (i == 0 || v > hi[c]) hi[c] = v;
        }
      a["min"] = lo;
      a["max"] = hi;
    }
    accessors.push_back(a);
    return int(accessors.size() - 1);
  }

  int image(const std::vector<uint8_t>& bytes, const std::string& mime) {
    images.push_back({{"bufferView", view(bytes.data(), bytes.size(), 0)}, {"mimeType", mime}});
    return int(images.size() - 1);
  }
  int texture(int image, int sampler) {
    textures.push_back({{"source", image}, {"sampler", sampler}});
    return int(textures.size() - 1);
  }
};

std::string base64(const uint8_t* d, size_t n) {
  static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    uint32_t v = uint32_t(d[i]) << 16 | (i + 1 < n ? uint32_t(d[i + 1]) << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += i + 1 < n ? tbl[(v >> 6) & 63] : '=';
    out += i + 2 < n ? tbl[v & 63] : '=';
  }
  return out;
}

}  // namespace

std::vector<std::string> exportFiles(const std::string& path, const ExportOptions& options) {
  // The names below are the ones writeObj and writeGltf build.
  const std::filesystem::path p(path), dir = p.parent_path();
  std::vector<std::string> files{path};
  const std::string ext = lowerExt(path);
  if (ext == ".obj") {
    if (options.objWriteMtl) files.push_back(std::filesystem::path(p).replace_filename(p.stem().string() + ".mtl").string());
  } else if (ext != ".glb") {
    if (!options.gltfEmbedBuffers) files.push_back((dir / (p.stem().string() + ".bin")).string());
    for (const ExportLightmap& l : options.lightmaps)
      if (!l.uri.empty()) files.push_back((dir / l.uri).string());
  }
  return files;
}

void writeGltf(const std::string& path, const Scene& scene, const ExportOptions& options) {
  checkScene(path, scene);
  const auto* lm = checkedLightmapUVs(path, scene, options);
  const auto* lmPages = checkedLightmapPages(path, scene, options);
  const std::string ext = lowerExt(path);
  if (ext != ".gltf" && ext != ".glb") throw Error(path + ": glTF output needs a .gltf or .glb extension");
  const bool glb = ext == ".glb";
  if (!options.lightmaps.empty() && !lm) throw Error(path + ": lightmaps given without lightmap UVs");
  const std::filesystem::path outDir = std::filesystem::path(path).parent_path();

  GltfBuilder b;
  json extensionsUsed = json::array();
  auto use = [&](const char* e) {
    if (std::find(extensionsUsed.begin(), extensionsUsed.end(), e) == extensionsUsed.end()) extensionsUsed.push_back(e);
  };
  // Samplers are added on first use (an unused one is reported by the validator).
  int materialSampler = -1, lightmapSampler = -1;
  auto sampler = [&](bool lightmap) {
    int& s = lightmap ? lightmapSampler : materialSampler;
    if (s < 0) {
      if (lightmap) b.samplers.push_back({{"magFilter", 9729}, {"minFilter", 9729}, {"wrapS", 33071}, {"wrapT", 33071}});
      else b.samplers.push_back({{"magFilter", 9729}, {"minFilter", 9987}});
      s = int(b.samplers.size() - 1);
    }
    return s;
  };

  // Scene textures usable by glTF (PNG/JPEG), embedded once each.
  std::map<int, int> gltfTexture;
  auto sceneTexture = [&](int t) -> int {
    if (t < 0 || size_t(t) >= scene.textures.size()) return -1;
    auto it = gltfTexture.find(t);
    if (it != gltfTexture.end()) return it->second;
    const Texture& tex = scene.textures[t];
    std::vector<uint8_t> bytes = tex.encoded;
    if (bytes.empty() && !tex.uri.empty()) {
      std::string s;
      if (io::tryReadFile(tex.uri, s)) bytes.assign(s.begin(), s.end());
    }
    std::string mime = io::sniffImageMime(bytes.data(), bytes.size());
    int id = -1;
    if (!mime.empty()) id = b.texture(b.image(bytes, mime), sampler(false));  // other formats are not glTF core
    gltfTexture[t] = id;
    return id;
  };

  // Every page a triangle uses needs its images when there are lightmaps (checked before
  // anything is written beside a .gltf).
  if (!options.lightmaps.empty() && lmPages)
    for (size_t o = 0; o < lmPages->size(); ++o)
      for (uint32_t page : (*lmPages)[o])
        if (std::none_of(options.lightmaps.begin(), options.lightmaps.end(),
                         [&](const ExportLightmap& l) { return l.page == page; }))
          throw Error(path + ": object " + std::to_string(o) + " uses lightmap page " + std::to_string(page) +
                      ", ExportOptions::lightmaps has no image for it");

  // Lightmap textures.
  std::vector<int> lightmapTexture;
  for (size_t i = 0; i < options.lightmaps.size(); ++i) {
    const ExportLightmap& l = options.lightmaps[i];
    if (io::sniffImageMime(l.png.data(), l.png.size()) != "image/png")
      throw Error(path + ": lightmap " + std::to_string(i) + " ('" + l.group + "') is not PNG data");
    if (!std::isfinite(l.intensity) || l.intensity < 0)
      throw Error(path + ": ExportLightmap::intensity of lightmap " + std::to_string(i) + " ('" + l.group +
                  "') must be finite and >= 0");
    int img;
    if (!glb && !l.uri.empty()) {
      writeFileAtomic((outDir / l.uri).string(), l.png.data(), l.png.size());
      b.images.push_back({{"uri", percentEncode(l.uri)}, {"mimeType", "image/png"}});
      img = int(b.images.size() - 1);
    } else {
      img = b.image(l.png, "image/png");
    }
    lightmapTexture.push_back(b.texture(img, sampler(true)));
  }

  json materials = json::array();
  std::map<std::tuple<uint32_t, bool, uint32_t>, int> materialIndex;
  auto material = [&](uint32_t mi, bool hasUV0, uint32_t page) -> int {
    auto key = std::make_tuple(mi, hasUV0, page);
    auto it = materialIndex.find(key);
    if (it != materialIndex.end()) return it->second;
    const Material& m = scene.materials[mi];
    const glm::vec3 a = glm::clamp(m.albedo, 0.0f, 1.0f);  // glTF factors lie in [0,1]
    json pbr = {{"baseColorFactor", {a.x, a.y, a.z, std::clamp(m.opacity, 0.0f, 1.0f)}},
                {"metallicFactor", 0},
                {"roughnessFactor", 1}};
    json jm = {{"name", m.name}, {"pbrMetallicRoughness", pbr}};
    // Without a mode, viewers ignore the alpha: glass would show opaque.
    if (m.opacity < 1.0f) jm["alphaMode"] = "BLEND";
    // A texture needs TEXCOORD_0 on every primitive using the material: the variant for
    // primitives without material UVs has factors only.
    if (hasUV0) {
      int t = sceneTexture(m.albedoTexture);
      if (t >= 0) jm["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", t}, {"texCoord", 0}};
    }
    // Emission as the bake has it: the texture multiplies the colour, so a material whose emission
    // colour is zero emits nothing, texture or not (writing factor 1 for it made a surface the bake
    // left dark glow in viewers, and a light source when the file was read again).
    const float strength = std::max({m.emission.x, m.emission.y, m.emission.z});
    const int et = hasUV0 && strength > 0.0f ? sceneTexture(m.emissionTexture) : -1;
    if (strength > 0.0f) {
      const glm::vec3 f = strength > 1.0f ? m.emission / strength : m.emission;
      jm["emissiveFactor"] = {f.x, f.y, f.z};
      if (strength > 1.0f) {
        jm["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", strength}};
        use("KHR_materials_emissive_strength");
      }
      if (et >= 0) jm["emissiveTexture"] = {{"index", et}, {"texCoord", 0}};
    }
    if (!lightmapTexture.empty()) {
      // MOZ_lightmap shows the page's mix (every group at weight 1) when there is one, else its
      // first image; extras.radatlas.lightmaps lists every group's image of the page, for viewers
      // that mix groups (docs/LIGHTMAPS.md, "Light groups in scene.glb").
      int moz = -1;
      json groups = json::array();
      for (size_t i = 0; i < options.lightmaps.size(); ++i) {
        const ExportLightmap& l = options.lightmaps[i];
        if (l.page != page) continue;
        if (moz < 0 || (l.mix && !options.lightmaps[size_t(moz)].mix)) moz = int(i);
        if (!l.mix)
          groups.push_back({{"group", l.group}, {"index", lightmapTexture[i]}, {"texCoord", 1}, {"intensity", l.intensity}});
      }
      if (moz >= 0) {
        jm["extensions"]["MOZ_lightmap"] = {
            {"index", lightmapTexture[size_t(moz)]}, {"texCoord", 1}, {"intensity", options.lightmaps[size_t(moz)].intensity}};
        use("MOZ_lightmap");
      }
      if (!groups.empty()) jm["extras"]["radatlas"] = {{"lightmapPage", page}, {"lightmaps", groups}};
    }
    materials.push_back(jm);
    return materialIndex[key] = int(materials.size() - 1);
  };

  json meshes = json::array(), nodes = json::array(), sceneNodes = json::array();
  for (size_t oi = 0; oi < scene.objects.size(); ++oi) {
    const Object& o = scene.objects[oi];
    if (o.triangles.empty()) continue;
    // One primitive per (material, lightmap page), in gltfTriangleOrder's order.
    static const std::vector<uint32_t> kNoPages;
    const std::vector<uint32_t>& pages = lmPages ? (*lmPages)[oi] : kNoPages;
    const std::vector<uint32_t> order = gltfTriangleOrder(o, pages);
    json prims = json::array();
    const bool hasUV0 = !o.cornerUVs.empty(), hasN = !o.cornerNormals.empty();
    // glTF requires TEXCOORD_n to be continuous from 0: an object without material UVs would carry
    // TEXCOORD_1 alone (a glTF-Validator error), so it gets the lightmap UVs as TEXCOORD_0 too. Its
    // materials stay those of an object without UVs (no texture refers to them).
    const bool writeUV0 = hasUV0 || lm;
    for (size_t first = 0; first < order.size();) {
      const uint32_t mi = o.triangleMaterial[order[first]], page = pages.empty() ? 0 : pages[order[first]];
      size_t last = first + 1;
      while (last < order.size() && o.triangleMaterial[order[last]] == mi &&
             (pages.empty() ? 0 : pages[order[last]]) == page)
        ++last;
      const std::vector<uint32_t> tris(order.begin() + long(first), order.begin() + long(last));
      first = last;
      const size_t n = tris.size() * 3;
      std::vector<float> pos(3 * n), nrm(hasN ? 3 * n : 0), uv0(writeUV0 ? 2 * n : 0), uv1(lm ? 2 * n : 0);
      std::vector<uint32_t> idx(n);
      for (size_t i = 0; i < tris.size(); ++i) {
        const uint32_t t = tris[i];
        const glm::uvec3 T = o.triangles[t];
        for (int k = 0; k < 3; ++k) {
          const size_t c = 3 * i + k, src = 3 * size_t(t) + k;
          idx[c] = uint32_t(c);
          const glm::vec3 p = o.positions[T[k]];
          pos[3 * c] = p.x, pos[3 * c + 1] = p.y, pos[3 * c + 2] = p.z;
          if (hasN) {
            const glm::vec3 v = writtenNormal(o, t, k, true);
            nrm[3 * c] = v.x, nrm[3 * c + 1] = v.y, nrm[3 * c + 2] = v.z;
          }
          if (hasUV0) uv0[2 * c] = o.cornerUVs[src].x, uv0[2 * c + 1] = o.cornerUVs[src].y;
          if (lm) uv1[2 * c] = (*lm)[oi][src].x, uv1[2 * c + 1] = (*lm)[oi][src].y;
          if (!hasUV0 && lm) uv0[2 * c] = uv1[2 * c], uv0[2 * c + 1] = uv1[2 * c + 1];
        }
      }
      json attrs;
      attrs["POSITION"] = b.accessor(pos.data(), n, "VEC3", 3, 5126, 34962, true);
      if (hasN) attrs["NORMAL"] = b.accessor(nrm.data(), n, "VEC3", 3, 5126, 34962);
      if (writeUV0) attrs["TEXCOORD_0"] = b.accessor(uv0.data(), n, "VEC2", 2, 5126, 34962);
      if (lm) attrs["TEXCOORD_1"] = b.accessor(uv1.data(), n, "VEC2", 2, 5126, 34962);
      json prim = {{"attributes", attrs},
                   {"indices", b.accessor(idx.data(), n, "SCALAR", 1, 5125, 34963)},
                   {"material", material(mi, hasUV0, page)},
                   {"mode", 4}};
      // The page is the primitive's own fact: without lightmap images no material names it.
      if (lmPages) prim["extras"]["radatlas"] = {{"lightmapPage", page}};
      prims.push_back(prim);
    }
    const std::string name = o.name.empty() ? "object" + std::to_string(oi) : o.name;
    meshes.push_back({{"name", name}, {"primitives", prims}});
    json node = {{"name", name}, {"mesh", meshes.size() - 1}};
    // Positions stay relative to Scene::origin (floats keep their precision near the model);
    // the node puts them back in place.
    if (scene.origin != glm::dvec3(0.0)) node["translation"] = {scene.origin.x, scene.origin.y, scene.origin.z};
    nodes.push_back(node);
    sceneNodes.push_back(nodes.size() - 1);
  }

  json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", std::string("radatlas ") + version()}};
  doc["scene"] = 0;
  doc["scenes"] = json::array({{{"nodes", sceneNodes}}});
  if (!nodes.empty()) doc["nodes"] = nodes;
  if (!meshes.empty()) doc["meshes"] = meshes;
  if (!materials.empty()) doc["materials"] = materials;
  if (!b.accessors.empty()) doc["accessors"] = b.accessors;
  if (!b.views.empty()) doc["bufferViews"] = b.views;
  if (!b.images.empty()) doc["images"] = b.images;
  if (!b.textures.empty()) {
    doc["textures"] = b.textures;
    doc["samplers"] = b.samplers;
  }
  std::sort(extensionsUsed.begin(), extensionsUsed.end());
  if (!extensionsUsed.empty()) doc["extensionsUsed"] = extensionsUsed;
  while (b.bin.size() % 4) b.bin.push_back(0);

  if (glb) {
    if (!b.bin.empty()) doc["buffers"] = json::array({{{"byteLength", b.bin.size()}}});
    std::string js = doc.dump();
    while (js.size() % 4) js.push_back(' ');
    const uint64_t total = 12 + 8 + js.size() + (b.bin.empty() ? 0 : 8 + b.bin.size());
    if (total > 0xFFFFFFFFu) throw Error(path + ": scene too large for GLB (over 4 GiB)");
    std::vector<uint8_t> out;
    out.reserve(total);
    auto u32 = [&](uint32_t v) {
      for (int k = 0; k < 4; ++k) out.push_back(uint8_t(v >> (8 * k)));
    };
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    u32(2);
    u32(uint32_t(total));
    u32(uint32_t(js.size()));
    u32(0x4E4F534Au);
    out.insert(out.end(), js.begin(), js.end());
    if (!b.bin.empty()) {
      u32(uint32_t(b.bin.size()));
      u32(0x004E4942u);
      out.insert(out.end(), b.bin.begin(), b.bin.end());
    }
    writeFileAtomic(path, out.data(), out.size());
    return;
  }
  if (!b.bin.empty()) {
    json buf = {{"byteLength", b.bin.size()}};
    if (options.gltfEmbedBuffers) {
      buf["uri"] = "data:application/octet-stream;base64," + base64(b.bin.data(), b.bin.size());
    } else {
      const std::string binName = std::filesystem::path(path).stem().string() + ".bin";
      writeFileAtomic((outDir / binName).string(), b.bin.data(), b.bin.size());
      buf["uri"] = percentEncode(binName);
    }
    doc["buffers"] = json::array({buf});
  }
  std::string js = doc.dump(1);
  js += '\n';
  writeFileAtomic(path, js.data(), js.size());
}

}  // namespace radatlas
