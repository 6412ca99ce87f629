// radatlas io: PLY (ascii, binary_little_endian, binary_big_endian).
//
// Reads element "vertex" (x y z, optional nx ny nz, u v | s t | texture_u texture_v) and element
// "face" (list vertex_indices or vertex_index, any integer types); every other element and
// property is parsed and skipped. Vertex colours are ignored.
#include <algorithm>
#include <bit>

#include "io/io_internal.h"

namespace radatlas::io {
namespace {

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64 };

bool typeFromName(std::string_view s, Type& t) {
  if (s == "char" || s == "int8") t = Type::I8;
  else if (s == "uchar" || s == "uint8") t = Type::U8;
  else if (s == "short" || s == "int16") t = Type::I16;
  else if (s == "ushort" || s == "uint16") t = Type::U16;
  else if (s == "int" || s == "int32") t = Type::I32;
  else if (s == "uint" || s == "uint32") t = Type::U32;
  else if (s == "float" || s == "float32") t = Type::F32;
  else if (s == "double" || s == "float64") t = Type::F64;
  else return false;
  return true;
}

size_t typeSize(Type t) {
  switch (t) {
    case Type::I8: case Type::U8: return 1;
    case Type::I16: case Type::U16: return 2;
    case Type::I32: case Type::U32: case Type::F32: return 4;
    case Type::F64: return 8;
  }
  return 1;
}

bool isIntegral(Type t) { return t != Type::F32 && t != Type::F64; }

struct Property {
  std::string name;
  Type type = Type::F32;
  bool list = false;
  Type countType = Type::U8;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
};

enum class Format { Ascii, Little, Big };

// Reads values of one element row after row, from ascii tokens or binary fields.
class Reader {
 public:
  // `firstLine`: the line number of the body's first line (ascii), for messages.
  Reader(const Input& in, std::string_view body, Format f, size_t firstLine)
      : in_(in), p_(body.data()), end_(body.data() + body.size()), f_(f), line_(firstLine), tokenLine_(firstLine) {}
  size_t remaining() const { return size_t(end_ - p_); }

  double read(Type t, const char* what) {
    if (f_ == Format::Ascii) return readAscii(t, what);
    size_t n = typeSize(t);
    if (remaining() < n) truncated(what);
    uint8_t b[8];
    std::memcpy(b, p_, n);
    p_ += n;
    bool swap = (f_ == Format::Big) == (std::endian::native == std::endian::little);
    if (swap) std::reverse(b, b + n);
    switch (t) {
      case Type::I8: return double(int8_t(b[0]));
      case Type::U8: return double(b[0]);
      case Type::I16: { int16_t v; std::memcpy(&v, b, 2); return v; }
      case Type::U16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
      case Type::I32: { int32_t v; std::memcpy(&v, b, 4); return v; }
      case Type::U32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
      case Type::F32: { float v; std::memcpy(&v, b, 4); return v; }
      case Type::F64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0.0;
  }

  /// Throws the error about the value last read: with its line in ascii (binary has none).
  [[noreturn]] void failHere(const std::string& message) const {
    if (f_ == Format::Ascii) failLine(in_, tokenLine_, message);
    fail(in_, message);
  }
  [[noreturn]] void truncated(const char* what) const {
    fail(in_, std::string("file ends inside ") + what + " (truncated)");
  }

  /// What is left after the last element, for the warning: "<n> bytes" (binary) or "<n> lines"
  /// (ascii, counting only lines with something other than spaces), or "" when nothing is.
  std::string leftOver() const {
    if (f_ != Format::Ascii) return remaining() ? std::to_string(remaining()) + (remaining() == 1 ? " byte" : " bytes") : "";
    size_t lines = 0;
    bool content = false;
    for (const char* q = p_; q <= end_; ++q) {
      if (q == end_ || *q == '\n' || *q == '\r') {
        lines += content;
        content = false;
      } else if (!isSpace(*q)) {
        content = true;
      }
    }
    return lines ? std::to_string(lines) + (lines == 1 ? " line" : " lines") : "";
  }

 private:
  double readAscii(Type t, const char* what) {
    for (; p_ < end_ && (isSpace(*p_) || *p_ == '\n' || *p_ == '\r'); ++p_)
      if (*p_ == '\n' || (*p_ == '\r' && (p_ + 1 == end_ || p_[1] != '\n'))) ++line_;
    if (p_ >= end_) truncated(what);
    tokenLine_ = line_;
    // Tokens end at newlines too: find the token end first.
    const char* s = p_;
    while (p_ < end_ && !isSpace(*p_) && *p_ != '\n' && *p_ != '\r') ++p_;
    Cursor tok(std::string_view(s, size_t(p_ - s)));
    double v;
    if (parseReal(tok, v) != NumberResult::Ok || (isIntegral(t) && v != std::floor(v)))
      failHere(std::string("bad number ") + quoteToken(std::string_view(s, size_t(p_ - s))) + " in " + what);
    return v;
  }

  const Input& in_;
  const char* p_;
  const char* end_;
  Format f_;
  size_t line_;       // of p_ (ascii)
  size_t tokenLine_;  // of the value last read (ascii)
};

}  // namespace

Scene importPly(const Input& in) {
  std::string_view b = in.bytes;
  // Header: text lines up to end_header.
  size_t pos = 0;
  auto headerLine = [&](std::string_view& line) {
    if (pos >= b.size()) return false;
    size_t e = b.find('\n', pos);
    if (e == std::string_view::npos) fail(in, "PLY header has no end_header");
    line = b.substr(pos, e - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = e + 1;
    return true;
  };
  std::string_view line;
  if (!headerLine(line) || line != "ply") fail(in, "not a PLY file (no 'ply' magic)");
  Format format = Format::Ascii;
  bool haveFormat = false, ended = false;
  std::vector<Element> elements;
  size_t ln = 1;
  while (headerLine(line)) {
    ++ln;
    Cursor c(line);
    std::string_view key = c.token();
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      std::string_view f = c.token();
      if (f == "ascii") format = Format::Ascii;
      else if (f == "binary_little_endian") format = Format::Little;
      else if (f == "binary_big_endian") format = Format::Big;
      else failLine(in, ln, "unknown PLY format " + quoteToken(f));
      haveFormat = true;
    } else if (key == "element") {
      Element e;
      e.name = std::string(c.token());
      std::string_view n = c.token();
      const char* p = n.data();
      int64_t count;
      if (!parseInt(p, n.data() + n.size(), count) || p != n.data() + n.size() || count < 0)
        failLine(in, ln, "bad element count " + quoteToken(n));
      e.count = uint64_t(count);
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) failLine(in, ln, "property before any element");
      Property pr;
      std::string_view t = c.token();
      if (t == "list") {
        pr.list = true;
        std::string_view ct = c.token(), it = c.token();
        if (!typeFromName(ct, pr.countType) || !isIntegral(pr.countType))
          failLine(in, ln, "bad list count type " + quoteToken(ct));
        if (!typeFromName(it, pr.type)) failLine(in, ln, "bad list item type " + quoteToken(it));
      } else if (!typeFromName(t, pr.type)) {
        failLine(in, ln, "bad property type " + quoteToken(t));
      }
      pr.name = std::string(c.token());
      if (pr.name.empty()) failLine(in, ln, "property without a name");
      elements.back().props.push_back(std::move(pr));
    } else {
      failLine(in, ln, "unknown PLY header line " + quoteToken(key));
    }
  }
  if (!ended) fail(in, "PLY header has no end_header");
  if (!haveFormat) fail(in, "PLY header has no format line");

