// The bake's peak-memory estimate, made before the atlas from what is known up front, and the
// refusal when it exceeds what the machine (or BakeOptions::memoryLimitBytes) allows.
//
// The model is a sum of parts whose sizes follow the code (bytes per texel of the gather's and the
// lightmaps' buffers, the splat's images) with two constants fitted to measured peaks (max RSS,
// docs/BENCHMARKS.md "Memory estimate"): what a process holds before any work (Vulkan on
// lavapipe, Embree, the libraries) and the bytes per prepared triangle that stay until the end
// (prepared mesh, atlas corners and charts, radiosity elements, the Embree BVHs of the radiosity
// and the gather, the GLB being written).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <unistd.h>

#include "radatlas/bake.h"

namespace radatlas {

namespace {

// Fitted: the Cornell box (32 triangles) at 1024^2 peaks at 187 MiB, of which the page's buffers
// are ~100 MiB; assembly_400k and assembly_1m at 4096^2 (461k and 1.05M triangles) differ by
// 1.09 GiB, ~1,980 bytes per triangle.
constexpr double kBaseBytes = 90e6;
constexpr double kBytesPerTriangle = 2000;
// Per texel of the page, whatever the groups: chart id, dilation seed, coverage (PageSplat), the
// gather's sample point (triangle + barycentrics, and the nearest distance while it is found),
// validity, visibility signature and lights seen (uint64), Ward's reach (float), lattice lists and flags.
constexpr double kTexelFixedBytes = 53;
// Per texel and light group: the splatted coarse indirect, the gather's direct and indirect, all
// float3, plus the lightmap's RGBA float levels (x 4/3 with the mip chain).
constexpr double kTexelGroupBytes = 36;
constexpr double kLevelBytes = 16;
// The GPU splat: RGBA32F colour, R32 chart id, R32F coverage and D32 depth images, and per group
// one RGBA32F read-back buffer, plus the chart and coverage read-backs.
constexpr double kSplatFixedBytes = 28 + 8;
constexpr double kSplatGroupBytes = 16;

std::string gib(double b) {
  char s[32];
  std::snprintf(s, sizeof s, "%.2f GiB", b / double(1ull << 30));
  return s;
}

// MemAvailable from /proc/meminfo (what can be allocated without swapping), else the physical
// pages sysconf reports free.
double hostAvailableBytes() {
  std::ifstream f("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (f >> key >> kb) {
    std::getline(f, unit);
    if (key == "MemAvailable:") return kb * 1024.0;
  }
  const long pages = sysconf(_SC_AVPHYS_PAGES), size = sysconf(_SC_PAGESIZE);
  return pages > 0 && size > 0 ? double(pages) * double(size) : 0.0;
}

}  // namespace

MemoryEstimate estimateBakeMemory(gpu::Context& gpu, const Scene& scene, const PreparedMesh& mesh,
                                  const BakeOptions& o) {
  // Texels of every page together (the gather holds all pages at once). Density mode: the surface
  // at texelsPerUnit^2, over a utilization of at least 0.5 (the atlas reaches 0.5-0.85), within
  // maxPages pages of maxResolution^2.
  double T = double(o.atlas.width) * double(o.atlas.height);
  if (T == 0) {
    double area = 0;
    for (const glm::uvec3& tr : mesh.triangles) {
      const glm::vec3 a = mesh.positions[tr.x], b = mesh.positions[tr.y], c = mesh.positions[tr.z];
      area += 0.5 * double(glm::length(glm::cross(b - a, c - a)));
    }
    const double side = double(o.atlas.maxResolution);
    T = std::min(double(std::max(1u, o.maxPages)) * side * side, area * o.atlas.texelsPerUnit * o.atlas.texelsPerUnit / 0.5);
  }
  // A scene with no light group still allocates one group's buffers in the splat.
  const double G = double(std::max<size_t>(1, lightGroups(scene).size()));
  const double tris = double(mesh.triangles.size());
  const double mip = o.lightmap.mipmaps ? 4.0 / 3.0 : 1.0;

  // Radiosity: at most elementBudget units, uniformBudgetShare of it when the element size is
  // derived and nothing refines (bakeScene's defaults), twice that when elements cut by geometry
  // are split; one row of at most min(units, hemicube pixels) 8-byte entries per unit.
  const RadiosityOptions& ro = o.radiosity;
  const bool capped = ro.maxElementSize <= 0 && ro.refinePasses == 0 && ro.shadowRefineLevels == 0;
  // Elements cut by geometry add at most as many units again (occluderRefineLevels).
  const double share = ro.uniformBudgetShare * (ro.occluderRefineLevels > 0 ? 2.0 : 1.0);
  const double units = std::max(1.0, capped ? std::clamp(double(ro.elementBudget) * share, 1.0, double(ro.elementBudget))
                                            : double(ro.elementBudget));
  const double pixels = 3.0 * double(ro.hemicubeResolution) * double(ro.hemicubeResolution);
  const double rows = units * std::min(units, pixels) * 8.0 + units * G * 16.0 * 6.0;

  const double persistent = kBaseBytes + tris * kBytesPerTriangle;
  const double gatherHost = T * (kTexelFixedBytes + G * (kTexelGroupBytes + kLevelBytes * mip));
  // The splat's read-backs on the host (PageSplat) while the device images exist.
  const double splatHost = T * (12.0 + 12.0 * G);
  const double splatDevice = T * (kSplatFixedBytes + kSplatGroupBytes * G);
  // GPU visibility: a batch of 64 dense rows over the elements plus the batch's pixel lists.
  const double elements = std::max(tris, units);
  const bool cpuDevice = gpu::deviceMemory(gpu).hostMemory;
  const double hemicubeDevice =
      ro.useGpuVisibility && !(ro.pickVisibilityByDevice && cpuDevice) ? 64.0 * (elements * 4.0 + pixels * 8.0) : 0.0;
  const double solverDevice = ro.useGpuSolver && !(ro.pickSolverByDevice && cpuDevice) ? rows : 0.0;

  MemoryEstimate m;
  const gpu::DeviceMemory dm = gpu::deviceMemory(gpu);
  m.deviceBytes = std::max({splatDevice, hemicubeDevice + solverDevice});
  m.hostBytes = persistent + std::max({gatherHost, splatHost + (dm.hostMemory ? splatDevice : 0.0), rows});
  // On a CPU device the device's allocations are already in the host peak above (the phase that
  // holds them is compared as a whole); a discrete GPU's are compared with its heap.
  m.estimatedBytes = m.hostBytes;
  m.availableBytes = o.memoryLimitBytes ? double(o.memoryLimitBytes) : hostAvailableBytes();
  m.deviceAvailableBytes = dm.hostMemory ? 0.0 : double(dm.heapBytes);
  const double page = std::max(gatherHost, splatHost + splatDevice);
  if (page >= tris * kBytesPerTriangle && page >= rows)
    m.largest = (o.atlas.width ? "the lightmap page: " + std::to_string(o.atlas.width) + "x" + std::to_string(o.atlas.height)
                               : "the lightmap pages: about " + std::to_string(size_t(T)))
                + " texels x " + std::to_string(size_t(G)) + " light group" + (G > 1 ? "s" : "") + ", " + gib(page) +
                (o.atlas.width ? " (lower BakeOptions::atlas.width/height" : " (lower BakeOptions::atlas.texelsPerUnit or BakeOptions::maxPages")
                + (G > 1 ? ", or merge light groups)" : ")");
  else if (rows > tris * kBytesPerTriangle)
    m.largest = "the form-factor rows: " + std::to_string(size_t(units)) + " units, " + gib(rows) +
                " (lower BakeOptions::radiosity.elementBudget or BakeOptions::radiosity.hemicubeResolution)";
  else
    m.largest = "the mesh: " + std::to_string(mesh.triangles.size()) + " triangles, " +
                gib(tris * kBytesPerTriangle) + " (simplify the mesh)";
  return m;
}

void checkBakeMemory(const MemoryEstimate& m) {
  const std::string limit =
      " (BakeOptions::memoryLimitBytes, 0 = MemAvailable)";
  if (m.availableBytes > 0 && m.estimatedBytes > m.availableBytes)
    throw Error("bake: estimated peak memory " + gib(m.estimatedBytes) + " exceeds the " + gib(m.availableBytes) +
                " available" + limit + "; most of it is " + m.largest);
  if (m.deviceAvailableBytes > 0 && m.deviceBytes > m.deviceAvailableBytes)
    throw Error("bake: estimated peak device memory " + gib(m.deviceBytes) + " exceeds the device's " +
                gib(m.deviceAvailableBytes) + " heap; most of it is " + m.largest);
}

}  // namespace radatlas
