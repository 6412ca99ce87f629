// radatlas io: glTF 2.0 (.gltf) and GLB through tinygltf (Debian's compiled library).
//
// The default scene is instanced (or, without one, every root node); each node that has a
// mesh gives one Object per instance, all its primitives together, in world space. Images are
// kept encoded (never decoded here). Every accessor is bounds-checked before it is read, since
// tinygltf does not check them all.
#include <algorithm>
#include <functional>
#include <map>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <sys/stat.h>

#include <optional>

#include "core/file.h"
#include "io/io_internal.h"

namespace radatlas::io {
namespace {

// Upper bound on triangles produced by instancing, so that a small file with deep shared
// node graphs cannot ask for terabytes.
constexpr size_t kMaxTriangles = size_t(1) << 26;

bool keepImageBytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void*) {
  if (size > 0) image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

// External files (buffers, images), read by the rules of core/file.h: a reference resolves
// inside the glTF file's folder (unless ImportOptions::allowOutsidePaths), only regular files
// are opened, and a buffer file must have the size its byteLength declares. tinygltf calls
// these with its base directory joined to the percent-decoded URI, and tries "./" + URI
// second; that second guess (the process's working directory) is never taken. A refusal is
// kept here and reported after tinygltf returns, since its own messages would name the
// file's real size.
struct ExternalFiles {
  const Input* in = nullptr;
  std::string dir;                                 // directoryOf(in->name): "" or ends in '/'
  std::map<std::string, uint64_t> bufferLength;    // decoded buffer URI -> declared byteLength
  std::string error;                               // first refusal
  std::vector<std::string> read;                   // files read, in order

  // The decoded URI tinygltf asks for, or nullopt for its working-directory guess.
  std::optional<std::string> reference(const std::string& joined) const {
    if (!dir.empty()) {
      if (joined.compare(0, dir.size(), dir) != 0) return std::nullopt;
      return joined.substr(dir.size());
    }
    if (joined.rfind("./", 0) == 0) return std::nullopt;
    return joined;
  }
  // The path to open, or "" after recording why not.
  std::string resolve(const std::string& joined) {
    const std::optional<std::string> ref = reference(joined);
    if (!ref) return "";
    try {
      const std::string path = resolveInside(in->name, *ref, "referenced file", in->options->allowOutsidePaths);
      struct stat st;
      if (::stat(path.c_str(), &st) != 0) return "";  // missing: tinygltf says "File not found"
      if (!S_ISREG(st.st_mode)) throw Error(in->name + ": referenced file '" + *ref + "' is not a regular file");
      auto len = bufferLength.find(*ref);
      if (len != bufferLength.end() && uint64_t(st.st_size) != len->second)
        throw Error(in->name + ": buffer file '" + *ref + "' does not have the " + std::to_string(len->second) +
                    " bytes its byteLength declares");
      return path;
    } catch (const Error& e) {
      if (error.empty()) error = e.what();
      return "";
    }
  }
};

bool externalExists(const std::string& joined, void* user) {
  return !static_cast<ExternalFiles*>(user)->resolve(joined).empty();
}
bool externalRead(std::vector<unsigned char>* out, std::string* err, const std::string& joined, void* user) {
  ExternalFiles& x = *static_cast<ExternalFiles*>(user);
  const std::string path = x.resolve(joined);
  if (path.empty()) {
    if (err) *err += "refused\n";
    return false;
  }
  try {
    const std::string bytes = readRegularFile(path);
    out->assign(bytes.begin(), bytes.end());
    x.read.push_back(path);
    return true;
  } catch (const Error& e) {
    if (x.error.empty()) x.error = e.what();
    if (err) *err += "refused\n";
    return false;
  }
}

// Decodes a URI the way tinygltf does before it asks for the file ('+' is a space).
std::string tinygltfDecode(const std::string& uri) {
  std::string plus = uri;
  for (char& c : plus)
    if (c == '+') c = ' ';
  return percentDecode(plus);
}

bool noFileExists(const std::string&, void*) { return false; }
std::string noExpand(const std::string& p, void*) { return p; }
bool noRead(std::vector<unsigned char>*, std::string* err, const std::string& p, void*) {
  if (err) *err += "external file '" + p + "' not read (external files disabled)\n";
  return false;
}
bool noWrite(std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; }

std::string oneLine(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ';';
  return s.size() > 300 ? s.substr(0, 300) + "..." : s;
}

class Reader {
 public:
  Reader(const Input& in, const tinygltf::Model& m) : in_(in), m_(m) {}

  // Reads accessor `a` as `comps` floats per element (normalised integers mapped to [0,1] or
  // [-1,1] as the spec says).
  std::vector<float> floats(int a, int comps, const char* what) {
    const tinygltf::Accessor& acc = accessor(a, what);
    if (tinygltf::GetNumComponentsInType(acc.type) != comps)
      fail(in_, std::string(what) + " accessor " + std::to_string(a) + " has the wrong type");
    const std::vector<const uint8_t*> el = elements(acc, a, what);  // before allocating: count is checked
    const size_t csize = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType)));
    std::vector<float> out(acc.count * size_t(comps));
    for (size_t i = 0; i < acc.count; ++i) {
      const uint8_t* e = el[i];
      for (int c = 0; c < comps; ++c) {
        const uint8_t* p = e + c * csize;
        float v = 0.0f;
        switch (acc.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&v, p, 4); break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = acc.normalized ? p[0] / 255.0f : p[0]; break;
          case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t x = int8_t(p[0]); v = acc.normalized ? std::max(x / 127.0f, -1.0f) : x; break; }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t x; std::memcpy(&x, p, 2); v = acc.normalized ? x / 65535.0f : x; break; }
          case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t x; std::memcpy(&x, p, 2); v = acc.normalized ? std::max(x / 32767.0f, -1.0f) : x; break; }
          default: fail(in_, std::string(what) + " accessor " + std::to_string(a) + " has an unsupported component type");
        }
        if (!std::isfinite(v)) fail(in_, std::string(what) + " accessor " + std::to_string(a) + " holds a non-finite value");
        out[i * comps + c] = v;
      }
    }
    return out;
  }

  std::vector<uint32_t> indices(int a) {
    const tinygltf::Accessor& acc = accessor(a, "indices");
    if (acc.type != TINYGLTF_TYPE_SCALAR) fail(in_, "indices accessor " + std::to_string(a) + " is not scalar");
    const std::vector<const uint8_t*> el = elements(acc, a, "indices");
    std::vector<uint32_t> out(acc.count);
    for (size_t i = 0; i < acc.count; ++i) {
      const uint8_t* p = el[i];
      switch (acc.componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: out[i] = p[0]; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t x; std::memcpy(&x, p, 2); out[i] = x; break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t x; std::memcpy(&x, p, 4); out[i] = x; break; }
        // Signed indices are not valid glTF but some writers produce them.
        case TINYGLTF_COMPONENT_TYPE_BYTE: out[i] = uint32_t(int32_t(int8_t(p[0]))); break;
        case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t x; std::memcpy(&x, p, 2); out[i] = uint32_t(int32_t(x)); break; }
        case TINYGLTF_COMPONENT_TYPE_INT: { int32_t x; std::memcpy(&x, p, 4); out[i] = uint32_t(x); break; }
        default: fail(in_, "indices accessor " + std::to_string(a) + " has a non-integer component type");
      }
    }
    return out;
  }

  size_t count(int a, const char* what) { return accessor(a, what).count; }

 private:
  // An accessor without a bufferView holds zeros (sparse values may replace some): more elements
  // than this is a broken count rather than a model (a 16-byte element table entry each).
  static constexpr size_t kMaxZeroElements = size_t(1) << 24;

  const tinygltf::Accessor& accessor(int a, const char* what) {
    if (a < 0 || size_t(a) >= m_.accessors.size())
      fail(in_, std::string(what) + " refers to missing accessor " + std::to_string(a));
    return m_.accessors[a];
  }

  // The bytes of each element of accessor `a`: its bufferView's, or zeros when it has none, with
  // the sparse values written over the elements the sparse indices name (glTF 2.0, "Sparse
  // Accessors").
  std::vector<const uint8_t*> elements(const tinygltf::Accessor& acc, int a, const char* what) {
    const std::string where = std::string(what) + " accessor " + std::to_string(a);
    const int cs = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
    const int nc = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
    if (cs <= 0 || nc <= 0) fail(in_, where + " has an invalid type");
    const size_t elem = size_t(cs) * size_t(nc);
    std::vector<const uint8_t*> el;
    if (acc.bufferView >= 0) {
      const uint8_t* base;
      size_t stride;
      view(acc.bufferView, acc.byteOffset, acc.count, elem, true, where, base, stride);
      el.resize(acc.count);
      for (size_t i = 0; i < acc.count; ++i) el[i] = base + i * stride;
    } else {
      if (acc.count > kMaxZeroElements)
        fail(in_, where + " has no bufferView and " + std::to_string(acc.count) + " elements (at most " +
                      std::to_string(kMaxZeroElements) + ")");
      zeros_.assign(std::max(zeros_.size(), elem), 0);
      el.assign(acc.count, zeros_.data());
    }
    if (!acc.sparse.isSparse) return el;
    const auto& sp = acc.sparse;
    const std::string sw = where + " sparse";
    if (sp.count < 1 || size_t(sp.count) > acc.count)
      fail(in_, sw + " count " + std::to_string(sp.count) + " is not in 1.." + std::to_string(acc.count));
    const size_t n = size_t(sp.count);
    const int ict = sp.indices.componentType;
    const int ics = ict == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                    : ict == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                    : ict == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                   : 0;
    if (!ics) fail(in_, sw + " indices have a component type other than unsigned byte, short or int");
    const uint8_t *ib, *vb;
    size_t istride, vstride;
    view(sp.indices.bufferView, size_t(sp.indices.byteOffset), n, size_t(ics), false, sw + " indices", ib, istride);
    view(sp.values.bufferView, size_t(sp.values.byteOffset), n, elem, false, sw + " values", vb, vstride);
    for (size_t k = 0; k < n; ++k) {
      uint32_t idx = 0;
      std::memcpy(&idx, ib + k * istride, size_t(ics));  // little-endian, as glTF is
      if (idx >= acc.count) fail(in_, sw + " index " + std::to_string(idx) + " out of range (" + std::to_string(acc.count) + " elements)");
      el[idx] = vb + k * vstride;
    }
    return el;
  }

  // Checks that `count` elements of `elem` bytes at byteOffset of bufferView `bvIndex` lie inside
  // it and its buffer; base and stride locate them. Sparse indices and values are tightly packed
  // (strided = false): their bufferViews have no byteStride.
  void view(int bvIndex, size_t byteOffset, size_t count, size_t elem, bool strided, const std::string& where,
            const uint8_t*& base, size_t& stride) {
    if (count == 0) {
      base = nullptr;
      stride = elem;
      return;
    }
    if (bvIndex < 0 || size_t(bvIndex) >= m_.bufferViews.size()) fail(in_, where + " has no valid bufferView");
    const tinygltf::BufferView& bv = m_.bufferViews[bvIndex];
    if (bv.buffer < 0 || size_t(bv.buffer) >= m_.buffers.size()) fail(in_, where + ": bufferView has no valid buffer");
    const tinygltf::Buffer& buf = m_.buffers[bv.buffer];
    stride = strided && bv.byteStride ? bv.byteStride : elem;
    if (stride < elem) fail(in_, where + ": byteStride smaller than the element");
    const uint64_t viewEnd = uint64_t(bv.byteOffset) + bv.byteLength;
    if (viewEnd > buf.data.size())
      fail(in_, where + ": bufferView runs past its buffer (" + std::to_string(viewEnd) + " > " +
                    std::to_string(buf.data.size()) + " bytes)");
    const uint64_t need = uint64_t(byteOffset) + uint64_t(stride) * (count - 1) + elem;
    if (need > bv.byteLength || count > buf.data.size())
      fail(in_, where + " runs past its bufferView (" + std::to_string(count) + " elements)");
    base = buf.data.data() + bv.byteOffset + byteOffset;
  }

  const Input& in_;
  const tinygltf::Model& m_;
  std::vector<uint8_t> zeros_;  // one element of zeros, shared by the elements of a zero-filled accessor
};

