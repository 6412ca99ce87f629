#include <cctype>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "cli/cli.h"

namespace radatlas::cli {

void parseResolution(const std::string& flag, const std::string& text, uint32_t lo, uint32_t hi, uint32_t& w,
                     uint32_t& h) {
  auto num = [&](const std::string& t) -> uint32_t {
    if (t.empty() || t.size() > 6 || t.find_first_not_of("0123456789") != std::string::npos)
      throw Error(flag + ": '" + text + "' is not N or WxH (positive integers)");
    const unsigned long v = std::stoul(t);
    if (v < lo || v > hi)
      throw Error(flag + ": " + t + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
    return uint32_t(v);
  };
  const size_t x = text.find_first_of("xX");
  if (x == std::string::npos) w = h = num(text);
  else w = num(text.substr(0, x)), h = num(text.substr(x + 1));
}

ProgressPrinter::ProgressPrinter(const Globals& g)
    : enabled_(!g.quiet && !g.json && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      stageStart_(start_),
      lastDraw_(start_ - std::chrono::seconds(1)) {}

ProgressPrinter::~ProgressPrinter() { finish(); }

Progress ProgressPrinter::callback() {
  if (!enabled_) return {};
  return [this](std::string_view stage, double fraction) {
    auto now = std::chrono::steady_clock::now();
    if (stage != stage_) {
      finish();
      stage_ = std::string(stage);
      stageStart_ = now;
    } else if (fraction < 1.0 && now - lastDraw_ < std::chrono::milliseconds(100)) {
      return;  // redraw at most 10 times a second
    }
    lastDraw_ = now;
    double stageSeconds = std::chrono::duration<double>(now - stageStart_).count();
    double total = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "\r\033[K%-12s %5.1f%%  %6.2f s  (total %.1f s)", stage_.c_str(),
                 100.0 * std::clamp(fraction, 0.0, 1.0), stageSeconds, total);
    std::fflush(stderr);
  };
}

void ProgressPrinter::finish() {
  if (!enabled_ || stage_.empty()) return;
  double stageSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - stageStart_).count();
  std::fprintf(stderr, "\r\033[K%-12s done    %6.2f s\n", stage_.c_str(), stageSeconds);
  stage_.clear();
}

namespace {
std::atomic<uint64_t> validationErrors{0};
}

uint64_t validationErrorsReported() { return validationErrors.load(); }

std::shared_ptr<gpu::Context> makeGpu(const Globals& g) {
  gpu::ContextOptions o;
  o.device = g.device;
  o.validation = g.validation;
  o.validationSink = [](bool error, const std::string& message) {
    if (error) ++validationErrors;
    std::string line = message;
    std::replace(line.begin(), line.end(), '\n', ' ');
    std::fprintf(stderr, "radatlas: Vulkan validation %s: %s\n", error ? "error" : "warning", line.c_str());
  };
  return gpu::createContext(o);
}

void addInputFlags(CLI::App* cmd, Globals& g) {
  cmd->add_flag("--allow-outside-paths", g.allowOutsidePaths,
                "Follow references (glTF buffer and image URIs, bake.json paths) that leave the folder of the file "
                "naming them");
}

Scene loadScene(const std::string& path, const Globals& g) {
  if (path.empty() || path == "cornell" || path == "builtin:cornell") return cornellBox();
  ImportOptions o;
  o.allowOutsidePaths = g.allowOutsidePaths;
  return importScene(path, o);  // names the file: missing, a directory, a FIFO, ...
}

std::vector<std::string> sceneInputs(const Scene& scene) {
  std::vector<std::string> in;
  if (!scene.source.empty() && scene.source.rfind("builtin:", 0) != 0) in.push_back(scene.source);
  in.insert(in.end(), scene.inputFiles.begin(), scene.inputFiles.end());
  for (const Texture& t : scene.textures)
    if (!t.uri.empty()) in.push_back(t.uri);
  return in;
}

namespace {

namespace fs = std::filesystem;

bool sameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec) && !ec;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a), ec);
  if (ec) return false;
  const fs::path cb = fs::weakly_canonical(fs::absolute(b), ec);
  return !ec && ca == cb;
}

}  // namespace

void refuseOutputsOverInputs(const std::vector<std::string>& inputs, const std::vector<Output>& outputs) {
  for (size_t i = 0; i < outputs.size(); ++i) {
    const Output& o = outputs[i];
    for (const std::string& in : inputs)
      if (sameFile(o.path, in))
        throw Error(o.flag + ": " + o.path + " is an input of this command (" + in +
                    "); refusing to overwrite it, choose another output");
    for (size_t k = 0; k < i; ++k)
      if (sameFile(o.path, outputs[k].path))
        throw Error(o.flag + ": " + o.path + " is also the output of " + outputs[k].flag + " (" + outputs[k].path + ")");
  }
}

void print(const Globals& g, const std::string& text) {
  if (g.quiet) return;
  std::fwrite(text.data(), 1, text.size(), stdout);
}

void warn(const Globals&, const std::string& text) {
  std::fprintf(stderr, "warning: %s\n", flagMessage(text).c_str());
}

CLI::Validator nonEmptyPath() {
  return CLI::Validator([](std::string& s) { return s.empty() ? std::string("an empty path names no file") : std::string(); },
                        "PATH");
}

CLI::Validator seedNumber() {
  return CLI::Validator(
      [](std::string& s) {
        int64_t v = 0;
        const char* end = s.data() + s.size();
        const auto [p, ec] = std::from_chars(s.data(), end, v);
        if (s.empty() || ec != std::errc() || p != end || v < 0)
          return "'" + s + "' is not a whole number in [0, 9223372036854775807]";
        return std::string();
      },
      "SEED");
}

CLI::Validator numberIn(double lo, double hi) {
  char range[64];
  std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
  const std::string r = range;
  return CLI::Validator(
      [lo, hi, r](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !(v >= lo && v <= hi))
          return text + " is not a number in " + r;
        return {};
      },
      "NUMBER in " + r);
}

}  // namespace radatlas::cli
