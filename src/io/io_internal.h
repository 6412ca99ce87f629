// radatlas io: helpers shared by the importers (not public).
#pragma once
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "radatlas/io.h"

namespace radatlas::io {

/// One file to import: its name (for messages and resolving references) and its bytes.
struct Input {
  std::string name;        // as given by the caller; prefixes every error message
  std::string_view bytes;  // the whole file
  const ImportOptions* options = nullptr;
};

/// Throws Error("<name>: <message>").
[[noreturn]] void fail(const Input& in, const std::string& message);
/// Throws Error("<name>: line <line>: <message>").
[[noreturn]] void failLine(const Input& in, size_t line, const std::string& message);

Scene importObj(const Input& in);
Scene importPly(const Input& in);
Scene importOff(const Input& in);
Scene importStl(const Input& in);
Scene importGltf(const Input& in, bool binary);

/// Refuses UTF-16/UTF-32 text (BOM or NUL-interleaved ASCII) with a clear message, and returns
/// the bytes without a UTF-8 BOM.
std::string_view checkText(const Input& in);

/// Reads a whole file; throws Error naming it when it cannot.
std::string readFile(const std::string& path);
/// Reads a whole file if it exists and is readable; false otherwise.
bool tryReadFile(const std::string& path, std::string& out);
/// Directory part of a path with its trailing '/', or "" when there is none.
std::string directoryOf(const std::string& path);
/// File name without directory and extension ("a/b/cube.obj" -> "cube").
std::string stemOf(const std::string& path);
/// "image/png", "image/jpeg" or "" from the first bytes.
std::string sniffImageMime(const void* data, size_t size);

/// Ensures every triangle has a valid material (adding a default grey one when needed), drops
/// empty objects, and refuses a scene without triangles. `skipped` names what was skipped
/// (for the message when nothing is left), e.g. "6 line elements".
void finishScene(const Input& in, Scene& scene, const std::string& skipped = "");

/// When n > 0: adds the warning "<file>: skipped <n> <what>" to the scene and appends "<n> <what>"
/// to `skipped` (comma-separated), the text finishScene uses when nothing is left.
void noteSkipped(const Input& in, Scene& scene, std::string& skipped, size_t n, const char* what);

/// Appends the triangulation of polygon `idx[0..n)` (indices into `positions`) to `out` as
/// corner numbers 0..n-1 of the polygon, 3 per triangle, n-2 triangles.
void triangulateIndexed(const std::vector<glm::vec3>& positions, const uint32_t* idx, size_t n,
                        std::vector<uint32_t>& out);
/// The same on positions in double (importers before Scene::origin is known).
void triangulateIndexed(const std::vector<glm::dvec3>& positions, const uint32_t* idx, size_t n,
                        std::vector<uint32_t>& out);

// ------------------------------------------------------------------ text scanning

inline bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

/// Lines of a text buffer: '\n', "\r\n" and lone '\r' all end a line; the last line needs no
/// terminator. With `continuation`, a line ending in '\\' is joined with the next.
class LineReader {
 public:
  explicit LineReader(std::string_view text, bool continuation = false)
      : p_(text.data()), end_(text.data() + text.size()), continuation_(continuation) {}
  /// Next line (without terminator); false at the end. lineNumber() is its 1-based number.
  bool next(std::string_view& line) {
    if (p_ >= end_) return false;
    std::string_view l = raw();
    reported_ = line_;
    if (continuation_ && !l.empty() && l.back() == '\\') {
      joined_.assign(l.data(), l.size() - 1);
      while (p_ < end_) {
        std::string_view more = raw();
        bool again = !more.empty() && more.back() == '\\';
        joined_.push_back(' ');
        joined_.append(more.data(), more.size() - (again ? 1 : 0));
        if (!again) break;
      }
      line = joined_;
      return true;
    }
    line = l;
    return true;
  }
  /// 1-based number of the line last returned (its first line when joined).
  size_t lineNumber() const { return reported_; }
  const char* position() const { return p_; }