glm::dmat4 localMatrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) return glm::make_mat4(n.matrix.data());  // column-major, like glm
  glm::dmat4 m(1.0);
  if (n.translation.size() == 3) m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4) {
    glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // glTF: x y z w
    double len = glm::length(q);
    if (len > 0.0) m = m * glm::mat4_cast(q / len);
  }
  if (n.scale.size() == 3) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
  return m;
}

// tinygltf hands image bufferViews to the image callback without checking that the view lies
// inside its buffer (a read past the end on a hostile file), so those are checked here first,
// against the buffers' declared byteLength (tinygltf checks the loaded data matches that).
// Also collects the declared byteLength of every external buffer, which the file-reading
// callbacks check before reading.
void checkImageViews(const Input& in, const nlohmann::json& doc, ExternalFiles& external) {
  using nlohmann::json;
  auto num = [](const json& o, const char* key, uint64_t dflt) -> int64_t {
    auto it = o.find(key);
    if (it == o.end()) return int64_t(dflt);
    if (!it->is_number_integer() && !it->is_number_unsigned()) return -1;
    return it->get<int64_t>();
  };
  if (auto bufs = doc.find("buffers"); bufs != doc.end() && bufs->is_array())
    for (const json& b : *bufs) {
      if (!b.is_object()) continue;
      auto uri = b.find("uri");
      if (uri == b.end() || !uri->is_string()) continue;
      const std::string u = uri->get<std::string>();
      const int64_t len = num(b, "byteLength", UINT64_MAX);
      if (u.rfind("data:", 0) != 0 && len >= 0) external.bufferLength[tinygltfDecode(u)] = uint64_t(len);
    }
  auto images = doc.find("images");
  if (images == doc.end() || !images->is_array()) return;
  const json empty = json::array();
  auto bvIt = doc.find("bufferViews");
  auto bufIt = doc.find("buffers");
  const json& views = bvIt != doc.end() && bvIt->is_array() ? *bvIt : empty;
  const json& buffers = bufIt != doc.end() && bufIt->is_array() ? *bufIt : empty;
  for (size_t i = 0; i < images->size(); ++i) {
    const json& im = (*images)[i];
    if (!im.is_object() || !im.contains("bufferView")) continue;
    const int64_t v = num(im, "bufferView", 0);
    if (v < 0 || size_t(v) >= views.size() || !views[size_t(v)].is_object())
      fail(in, "image " + std::to_string(i) + " refers to missing bufferView " + std::to_string(v));
    const json& view = views[size_t(v)];
    const int64_t b = num(view, "buffer", UINT64_MAX), off = num(view, "byteOffset", 0), len = num(view, "byteLength", UINT64_MAX);
    if (b < 0 || size_t(b) >= buffers.size() || !buffers[size_t(b)].is_object() || off < 0 || len < 0)
      fail(in, "image " + std::to_string(i) + ": bufferView " + std::to_string(v) + " is invalid");
    const int64_t blen = num(buffers[size_t(b)], "byteLength", UINT64_MAX);
    if (blen < 0 || uint64_t(off) + uint64_t(len) > uint64_t(blen))
      fail(in, "image " + std::to_string(i) + ": bufferView " + std::to_string(v) + " runs past its buffer");
  }
}