  const std::string_view body = b.substr(pos);
  // Counts are checked against the bytes left before anything is reserved: every row takes at
  // least its fixed-size fields (binary) or one character per value plus a separator (ascii).
  uint64_t minBytes = 0;
  for (const Element& e : elements) {
    uint64_t row = 0;
    for (const Property& p : e.props) row += format == Format::Ascii ? 2 : typeSize(p.list ? p.countType : p.type);
    if (row && e.count > (body.size() + 1) / row)
      fail(in, "header declares " + std::to_string(e.count) + " " + e.name + " elements but the file has only " +
                   std::to_string(body.size()) + " bytes of data");
    minBytes += row * e.count;
  }
  if (minBytes > body.size() + 1)
    fail(in, "header declares more data than the file's " + std::to_string(body.size()) + " bytes");

  Reader r(in, body, format, ln + 1);
  std::vector<glm::dvec3> positions;  // in double until Scene::origin is known
  std::vector<glm::vec3> normals;
  std::vector<glm::vec2> uvs;
  std::vector<uint32_t> faceStart, faceIndices;  // CSR list of polygons
  bool haveVertex = false, haveNormals = false, haveUVs = false, haveFaces = false;

  for (const Element& e : elements) {
    const bool isVertex = e.name == "vertex" && !haveVertex;
    const bool isFace = e.name == "face" && !haveFaces;
    int px = -1, py = -1, pz = -1, pnx = -1, pny = -1, pnz = -1, pu = -1, pv = -1, plist = -1;
    for (int i = 0; i < int(e.props.size()); ++i) {
      const Property& p = e.props[i];
      if (isVertex && !p.list) {
        if (p.name == "x") px = i;
        else if (p.name == "y") py = i;
        else if (p.name == "z") pz = i;
        else if (p.name == "nx") pnx = i;
        else if (p.name == "ny") pny = i;
        else if (p.name == "nz") pnz = i;
        else if (p.name == "u" || p.name == "s" || p.name == "texture_u" || p.name == "texture_s") pu = i;
        else if (p.name == "v" || p.name == "t" || p.name == "texture_v" || p.name == "texture_t") pv = i;
      }
      if (isFace && p.list && (p.name == "vertex_indices" || p.name == "vertex_index") && plist < 0) {
        if (!isIntegral(p.type)) fail(in, "face vertex indices are not integers");
        plist = i;
      }
    }
    if (isVertex) {
      if (px < 0 || py < 0 || pz < 0) fail(in, "vertex element lacks x, y or z");
      haveVertex = true;
      haveNormals = pnx >= 0 && pny >= 0 && pnz >= 0;
      haveUVs = pu >= 0 && pv >= 0;
      positions.resize(e.count);
      if (haveNormals) normals.resize(e.count);
      if (haveUVs) uvs.resize(e.count);
    }
    if (isFace) {
      if (plist < 0) fail(in, "face element has no vertex_indices list");
      haveFaces = true;
      faceStart.reserve(e.count + 1);
      faceStart.push_back(0);
    }
    if (e.props.empty()) continue;  // rows without properties hold no bytes (and may be "counted" in trillions)
    std::vector<double> row(e.props.size());
    const std::string what = e.name + " element";
    for (uint64_t k = 0; k < e.count; ++k) {
      for (size_t i = 0; i < e.props.size(); ++i) {
        const Property& p = e.props[i];
        if (!p.list) {
          row[i] = r.read(p.type, what.c_str());
          continue;
        }
        double nd = r.read(p.countType, what.c_str());
        if (nd < 0) r.failHere(e.name + " " + std::to_string(k) + ": negative list length");
        uint64_t n = uint64_t(nd);
        if (n > r.remaining() / (format == Format::Ascii ? 1 : typeSize(p.type)) + 1)
          r.failHere(e.name + " " + std::to_string(k) + ": list of " + std::to_string(n) +
                     " items runs past the end of the file (truncated)");
        const bool keep = int(i) == plist;
        for (uint64_t j = 0; j < n; ++j) {
          double v = r.read(p.type, what.c_str());
          if (keep) {
            if (v < 0 || v >= double(UINT32_MAX))
              r.failHere("face " + std::to_string(k) + ": vertex index " + std::to_string(int64_t(v)) + " out of range");
            faceIndices.push_back(uint32_t(v));
          }
        }
        if (keep) faceStart.push_back(uint32_t(faceIndices.size()));
      }
      if (isVertex) {
        const glm::dvec3 p(row[px], row[py], row[pz]);
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
          r.failHere("vertex " + std::to_string(k) + " has a non-finite coordinate");
        if (!coordinateInRange(p.x) || !coordinateInRange(p.y) || !coordinateInRange(p.z))
          r.failHere("vertex " + std::to_string(k) + ": " + coordinateRangeMessage());
        positions[k] = p;
        if (haveNormals) normals[k] = glm::vec3(row[pnx], row[pny], row[pnz]);
        if (haveUVs) uvs[k] = glm::vec2(row[pu], row[pv]);
      }
    }
  }
  if (!haveVertex) fail(in, "no vertex element");