 private:
  std::string_view raw() {
    const char* s = p_;
    while (p_ < end_ && *p_ != '\n' && *p_ != '\r') ++p_;
    std::string_view l(s, size_t(p_ - s));
    if (p_ < end_) {
      if (*p_ == '\r' && p_ + 1 < end_ && p_[1] == '\n') ++p_;
      ++p_;
    }
    ++line_;
    return l;
  }
  const char* p_;
  const char* end_;
  bool continuation_;
  size_t line_ = 0;
  size_t reported_ = 0;
  std::string joined_;
};

/// Cursor over one line or a whole text, token by token.
struct Cursor {
  const char* p;
  const char* end;
  explicit Cursor(std::string_view s) : p(s.data()), end(s.data() + s.size()) {}
  void skipSpace() {
    while (p < end && isSpace(*p)) ++p;
  }
  void skipSpaceAndNewlines() {
    while (p < end && (isSpace(*p) || *p == '\n' || *p == '\r')) ++p;
  }
  bool atEnd() {
    skipSpace();
    return p >= end;
  }
  /// Next run of non-space characters (empty at the end).
  std::string_view token() {
    skipSpace();
    const char* s = p;
    while (p < end && !isSpace(*p)) ++p;
    return {s, size_t(p - s)};
  }
  /// The rest of the line with surrounding spaces removed.
  std::string_view rest() {
    skipSpace();
    const char* e = end;
    while (e > p && isSpace(e[-1])) --e;
    return {p, size_t(e - p)};
  }
};

enum class NumberResult { Ok, Missing, Bad };

/// Parses a decimal floating-point number at c.p (after spaces): accepts a leading '+',
/// the forms of strtod except hex. The number must end at a space or the end. Non-finite
/// values (nan, inf, 1e999) come back as Bad.
inline NumberResult parseReal(Cursor& c, double& v) {
  c.skipSpace();
  if (c.p >= c.end) return NumberResult::Missing;
  const char* s = c.p;
  if (*s == '+' && s + 1 < c.end && s[1] != '-' && s[1] != '+') ++s;
  auto r = std::from_chars(s, c.end, v);
  if (r.ec != std::errc() || (r.ptr < c.end && !isSpace(*r.ptr)) || !std::isfinite(v)) {
    while (c.p < c.end && !isSpace(*c.p)) ++c.p;
    return NumberResult::Bad;
  }
  c.p = r.ptr;
  return NumberResult::Ok;
}

/// Parses a float; as parseReal, and the value must also be finite as a float.
inline NumberResult parseFloat(Cursor& c, float& v) {
  double d;
  NumberResult r = parseReal(c, d);
  if (r != NumberResult::Ok) return r;
  if (!(std::fabs(d) <= 3.4e38)) return NumberResult::Bad;
  v = float(d);
  return NumberResult::Ok;
}

/// Largest vertex coordinate magnitude accepted at import. Beyond it, squared lengths and areas
/// overflow float (3.4e38) in the geometry stages, so such a file is refused where it is read,
/// with its file and line, rather than failing later with a message about charts or UVs.
constexpr double kMaxCoordinate = 1e30;
inline bool coordinateInRange(double v) { return std::fabs(v) <= kMaxCoordinate; }

/// A coordinate read as a double (OriginShift subtracts in double), refused as parseFloat
/// refuses it: past the float range it is not a finite float.
inline NumberResult parseCoordinate(Cursor& c, double& v) {
  const NumberResult r = parseReal(c, v);
  return r == NumberResult::Ok && !(std::fabs(v) <= 3.4e38) ? NumberResult::Bad : r;
}
/// Largest emitted radiance accepted at import (MTL Ke), for the same reason.
constexpr float kMaxEmission = 1e20f;
inline const char* coordinateRangeMessage() { return "vertex coordinate beyond the supported range (|x| <= 1e30)"; }

/// Scene::origin from the first vertex that a face uses (a file's first vertex may be an unused
/// stray): on each axis its coordinate rounded to an integer when at least kFarCoordinate from 0,
/// else 0.
constexpr double kFarCoordinate = 16384.0;
inline glm::dvec3 originOf(const glm::dvec3& firstUsed) {
  glm::dvec3 o(0.0);
  for (int a = 0; a < 3; ++a) o[a] = std::fabs(firstUsed[a]) >= kFarCoordinate ? std::round(firstUsed[a]) : 0.0;
  return o;
}

/// Positions less `origin`, subtracted in double and then rounded to float.
inline std::vector<glm::vec3> localPositions(const std::vector<glm::dvec3>& p, const glm::dvec3& origin) {
  std::vector<glm::vec3> out(p.size());
  for (size_t i = 0; i < p.size(); ++i) out[i] = glm::vec3(p[i] - origin);
  return out;
}

/// For formats whose every vertex belongs to a face as it comes (STL, glTF primitives): the
/// origin from the first position given, then each position less it.
class OriginShift {
 public:
  glm::vec3 local(const glm::dvec3& p) {
    if (!set_) origin_ = originOf(p), set_ = true;
    return glm::vec3(p - origin_);
  }
  const glm::dvec3& origin() const { return origin_; }

 private:
  glm::dvec3 origin_{0.0};
  bool set_ = false;
};

/// Parses a signed integer (leading '+' allowed) from [p, end); advances p past it.
inline bool parseInt(const char*& p, const char* end, int64_t& v) {
  const char* s = p;
  if (s < end && *s == '+') ++s;
  auto r = std::from_chars(s, end, v);
  if (r.ec != std::errc()) return false;
  p = r.ptr;
  return true;
}

/// The token the cursor is at, for messages (at most 40 characters).
inline std::string quoteToken(std::string_view t) {
  // Built by append: GCC 12 warns falsely (-Wrestrict) on "'" + std::string(...).
  std::string q(1, '\'');
  q.append(t.substr(0, 40));
  q.append(t.size() > 40 ? "...'" : "'");
  return q;
}

}  // namespace radatlas::io