// Extensions this importer implements, the only ones a file may list in extensionsRequired (the
// spec forbids loading an asset whose required extensions the loader lacks: the file would be
// read wrongly, e.g. Draco-compressed meshes as empty ones). KHR_mesh_quantization only allows
// the integer attribute types Reader::floats decodes.
constexpr const char* kSupportedExtensions[] = {"KHR_lights_punctual", "KHR_materials_emissive_strength",
                                                "KHR_mesh_quantization", "KHR_texture_transform",
                                                "EXT_mesh_gpu_instancing", "KHR_materials_transmission"};

void checkRequiredExtensions(const Input& in, const nlohmann::json& doc) {
  auto req = doc.find("extensionsRequired");
  if (req == doc.end() || !req->is_array()) return;
  for (const nlohmann::json& e : *req) {
    if (!e.is_string()) continue;
    const std::string name = e.get<std::string>();
    if (std::find(std::begin(kSupportedExtensions), std::end(kSupportedExtensions), name) != std::end(kSupportedExtensions))
      continue;
    std::string list;
    for (const char* s : kSupportedExtensions) list += (list.empty() ? "" : ", ") + std::string(s);
    fail(in, "requires glTF extension " + quoteToken(name) + ", which is not supported (supported: " + list + ")");
  }
}

// glTF 1.0 is another format (shaders, techniques, named objects) that tinygltf misreads as 2.0.
void checkVersion(const Input& in, const nlohmann::json& doc) {
  auto asset = doc.find("asset");
  if (asset == doc.end() || !asset->is_object()) return;  // tinygltf reports a missing asset
  auto v = asset->find("version");
  if (v == asset->end() || !v->is_string()) return;
  const std::string version = v->get<std::string>();
  if (version.substr(0, version.find('.')) != "2")
    fail(in, "glTF version " + quoteToken(version) + " is not supported (only 2.x)");
}

