// The radatlas command line: shared pieces of the subcommands. Each subcommand lives in its own
// cmd_<name>.cpp and registers itself from main.cpp.
#pragma once
#include <chrono>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "radatlas/radatlas.h"

namespace radatlas::cli {

/// Options every subcommand understands (set before the subcommand runs).
struct Globals {
  bool quiet = false;        // no progress, no tables; errors still go to stderr
  bool json = false;         // machine-readable output on stdout (one JSON document)
  bool validation = false;   // Vulkan validation layers
  std::string device;        // --device index or name substring
  bool allowOutsidePaths = false;  // --allow-outside-paths (on the commands that read scenes)
};

/// Registers --allow-outside-paths on a command that reads scene files (or bake directories).
void addInputFlags(CLI::App* cmd, Globals& g);

/// Progress on stderr when it is a terminal and not --quiet/--json: "stage  42%  3.1 s", redrawn in
/// place at most 10 times a second; one final line per stage. Otherwise silent.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(const Globals& g);
  ~ProgressPrinter();
  Progress callback();
  /// Ends the current stage line (if any).
  void finish();
 private:
  bool enabled_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_, stageStart_, lastDraw_;
};

/// The GPU context for a subcommand, from --device / --validation. Each validation message is
/// printed on stderr as it comes ("radatlas: Vulkan validation error: ...").
std::shared_ptr<gpu::Context> makeGpu(const Globals& g);

/// Validation messages of error severity printed so far by any context makeGpu made; main
/// turns a nonzero count into exit status 3.
uint64_t validationErrorsReported();

/// The one resolution parser of the CLI: "N" (N x N) or "WxH" (also "WXH"), decimal integers each in
/// [lo, hi]. Throws Error naming `flag` and the text otherwise.
void parseResolution(const std::string& flag, const std::string& text, uint32_t lo, uint32_t hi, uint32_t& w,
                     uint32_t& h);

/// Imports `path`; "" or "cornell" (or "builtin:cornell") gives the built-in Cornell box.
/// --allow-outside-paths decides whether references may leave the file's folder.
Scene loadScene(const std::string& path, const Globals& g);

/// The files a scene was read from: its source file, MTL libraries, glTF buffers, textures.
std::vector<std::string> sceneInputs(const Scene& scene);

/// One file a command will write, with the option that names it (for the message).
struct Output {
  std::string flag, path;
};

/// Refuses (Error Input, exit 2) outputs that would replace one of the command's inputs or each
/// other: compared by device and inode when both exist (hard links, symlinks), else by
/// canonical path. Called before the work starts.
void refuseOutputsOverInputs(const std::vector<std::string>& inputs, const std::vector<Output>& outputs);

/// A library error message as the CLI prints it: API option names ("BakeOptions::atlas.width/height")
/// replaced by the flags that set them ("--res"). errors.cpp holds the table.
std::string flagMessage(std::string message);
/// Exit status for a library error: 2 for Error::Input (bad input or options), 3 for Error::System.
int exitStatus(const Error& e);

/// A CLI11 check that a number lies in [lo, hi], saying so with both bounds as they are written
/// (%g: "[1e-09, 1]", where CLI::Range prints six decimals and shows 1e-9 as 0.000000).
CLI::Validator numberIn(double lo, double hi);

/// A CLI11 check for a file or folder argument: "" is refused (it named nothing, and an empty
/// positional read as the built-in scene, an empty --lights as none).
CLI::Validator nonEmptyPath();

/// A CLI11 check for a seed: a whole number in [0, 2^63 - 1], checked as text (CLI11's own
/// conversion saturated 99999999999999999999 to 2^63 - 1 without a word).
CLI::Validator seedNumber();

/// Writes text to stdout unless quiet.
void print(const Globals& g, const std::string& text);

/// Writes "warning: <text>" to stderr (also with --quiet: a warning says what changed the
/// result), with the library's option names followed by the flag that sets them.
void warn(const Globals& g, const std::string& text);

void registerInfo(CLI::App& app, Globals& g);
void registerDevices(CLI::App& app, Globals& g);
void registerAtlas(CLI::App& app, Globals& g);    // cmd_atlas.cpp
void registerBake(CLI::App& app, Globals& g);     // cmd_bake.cpp
void registerRender(CLI::App& app, Globals& g);   // cmd_render.cpp

}  // namespace radatlas::cli
