#include <unistd.h>

#include <cstdio>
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

std::shared_ptr<gpu::Context> makeGpu(const Globals& g) {
  gpu::ContextOptions o;
  o.device = g.device;
  o.validation = g.validation;
  return gpu::createContext(o);
}

Scene loadScene(const std::string& path) {
  if (path.empty() || path == "cornell" || path == "builtin:cornell") return cornellBox();
  if (!std::filesystem::exists(path)) throw Error(path + ": no such file");
  if (std::filesystem::is_directory(path)) throw Error(path + ": is a directory, not a mesh file");
  return importScene(path);
}

void print(const Globals& g, const std::string& text) {
  if (g.quiet) return;
  std::fwrite(text.data(), 1, text.size(), stdout);
}

}  // namespace radatlas::cli