// The checks tinygltf does not make, on the JSON before it reads anything.
void checkJson(const Input& in, std::string_view jsonText, ExternalFiles& external) {
  const nlohmann::json doc = nlohmann::json::parse(jsonText.begin(), jsonText.end(), nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return;  // tinygltf reports the parse error
  checkVersion(in, doc);
  checkRequiredExtensions(in, doc);
  checkImageViews(in, doc, external);
}

// A JSON glTF named .glb is a common mix-up: said so, rather than a GLB version read from its text.
void checkGlbMagic(const Input& in) {
  const std::string_view b = in.bytes;
  if (b.substr(0, 4) == "glTF") return;
  const size_t first = b.find_first_not_of(" \t\r\n");
  if (first != std::string_view::npos && b[first] == '{')
    fail(in, "not a GLB file (no 'glTF' magic); it starts with '{', so it may be a JSON glTF (name it .gltf)");
  fail(in, "not a GLB file (no 'glTF' magic)");
}

// The GLB container (glTF 2.0 spec, "Binary glTF Layout"): version 2, a total length that is
// the file's, a JSON chunk first, and a BIN chunk (when there is one) inside the file.
// tinygltf does not check all of these.
void checkGlbChunks(const Input& in) {
  const std::string_view b = in.bytes;
  if (b.size() < 20) fail(in, "too short for a GLB file");
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  if (u32(4) != 2) fail(in, "GLB version " + std::to_string(u32(4)) + " is not supported (only glTF 2.0)");
  if (u32(8) > b.size())
    fail(in, "GLB header declares " + std::to_string(u32(8)) + " bytes, the file has " + std::to_string(b.size()) +
                 " (truncated)");
  const uint64_t jsonLen = u32(12);
  if (u32(16) != 0x4E4F534Au) fail(in, "GLB: the first chunk is not JSON");
  if (jsonLen + 20 > b.size()) fail(in, "GLB JSON chunk runs past the end of the file");
  const uint64_t next = 20 + jsonLen;
  if (next == b.size()) return;
  if (next + 8 > b.size()) fail(in, "GLB: truncated chunk header after the JSON chunk");
  const uint64_t binLen = u32(size_t(next));
  if (next + 8 + binLen > b.size())
    fail(in, "GLB BIN chunk declares " + std::to_string(binLen) + " bytes, past the end of the file");
}

// EXT_mesh_gpu_instancing: one matrix per instance, T * R * S from its TRANSLATION, ROTATION (a
// unit quaternion x y z w, floats or normalised integers) and SCALE accessors, each optional, all
// of one count. Without the extension: the identity, once.
std::vector<glm::dmat4> instanceMatrices(const Input& in, Reader& rd, const tinygltf::Node& node, int ni) {
  auto it = node.extensions.find("EXT_mesh_gpu_instancing");
  if (it == node.extensions.end() || !it->second.IsObject() || !it->second.Has("attributes"))
    return {glm::dmat4(1.0)};
  const tinygltf::Value& attrs = it->second.Get("attributes");
  const std::string where = "node " + std::to_string(ni) + " EXT_mesh_gpu_instancing";
  if (!attrs.IsObject()) fail(in, where + ": 'attributes' is not an object");
  std::vector<float> t, r, sc;
  size_t count = 0;
  bool any = false;
  auto read = [&](const char* key, int comps, std::vector<float>& out) {
    if (!attrs.Has(key)) return;
    const tinygltf::Value& a = attrs.Get(key);
    if (!a.IsInt()) fail(in, where + ": '" + key + "' is not an accessor index");
    out = rd.floats(a.GetNumberAsInt(), comps, key);
    const size_t n = out.size() / size_t(comps);
    if (any && n != count) fail(in, where + ": its attributes have different counts");
    count = n;
    any = true;
  };
  read("TRANSLATION", 3, t);
  read("ROTATION", 4, r);
  read("SCALE", 3, sc);
  if (!any) return {glm::dmat4(1.0)};
  std::vector<glm::dmat4> m(count, glm::dmat4(1.0));
  for (size_t i = 0; i < count; ++i) {
    if (!t.empty()) m[i] = glm::translate(m[i], glm::dvec3(t[3 * i], t[3 * i + 1], t[3 * i + 2]));
    if (!r.empty()) {
      const glm::dquat q(r[4 * i + 3], r[4 * i], r[4 * i + 1], r[4 * i + 2]);  // glTF: x y z w
      const double len = glm::length(q);
      if (len > 0.0) m[i] = m[i] * glm::mat4_cast(q / len);
    }
    if (!sc.empty()) m[i] = glm::scale(m[i], glm::dvec3(sc[3 * i], sc[3 * i + 1], sc[3 * i + 2]));
  }
  return m;
}

// The texture coordinates a material's texture reads: its texCoord set, then KHR_texture_transform
// (scale, then rotation, then offset). The rotation is the one three.js and CesiumJS apply and the
// Khronos TextureTransformTest model checks: u' = cos r x + sin r y, v' = cos r y - sin r x.
struct UvMapping {
  int set = 0;
  bool transformed = false;
  double sx = 1, sy = 1, c = 1, s = 0, ox = 0, oy = 0;
  glm::vec2 apply(float u, float v) const {
    if (!transformed) return {u, v};
    const double x = sx * u, y = sy * v;
    return {float(c * x + s * y + ox), float(c * y - s * x + oy)};
  }
  bool operator==(const UvMapping& o) const {
    return set == o.set && transformed == o.transformed && sx == o.sx && sy == o.sy && c == o.c && s == o.s &&
           ox == o.ox && oy == o.oy;
  }
};

// A malformed KHR_texture_transform property is said (`warn`) and left at its default.
UvMapping uvMappingOf(int texCoord, const tinygltf::ExtensionMap& ext, const std::string& what,
                      std::vector<std::string>& warnings) {
  UvMapping m;
  m.set = std::max(0, texCoord);
  auto it = ext.find("KHR_texture_transform");
  if (it == ext.end() || !it->second.IsObject()) return m;
  const tinygltf::Value& t = it->second;
  auto pair = [&](const char* key, double& a, double& b) {
    if (!t.Has(key)) return;
    const tinygltf::Value& v = t.Get(key);
    if (v.IsArray() && v.ArrayLen() == 2 && v.Get(0).IsNumber() && v.Get(1).IsNumber() &&
        std::isfinite(v.Get(0).GetNumberAsDouble()) && std::isfinite(v.Get(1).GetNumberAsDouble())) {
      a = v.Get(0).GetNumberAsDouble();
      b = v.Get(1).GetNumberAsDouble();
      m.transformed = true;
    } else {
      warnings.push_back(what + ": KHR_texture_transform '" + key + "' is not two numbers; ignored");
    }
  };
  pair("scale", m.sx, m.sy);
  pair("offset", m.ox, m.oy);
  if (t.Has("rotation")) {
    const tinygltf::Value& r = t.Get("rotation");
    if (r.IsNumber() && std::isfinite(r.GetNumberAsDouble())) {
      m.c = std::cos(r.GetNumberAsDouble());
      m.s = std::sin(r.GetNumberAsDouble());
      m.transformed = true;
    } else {
      warnings.push_back(what + ": KHR_texture_transform 'rotation' is not a number; ignored");
    }
  }
  if (t.Has("texCoord")) {
    const tinygltf::Value& tc = t.Get("texCoord");
    if (tc.IsInt() && tc.GetNumberAsInt() >= 0) m.set = tc.GetNumberAsInt();
    else warnings.push_back(what + ": KHR_texture_transform 'texCoord' is not a set index; ignored");
  }
  return m;
}

}  // namespace

