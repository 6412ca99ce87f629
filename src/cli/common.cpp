#include <cctype>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "cli/cli.h"

namespace radatlas::cli {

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

void warn(const Globals&, const std::string& text) {
  static const std::pair<const char*, const char*> kFlags[] = {
      {"elementBudget", "--element-budget"}, {"elementTexels", "--element-texels"},
      {"hemicubeResolution", "--hemicube"},  {"refineHemicubeResolution", "--refine-hemicube"}};
  std::string t = text;
  for (const auto& [api, flag] : kFlags) {
    const std::string a = api;
    for (size_t at = 0; (at = t.find(a, at)) != std::string::npos;) {
      const bool whole = (at == 0 || !std::isalnum(static_cast<unsigned char>(t[at - 1]))) &&
                         (at + a.size() >= t.size() || !std::isalnum(static_cast<unsigned char>(t[at + a.size()])));
      if (!whole) {
        at += a.size();
        continue;
      }
      const std::string rep = std::string(flag) + " (" + a + ")";
      t.replace(at, a.size(), rep);
      at += rep.size();
    }
  }
  std::fprintf(stderr, "warning: %s\n", t.c_str());
}

}  // namespace radatlas::cli