  Scene scene;
  // Data past the declared counts is most often a header with a stale count: said, not dropped silently.
  if (const std::string left = r.leftOver(); !left.empty())
    scene.warnings.push_back(in.name + ": " + left + " after the last declared element ignored");
  Object o;
  o.name = stemOf(in.name);

  std::vector<uint32_t> tri;
  size_t shortFaces = 0;
  const size_t nf = faceStart.empty() ? 0 : faceStart.size() - 1;
  o.triangles.reserve(nf);
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t* idx = faceIndices.data() + faceStart[f];
    const size_t n = faceStart[f + 1] - faceStart[f];
    for (size_t k = 0; k < n; ++k)
      if (idx[k] >= positions.size())
        fail(in, "face " + std::to_string(f) + ": vertex index " + std::to_string(idx[k]) + " out of range (" +
                     std::to_string(positions.size()) + " vertices)");
    if (n < 3) {
      ++shortFaces;
      continue;
    }
    if (o.triangles.empty()) scene.origin = originOf(positions[idx[0]]);  // the first face's first vertex
    tri.clear();
    triangulateIndexed(positions, idx, n, tri);
    for (size_t t = 0; t < tri.size(); t += 3) {
      glm::uvec3 T(idx[tri[t]], idx[tri[t + 1]], idx[tri[t + 2]]);
      o.triangles.push_back(T);
      o.triangleFace.push_back(uint32_t(f));
      o.triangleMaterial.push_back(UINT32_MAX);
      for (int c = 0; c < 3; ++c) {
        if (haveNormals) o.cornerNormals.push_back(normals[T[c]]);
        if (haveUVs) o.cornerUVs.push_back(uvs[T[c]]);
      }
    }
  }
  std::string skipped;
  noteSkipped(in, scene, skipped, shortFaces, "faces with fewer than 3 vertices");
  if (!haveFaces && !skipped.size()) skipped = std::to_string(positions.size()) + " vertices without faces";
  o.positions = localPositions(positions, scene.origin);
  scene.objects.push_back(std::move(o));
  finishScene(in, scene, skipped);
  return scene;
}

}  // namespace radatlas::io