Scene importGltf(const Input& in, bool binary) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keepImageBytes, nullptr);
  ExternalFiles external;
  external.in = &in;
  // "./" rather than "": tinygltf's working-directory guess is then the same path, not another.
  external.dir = directoryOf(in.name).empty() ? "./" : directoryOf(in.name);
  if (!in.options->readExternalFiles) loader.SetFsCallbacks({noFileExists, noExpand, noRead, noWrite, nullptr});
  else loader.SetFsCallbacks({externalExists, noExpand, externalRead, noWrite, &external});
  tinygltf::Model model;
  std::string err, warn;
  const std::string& dir = external.dir;
  if (in.bytes.size() > 0xFFFFFFFFu) fail(in, "file larger than 4 GiB");
  bool ok;
  if (binary) {
    checkGlbMagic(in);
    checkGlbChunks(in);
    uint32_t jsonLen;
    std::memcpy(&jsonLen, in.bytes.data() + 12, 4);
    checkJson(in, in.bytes.substr(20, jsonLen), external);
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(in.bytes.data()),
                                     unsigned(in.bytes.size()), dir);
  } else {
    std::string_view text = checkText(in);
    checkJson(in, text, external);
    ok = loader.LoadASCIIFromString(&model, &err, &warn, text.data(), unsigned(text.size()), dir);
  }
  if (!external.error.empty()) throw Error(external.error);
  if (!ok) fail(in, "invalid glTF: " + oneLine(err.empty() ? std::string("unknown error") : err));
  Scene scene;
  scene.inputFiles = external.read;
  // tinygltf's warnings, but for the images it could not load: those are said below, once each
  // and in our words ("image 0 ('nope.png') could not be read").
  {
    std::string kept;
    size_t from = 0;
    while (from < warn.size()) {
      size_t nl = warn.find('\n', from);
      if (nl == std::string::npos) nl = warn.size();
      const std::string line = warn.substr(from, nl - from);
      if (!line.empty() && line.find("Failed to load external 'uri' for image") == std::string::npos &&
          line.rfind("File not found", 0) != 0)
        kept += (kept.empty() ? "" : "\n") + line;
      from = nl + 1;
    }
    if (!kept.empty()) scene.warnings.push_back(in.name + ": " + oneLine(kept));
  }
  scene.unit = "m";

  // Images -> textures (1:1), kept encoded.
  std::vector<int> textureOfImage(model.images.size(), -1);
  for (size_t i = 0; i < model.images.size(); ++i) {
    const tinygltf::Image& im = model.images[i];
    Texture t;
    bool external = !im.uri.empty() && im.uri.rfind("data:", 0) != 0;
    if (external) t.uri = directoryOf(in.name) + tinygltfDecode(im.uri);
    if (in.options->loadTextures) t.encoded = im.image;
    t.mimeType = im.mimeType.empty() ? sniffImageMime(im.image.data(), im.image.size()) : im.mimeType;
    if (external && im.image.empty())
      scene.warnings.push_back(in.name + ": image " + std::to_string(i) + " ('" + im.uri + "') could not be read");
    // With loadTextures off an embedded image keeps its entry (mimeType, no bytes), so that
    // materials still say they are textured.
    textureOfImage[i] = int(scene.textures.size());
    scene.textures.push_back(std::move(t));
  }
  // A reference to a texture or image the file does not have is said and then ignored (the
  // material keeps its factors), as a missing image file is.
  auto textureRef = [&](int texIndex, const std::string& what) {
    if (texIndex < 0) return -1;
    if (size_t(texIndex) >= model.textures.size()) {
      scene.warnings.push_back(in.name + ": " + what + " refers to texture " + std::to_string(texIndex) + " of " +
                               std::to_string(model.textures.size()) + "; ignored");
      return -1;
    }
    int src = model.textures[texIndex].source;
    if (src < 0 || size_t(src) >= model.images.size()) {
      scene.warnings.push_back(in.name + ": texture " + std::to_string(texIndex) + " refers to image " + std::to_string(src) +
                               " of " + std::to_string(model.images.size()) + "; ignored");
      return -1;
    }
    return textureOfImage[src];
  };

  // Materials (1:1). Scene corner UVs are the ones the base colour texture reads (or, without
  // one, the emissive texture): its texCoord set and KHR_texture_transform applied at import, so
  // that the preview and the exported glTF (TEXCOORD_0, no transform) show the texture as placed.
  std::vector<UvMapping> uvMapping;
  for (const tinygltf::Material& gm : model.materials) {
    Material m;
    m.name = gm.name;
    const auto& pbr = gm.pbrMetallicRoughness;
    double alpha = 1.0;
    if (pbr.baseColorFactor.size() == 4) {
      m.albedo = glm::vec3(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2]);
      alpha = pbr.baseColorFactor[3];
    }
    // Opacity as the alpha mode reads the factor (OPAQUE ignores it), less the transmitted share.
    if (gm.alphaMode == "BLEND") m.opacity = float(alpha);
    else if (gm.alphaMode == "MASK") m.opacity = alpha >= gm.alphaCutoff ? 1.0f : 0.0f;
    else m.opacity = 1.0f;
    auto tx = gm.extensions.find("KHR_materials_transmission");
    if (tx != gm.extensions.end() && tx->second.Has("transmissionFactor") && tx->second.Get("transmissionFactor").IsNumber())
      m.opacity *= float(1.0 - std::clamp(tx->second.Get("transmissionFactor").GetNumberAsDouble(), 0.0, 1.0));
    m.albedoTexture = textureRef(pbr.baseColorTexture.index, "material '" + gm.name + "' baseColorTexture");
    if (gm.emissiveFactor.size() == 3)
      m.emission = glm::vec3(gm.emissiveFactor[0], gm.emissiveFactor[1], gm.emissiveFactor[2]);
    auto es = gm.extensions.find("KHR_materials_emissive_strength");
    if (es != gm.extensions.end() && es->second.Has("emissiveStrength") && es->second.Get("emissiveStrength").IsNumber())
      m.emission *= float(es->second.Get("emissiveStrength").GetNumberAsDouble());
    m.emissionTexture = textureRef(gm.emissiveTexture.index, "material '" + gm.name + "' emissiveTexture");
    const std::string mw = in.name + ": material '" + gm.name + "'";
    const UvMapping base = uvMappingOf(pbr.baseColorTexture.texCoord, pbr.baseColorTexture.extensions,
                                       mw + " baseColorTexture", scene.warnings);
    const UvMapping emit = uvMappingOf(gm.emissiveTexture.texCoord, gm.emissiveTexture.extensions,
                                       mw + " emissiveTexture", scene.warnings);
    uvMapping.push_back(m.albedoTexture >= 0 ? base : emit);
    if (m.albedoTexture >= 0 && m.emissionTexture >= 0 && !(base == emit))
      scene.warnings.push_back(mw + ": the emissive texture reads other texture coordinates (texCoord or "
                               "KHR_texture_transform) than the base colour texture; both read the base colour's");
    if (!std::isfinite(m.albedo.x + m.albedo.y + m.albedo.z + m.emission.x + m.emission.y + m.emission.z + m.opacity))
      fail(in, "material '" + gm.name + "' has a non-finite factor");
    scene.materials.push_back(m);
  }

  // Roots: the default scene, or every node that is nobody's child.
  std::vector<int> roots;
  if (model.defaultScene >= 0 && size_t(model.defaultScene) < model.scenes.size()) {
    roots = model.scenes[model.defaultScene].nodes;
  } else {
    std::vector<bool> isChild(model.nodes.size(), false);
    for (const tinygltf::Node& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && size_t(c) < isChild.size()) isChild[c] = true;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!isChild[i]) roots.push_back(int(i));
  }

  Reader rd(in, model);
  size_t skippedPrims = 0, skippedPoints = 0, skippedLines = 0, total = 0;
  bool warnedMaterial = false, warnedUV = false, warnedUvSet = false;
  std::vector<bool> onPath(model.nodes.size(), false);
  const tinygltf::Value* lightsExt = nullptr;
  auto lx = model.extensions.find("KHR_lights_punctual");
  if (lx != model.extensions.end() && lx->second.Has("lights")) lightsExt = &lx->second.Get("lights");

  // Positions less Scene::origin, fixed by the first vertex met; lights and the camera may come
  // first, so their world positions wait for it.
  OriginShift shift;
  std::vector<glm::dvec3> lightWorld;
  glm::dvec3 camWorld[2];
  std::function<void(int, const glm::dmat4&, int)> visit = [&](int ni, const glm::dmat4& parent, int depth) {
    if (ni < 0 || size_t(ni) >= model.nodes.size()) fail(in, "scene refers to missing node " + std::to_string(ni));
    if (onPath[ni]) fail(in, "node " + std::to_string(ni) + " is its own ancestor (cycle in the node graph)");
    if (depth > 256) fail(in, "node hierarchy deeper than 256");
    onPath[ni] = true;
    const tinygltf::Node& node = model.nodes[ni];
    const glm::dmat4 world = parent * localMatrix(node);
    for (int k = 0; k < 16; ++k)
      if (!std::isfinite(glm::value_ptr(world)[k])) fail(in, "node " + std::to_string(ni) + " has a non-finite transform");

    if (node.mesh >= 0) {
      // EXT_mesh_gpu_instancing: the mesh once per instance, at the node's transform times the
      // instance's (translation, rotation, scale); without it, once.
      const std::vector<glm::dmat4> instances = instanceMatrices(in, rd, node, ni);
      for (size_t inst = 0; inst < instances.size(); ++inst) {
        const glm::dmat4 meshWorld = world * instances[inst];
        for (int k = 0; k < 16; ++k)
          if (!std::isfinite(glm::value_ptr(meshWorld)[k]))
            fail(in, "node " + std::to_string(ni) + " instance " + std::to_string(inst) + " has a non-finite transform");
        if (size_t(node.mesh) >= model.meshes.size()) fail(in, "node " + std::to_string(ni) + " refers to missing mesh");
        const tinygltf::Mesh& mesh = model.meshes[node.mesh];
        Object o;
        o.name = !node.name.empty() ? node.name : !mesh.name.empty() ? mesh.name : "mesh" + std::to_string(node.mesh);
        if (instances.size() > 1) o.name += "#" + std::to_string(inst);
        const glm::dmat3 nmat = glm::transpose(glm::inverse(glm::dmat3(meshWorld)));
        const bool flip = glm::determinant(glm::dmat3(meshWorld)) < 0.0;
        size_t withUV = 0, withoutUV = 0;
        bool allLightmapUV = true;
        std::vector<size_t> triStart;  // per primitive, for filling flat normals
        std::vector<bool> primHasNormals;
        for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
          const tinygltf::Primitive& prim = mesh.primitives[pi];
          if (prim.mode >= 0 && prim.mode <= 3) {
            (prim.mode == 0 ? skippedPoints : skippedLines)++;
            continue;
          }
          if (prim.mode != 4 && prim.mode != 5 && prim.mode != 6 && prim.mode != -1) {
            ++skippedPrims;
            continue;
          }
          auto pa = prim.attributes.find("POSITION");
          if (pa == prim.attributes.end()) {
            ++skippedPrims;
            continue;
          }
          // A Draco primitive whose accessors have no uncompressed data (a file that lists the
          // extension as used only, against the spec) would read as zeros: refused instead.
          if (prim.extensions.count("KHR_draco_mesh_compression") && pa->second >= 0 &&
              size_t(pa->second) < model.accessors.size() && model.accessors[size_t(pa->second)].bufferView < 0)
            fail(in, "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(pi) +
                         " is Draco-compressed (KHR_draco_mesh_compression) without uncompressed data, which is not "
                         "supported; decompress the file first (e.g. gltf-transform copy)");
          std::vector<float> p = rd.floats(pa->second, 3, "POSITION");
          const size_t nv = p.size() / 3;
          std::vector<uint32_t> idx;
          if (prim.indices >= 0) {
            idx = rd.indices(prim.indices);
          } else {
            idx.resize(nv);
            for (size_t i = 0; i < nv; ++i) idx[i] = uint32_t(i);
          }
          for (uint32_t i : idx)
            if (i >= nv)
              fail(in, "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(pi) + ": index " +
                           std::to_string(i) + " out of range (" + std::to_string(nv) + " vertices)");
          std::vector<glm::uvec3> tris;
          const int mode = prim.mode < 0 ? 4 : prim.mode;
          if (mode == 4) {
            for (size_t i = 0; i + 2 < idx.size(); i += 3) tris.emplace_back(idx[i], idx[i + 1], idx[i + 2]);
          } else if (mode == 5) {
            for (size_t i = 0; i + 2 < idx.size(); ++i)
              tris.push_back(i % 2 == 0 ? glm::uvec3(idx[i], idx[i + 1], idx[i + 2]) : glm::uvec3(idx[i + 1], idx[i], idx[i + 2]));
          } else {
            for (size_t i = 1; i + 1 < idx.size(); ++i) tris.emplace_back(idx[0], idx[i], idx[i + 1]);
          }
          total += tris.size();
          if (total > kMaxTriangles) fail(in, "scene instantiates more than " + std::to_string(kMaxTriangles) + " triangles");
          std::vector<float> n, uv, uv1;
          auto na = prim.attributes.find("NORMAL");
          if (na != prim.attributes.end()) {
            n = rd.floats(na->second, 3, "NORMAL");
            if (n.size() != p.size()) fail(in, "NORMAL and POSITION counts differ");
          }
          const UvMapping texMap = prim.material >= 0 && size_t(prim.material) < uvMapping.size()
                                       ? uvMapping[size_t(prim.material)] : UvMapping{};
          const std::string uvName = "TEXCOORD_" + std::to_string(texMap.set);
          auto ta = prim.attributes.find(uvName);
          if (ta != prim.attributes.end()) {
            uv = rd.floats(ta->second, 2, uvName.c_str());
            if (uv.size() / 2 != nv) fail(in, uvName + " and POSITION counts differ");
            for (size_t i = 0; i + 1 < uv.size(); i += 2) {
              const glm::vec2 q = texMap.apply(uv[i], uv[i + 1]);
              if (!std::isfinite(q.x) || !std::isfinite(q.y))
                fail(in, uvName + " accessor " + std::to_string(ta->second) + ": a texture coordinate is out of the float range after KHR_texture_transform");
              uv[i] = q.x, uv[i + 1] = q.y;
            }
          } else if (texMap.set != 0 && !warnedUvSet) {
            scene.warnings.push_back(in.name + ": a primitive's material reads " + uvName + ", which it lacks (set to 0,0)");
            warnedUvSet = true;
          }
          auto t1 = prim.attributes.find("TEXCOORD_1");
          if (t1 != prim.attributes.end()) {
            uv1 = rd.floats(t1->second, 2, "TEXCOORD_1");
            if (uv1.size() / 2 != nv) fail(in, "TEXCOORD_1 and POSITION counts differ");
          }
          uint32_t mat = UINT32_MAX;
          if (prim.material >= 0 && size_t(prim.material) < scene.materials.size()) {
            mat = uint32_t(prim.material);
          } else if (prim.material >= 0 && !warnedMaterial) {
            scene.warnings.push_back(in.name + ": primitive refers to missing material " + std::to_string(prim.material) +
                                     "; using the default material");
            warnedMaterial = true;
          }
          const uint32_t base = uint32_t(o.positions.size());
          for (size_t i = 0; i < nv; ++i) {
            const glm::dvec4 w = meshWorld * glm::dvec4(p[3 * i], p[3 * i + 1], p[3 * i + 2], 1.0);
            if (!coordinateInRange(w.x) || !coordinateInRange(w.y) || !coordinateInRange(w.z))
              fail(in, "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(pi) + " vertex " +
                           std::to_string(i) + " (node " + std::to_string(ni) + "): " + coordinateRangeMessage());
            o.positions.push_back(shift.local(glm::dvec3(w)));
          }
          triStart.push_back(o.triangles.size());
          primHasNormals.push_back(!n.empty());
          for (glm::uvec3 t : tris) {
            if (flip) std::swap(t.y, t.z);
            o.triangleFace.push_back(uint32_t(o.triangles.size()));
            o.triangles.push_back(t + glm::uvec3(base));
            o.triangleMaterial.push_back(mat);
            for (int c = 0; c < 3; ++c) {
              if (!n.empty()) {
                glm::dvec3 v = nmat * glm::dvec3(n[3 * t[c]], n[3 * t[c] + 1], n[3 * t[c] + 2]);
                double l = glm::length(v);
                o.cornerNormals.push_back(glm::vec3(l > 0.0 ? v / l : v));
              } else {
                o.cornerNormals.push_back(glm::vec3(0.0f));  // filled below or dropped
              }
              o.cornerUVs.push_back(uv.empty() ? glm::vec2(0.0f) : glm::vec2(uv[2 * t[c]], uv[2 * t[c] + 1]));
              o.cornerLightmapUVs.push_back(uv1.empty() ? glm::vec2(0.0f) : glm::vec2(uv1[2 * t[c]], uv1[2 * t[c] + 1]));
            }
          }
          (uv.empty() ? withoutUV : withUV) += tris.size();
          allLightmapUV &= !uv1.empty();
        }
        triStart.push_back(o.triangles.size());
        bool anyNormals = false, allNormals = true;
        for (bool b : primHasNormals) anyNormals |= b, allNormals &= b;
        if (!anyNormals) {
          o.cornerNormals.clear();
        } else if (!allNormals) {
          // Primitives without NORMAL get their flat face normal, which is what they show.
          for (size_t pi = 0; pi + 1 < triStart.size(); ++pi) {
            if (primHasNormals[pi]) continue;
            for (size_t t = triStart[pi]; t < triStart[pi + 1]; ++t) {
              const glm::uvec3 T = o.triangles[t];
              glm::vec3 fn = glm::cross(o.positions[T.y] - o.positions[T.x], o.positions[T.z] - o.positions[T.x]);
              float l = glm::length(fn);
              for (int c = 0; c < 3; ++c) o.cornerNormals[3 * t + c] = l > 0.0f ? fn / l : fn;
            }
          }
        }
        if (!allLightmapUV) o.cornerLightmapUVs.clear();
        if (withUV == 0) {
          o.cornerUVs.clear();
        } else if (withoutUV && !warnedUV && !warnedUvSet) {
          scene.warnings.push_back(in.name + ": mesh '" + mesh.name + "': some primitives lack TEXCOORD_0 (set to 0,0)");
          warnedUV = true;
        }
        scene.objects.push_back(std::move(o));
      }
    }

    // KHR_lights_punctual on the node.
    auto le = node.extensions.find("KHR_lights_punctual");
    if (le != node.extensions.end() && le->second.Has("light") && le->second.Get("light").IsNumber()) {
      int li = le->second.Get("light").GetNumberAsInt();
      const tinygltf::Value* def = nullptr;
      if (lightsExt && lightsExt->IsArray() && li >= 0 && size_t(li) < lightsExt->ArrayLen()) def = &lightsExt->Get(li);
      if (!def || !def->IsObject()) fail(in, "node " + std::to_string(ni) + " refers to missing light " + std::to_string(li));
      Light L;
      auto num = [&](const tinygltf::Value& v, const char* key, double dflt) {
        if (!v.Has(key) || !v.Get(key).IsNumber()) return dflt;
        double d = v.Get(key).GetNumberAsDouble();
        if (!std::isfinite(d)) fail(in, std::string("light ") + std::to_string(li) + " has a non-finite " + key);
        return d;
      };
      std::string type = def->Has("type") && def->Get("type").IsString() ? def->Get("type").Get<std::string>() : "";
      if (type == "point") L.type = Light::Type::Point;
      else if (type == "spot") L.type = Light::Type::Spot;
      else if (type == "directional") L.type = Light::Type::Directional;
      else fail(in, "light " + std::to_string(li) + " has unknown type '" + type + "'");
      if (def->Has("name") && def->Get("name").IsString()) L.name = def->Get("name").Get<std::string>();
      if (def->Has("color") && def->Get("color").IsArray() && def->Get("color").ArrayLen() == 3)
        for (int c = 0; c < 3; ++c)
          if (def->Get("color").Get(c).IsNumber()) L.color[c] = float(def->Get("color").Get(c).GetNumberAsDouble());
      L.intensity = float(num(*def, "intensity", 1.0));
      L.range = float(num(*def, "range", 0.0));
      if (L.type == Light::Type::Spot && def->Has("spot")) {
        L.innerConeAngle = float(num(def->Get("spot"), "innerConeAngle", 0.0));
        L.outerConeAngle = float(num(def->Get("spot"), "outerConeAngle", 0.7853981633974483));
      }
      lightWorld.push_back(glm::dvec3(world * glm::dvec4(0, 0, 0, 1)));  // less the origin below
      glm::dvec3 d = glm::dmat3(world) * glm::dvec3(0, 0, -1);  // lights point down their local -Z
      if (glm::length(d) > 0.0) L.direction = glm::vec3(glm::normalize(d));
      if (!std::isfinite(L.color.x + L.color.y + L.color.z)) fail(in, "light has a non-finite colour");
      scene.lights.push_back(L);
    }
    // The first perspective camera met becomes the scene camera.
    if (node.camera >= 0 && size_t(node.camera) < model.cameras.size() && !scene.camera &&
        model.cameras[node.camera].type == "perspective") {
      Camera cam;
      camWorld[0] = glm::dvec3(world * glm::dvec4(0, 0, 0, 1));  // eye and target, less the origin below
      camWorld[1] = glm::dvec3(world * glm::dvec4(0, 0, -1, 1));
      glm::dvec3 up = glm::dmat3(world) * glm::dvec3(0, 1, 0);
      cam.up = glm::length(up) > 0.0 ? glm::vec3(glm::normalize(up)) : glm::vec3(0, 1, 0);
      double fov = model.cameras[node.camera].perspective.yfov;
      if (std::isfinite(fov) && fov > 0.0 && fov < 3.14) cam.verticalFovDegrees = float(glm::degrees(fov));
      scene.camera = cam;
    }
    for (int c : node.children) visit(c, world, depth + 1);
    onPath[ni] = false;
  };
  for (int r : roots) visit(r, glm::dmat4(1.0), 0);
  scene.origin = shift.origin();
  for (size_t i = 0; i < lightWorld.size(); ++i) scene.lights[i].position = scene.local(lightWorld[i]);
  if (scene.camera) {
    scene.camera->eye = scene.local(camWorld[0]);
    scene.camera->target = scene.local(camWorld[1]);
  }

  std::string skipped;
  noteSkipped(in, scene, skipped, skippedPoints, "point primitives");
  noteSkipped(in, scene, skipped, skippedLines, "line primitives");
  noteSkipped(in, scene, skipped, skippedPrims, "primitives without triangles or POSITION");
  finishScene(in, scene, skipped);
  return scene;
}

}  // namespace radatlas::io
