// radatlas: common types shared by every stage (errors, progress, version).
#pragma once
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace radatlas {

/// Library version, "MAJOR.MINOR.PATCH" (the CMake project version; the package's
/// radatlasConfigVersion.cmake says the same). A static string: never null, never freed.
const char* version();

/// Every recoverable failure (bad input, absurd option, GPU failure) is reported by throwing
/// Error; nothing is reported through return values or errno, and nothing is printed. what() is
/// one line that names the file (when there is one) and the problem, for example
/// "scene.obj: line 12: face index 9 out of range (8 vertices)"; an option is named by its API
/// name ("BakeOptions::atlas.width/height must be > 0"). kind() says whose fault it is:
///   Input  - the input or the options: a bad file, an absurd option, a scene that cannot be
///            baked as asked. Retrying the same call fails the same way.
///   System - the machine: no Vulkan device or driver, a Vulkan call that failed, out of device
///            memory, a file that cannot be written or renamed.
/// (The radatlas CLI maps API names to its flags and the kinds to exit codes 2 and 3.) Other
/// exceptions may still escape: std::bad_alloc when host memory runs out.
class Error : public std::runtime_error {
 public:
  enum Kind { Input, System };
  explicit Error(const std::string& message, Kind kind = Input)
      : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

/// Progress callback: stage name ("prepare", "atlas: charts", "atlas: pack", ...) and fraction
/// done in [0,1]. Called from the calling thread only, at most a few hundred times per stage; it
/// must not throw and should return quickly (it runs inside the stage). May be empty.
using Progress = std::function<void(std::string_view stage, double fraction)>;

/// Calls p(stage, fraction) when p is set (what the stages use).
inline void report(const Progress& p, std::string_view stage, double fraction) {
  if (p) p(stage, fraction);
}

}  // namespace radatlas
