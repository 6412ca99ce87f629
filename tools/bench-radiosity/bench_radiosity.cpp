// bench-radiosity: the radiosity stage on the built-in Cornell box and on meshes placed in a lit
// room. Prints one Markdown table row per run (elements, hemicubes, iterations, residual, time
// per stage, hemicube pixels per second, form-factor entries, peak memory) and, with --report,
// the residual of every iteration.
//
//   bench-radiosity [--scene cornell|PATH] [--room] [--res R] [--max-element L] [--texels T]
//                   [--refine N] [--budget N] [--visibility auto|gpu|embree] [--solver auto|gpu|cpu] [--device SEL]
//                   [--header] [--report] [--label TEXT]
#include <chrono>
#include <sys/resource.h>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "gpu/context.h"
#include "radatlas/io.h"
#include "radatlas/mesh.h"
#include "radatlas/radiosity.h"

using namespace radatlas;

namespace {

double peakRssMiB() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

// Puts every object of `s` (scaled to fit) into a 4 x 3 x 4 room with a ceiling light panel
// (emission, group "default") and a point light (group "lamp").
void placeInRoom(Scene& s) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const Object& o : s.objects)
    for (const glm::vec3& p : o.positions) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
  const glm::vec3 size = hi - lo;
  const float scale = 1.6f / std::max({size.x, size.y, size.z, 1e-12f});
  for (Object& o : s.objects) {
    for (glm::vec3& p : o.positions) p = (p - glm::vec3((lo.x + hi.x) / 2, lo.y, (lo.z + hi.z) / 2)) * scale;
    o.cornerNormals.clear();
  }
  const uint32_t wall = uint32_t(s.materials.size()), panel = wall + 1;
  Material w;
  w.name = "room";
  w.albedo = glm::vec3(0.7f);
  Material l;
  l.name = "panel";
  l.albedo = glm::vec3(0.8f);
  l.emission = glm::vec3(8.0f);
  s.materials.push_back(w);
  s.materials.push_back(l);
  Object room;
  room.name = "room";
  const float X = 2, Y = 3, Z = 2;
  auto quad = [&](Object& o, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, uint32_t m) {
    const uint32_t base = uint32_t(o.positions.size());
    o.positions.insert(o.positions.end(), {a, b, c, d});
    o.triangles.push_back({base, base + 1, base + 2});
    o.triangles.push_back({base, base + 2, base + 3});
    o.triangleMaterial.insert(o.triangleMaterial.end(), {m, m});
    o.triangleFace.insert(o.triangleFace.end(), {uint32_t(o.triangles.size() / 2), uint32_t(o.triangles.size() / 2)});
  };
  quad(room, {-X, 0, -Z}, {-X, 0, Z}, {X, 0, Z}, {X, 0, -Z}, wall);     // floor, +y
  quad(room, {-X, Y, -Z}, {X, Y, -Z}, {X, Y, Z}, {-X, Y, Z}, wall);     // ceiling, -y
  quad(room, {-X, 0, -Z}, {X, 0, -Z}, {X, Y, -Z}, {-X, Y, -Z}, wall);   // z = -Z, +z
  quad(room, {-X, 0, Z}, {-X, Y, Z}, {X, Y, Z}, {X, 0, Z}, wall);       // z = +Z, -z
  quad(room, {-X, 0, -Z}, {-X, Y, -Z}, {-X, Y, Z}, {-X, 0, Z}, wall);   // x = -X, +x
  quad(room, {X, 0, -Z}, {X, 0, Z}, {X, Y, Z}, {X, Y, -Z}, wall);       // x = +X, -x
  Object lamp;
  lamp.name = "panel";
  const float y = Y - 0.001f;
  quad(lamp, {-0.5f, y, -0.5f}, {0.5f, y, -0.5f}, {0.5f, y, 0.5f}, {-0.5f, y, 0.5f}, panel);
  s.objects.push_back(room);
  s.objects.push_back(lamp);
  Light p;
  p.name = "lamp";
  p.position = {1.2f, 2.2f, 1.2f};
  p.intensity = 5;
  p.group = "lamp";
  s.lights.push_back(p);
}

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenePath = "cornell", visibility = "auto", solver = "auto", device, label;
  bool room = false, header = false, printReport = false;
  RadiosityOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) { std::fprintf(stderr, "bench-radiosity: %s needs a value\n", a.c_str()); std::exit(2); }
      return argv[++i];
    };
    if (a == "--scene") scenePath = next();
    else if (a == "--room") room = true;
    else if (a == "--res") o.hemicubeResolution = uint32_t(std::stoul(next()));
    else if (a == "--max-element") o.maxElementSize = std::stof(next());
    else if (a == "--texels") o.elementTexels = std::stof(next());
    else if (a == "--refine") o.refinePasses = uint32_t(std::stoul(next()));
    else if (a == "--budget") o.elementBudget = uint32_t(std::stoul(next()));
    else if (a == "--visibility") visibility = next();
    else if (a == "--solver") solver = next();
    else if (a == "--device") device = next();
    else if (a == "--header") header = true;
    else if (a == "--report") printReport = true;
    else if (a == "--label") label = next();
    else { std::fprintf(stderr, "bench-radiosity: unknown argument %s\n", a.c_str()); return 2; }
  }
  o.useGpuVisibility = visibility != "embree";
  o.pickVisibilityByDevice = visibility == "auto";
  o.useGpuSolver = solver != "cpu";
  o.pickSolverByDevice = solver == "auto";
  try {
    Scene scene = scenePath == "cornell" ? cornellBox() : importScene(scenePath);
    if (room) placeInRoom(scene);
    const auto t0 = std::chrono::steady_clock::now();
    const PreparedMesh mesh = prepareMesh(scene);
    const double prep = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    gpu::ContextOptions co;
    co.device = device;
    auto ctx = gpu::createContext(co);
    const double cpu0 = cpuSeconds();
    const RadiosityResult r = solveRadiosity(*ctx, scene, mesh, o);
    const double cpu = cpuSeconds() - cpu0;
    const RadiosityReport& p = r.report;
    if (header) {
      std::printf("| scene | device | triangles | elements (refined) | hemicubes (R) | visibility | solver | iterations | residual |"
                  " elements s | direct s | form factors s | solve s | total s | CPU s | hemicube px/s | F entries | peak RSS MiB |\n");
      std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    }
    std::printf("| %s | %s | %zu | %zu (%zu) | %zu (%u) | %s | %s | %zu | %.2e | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f | %.3g | %zu | %.0f |\n",
                label.empty() ? scenePath.c_str() : label.c_str(), ctx->info().name.c_str(), mesh.triangles.size(),
                p.elements, p.refinedElements, p.hemicubes, o.hemicubeResolution, p.visibility.c_str(), p.solver.c_str(), p.iterations,
                p.residuals.empty() ? 0.0 : p.residuals.back(), p.secondsElements, p.secondsDirect,
                p.secondsFormFactors, p.secondsSolve, p.secondsTotal, cpu, p.hemicubePixelsPerSecond, p.formFactorEntries,
                peakRssMiB());
    if (printReport) {
      std::printf("\nprepareMesh %.2f s; solver %s; groups:", prep, p.solver.c_str());
      for (const auto& g : r.groups) std::printf(" %s (%.4g W)", g.name.c_str(), g.emittedPower);
      std::printf("\nresidual per iteration:");
      for (double x : p.residuals) std::printf(" %.3e", x);
      std::printf("\n");
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "bench-radiosity: %s\n", e.what());
    return e.kind() == radatlas::Error::Input ? 2 : 3;
  }
  return 0;
}
