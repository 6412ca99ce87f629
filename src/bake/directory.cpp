// writeBakeDirectory: lightmaps, vertex colours, scene.glb (+ OBJ), bake.json and timings.
#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <cmath>
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "core/file.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "radatlas/bake.h"
#include "radatlas/export.h"

namespace radatlas {

std::vector<glm::vec3> vertexValuesInGltfOrder(const Scene& scene, const std::vector<std::vector<glm::vec3>>& values,
                                               const std::vector<std::vector<uint32_t>>* pages) {
  std::vector<glm::vec3> out;
  static const std::vector<uint32_t> kNoPages;
  for (size_t o = 0; o < scene.objects.size() && o < values.size(); ++o) {
    const Object& obj = scene.objects[o];
    if (obj.triangles.empty()) continue;
    for (uint32_t t : gltfTriangleOrder(obj, pages && o < pages->size() ? (*pages)[o] : kNoPages))
      for (int k = 0; k < 3; ++k) out.push_back(3 * size_t(t) + k < values[o].size() ? values[o][3 * t + k] : glm::vec3(0));
  }
  return out;
}

namespace {

ExportLightmap glbLightmap(const Lightmap& lm, bool mix) {
  // Normalised by its maximum, so that the 8-bit image clips nothing; MOZ_lightmap viewers compute
  // albedo * png * intensity / pi, so intensity = pi * max gives back albedo * rgb.
  float scale = lightmapMaxValue(lm);
  if (!(scale > 0.0f)) scale = 1.0f;
  ExportLightmap el;
  el.group = lm.group;
  el.mix = mix;
  el.page = lm.page;
  el.png = encodeLightmapPng(lm, 1.0f / scale);
  el.intensity = float(3.14159265358979323846 * double(scale));
  return el;
}

namespace fs = std::filesystem;

// A stem this long keeps "lightmap_<stem>.exr.tmp<pid>" within NAME_MAX (255 bytes).
constexpr size_t kMaxStem = 200;

// The directory a bake replaces: a symlink to a directory is followed (the link stays), and a
// trailing '/' does not count.
fs::path bakeTarget(const std::string& directory) {
  fs::path p = fs::path(directory).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  std::error_code ec;
  if (fs::is_symlink(p, ec)) {
    const fs::path to = fs::canonical(p, ec);
    if (!ec) p = to;
  }
  return p;
}

// Files in `d` other than those of a bake directory (docs/LIGHTMAPS.md), the first one found.
std::string foreignFile(const fs::path& d) {
  std::error_code ec;
  for (auto it = fs::directory_iterator(d, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string n = it->path().filename().string();
    const bool ours = n == "bake.json" || n == "bake-timings.json" || n == "scene.glb" || n == "scene.obj" ||
                      n == "scene.mtl" || n.rfind("lightmap_", 0) == 0 || n.rfind("vertex_", 0) == 0;
    if (!ours || !it->is_regular_file(ec)) return n;
  }
  return "";
}

// Swaps the finished temporary directory in for `target`: atomically with RENAME_EXCHANGE where
// the file system has it, else by two renames (the old bake is then briefly beside it).
void swapIn(const std::string& shown, const fs::path& tmp, const fs::path& target) {
  std::error_code ec;
  if (!fs::exists(target, ec)) {
    if (::rename(tmp.c_str(), target.c_str()) != 0)
      throw Error(shown + ": cannot move the new bake into place: " + std::strerror(errno), Error::System);
    return;
  }
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(tmp, ec);  // now the old bake
    return;
  }
  const fs::path old = tmp.string() + ".old";
  fs::remove_all(old, ec);
  if (::rename(target.c_str(), old.c_str()) != 0 || ::rename(tmp.c_str(), target.c_str()) != 0)
    throw Error(shown + ": cannot move the new bake into place: " + std::strerror(errno), Error::System);
  fs::remove_all(old, ec);
}

}  // namespace

// The files of a bake into `d`; `t` is when writing began (bake-timings.json).
static void writeFiles(const fs::path& d, const Scene& scene, const BakeResult& r, const BakeOptions& o,
                       Clock::time_point t);

std::string lightmapFileStem(const std::string& group, uint32_t page) {
  return page == 0 ? groupFileStem(group) : groupFileStem(group) + "_p" + std::to_string(page);
}

void checkBakeDirectory(const std::string& dir, const std::vector<std::string>& groups, uint32_t pages) {
  std::map<std::string, std::string> seen;
  for (const std::string& g : groups) {
    const std::string stem = groupFileStem(g);
    if (stem.size() > kMaxStem)
      throw Error(dir + ": light group '" + g.substr(0, 40) + "...' has a name of " + std::to_string(g.size()) +
                  " bytes; file names allow " + std::to_string(kMaxStem));
    if (seen.count(stem))
      throw Error(dir + ": light groups '" + seen[stem] + "' and '" + g + "' map to the same file name lightmap_" +
                  stem + ".exr");
    seen[stem] = g;
  }
  // Page p > 0 of group "a" is lightmap_a_p<p>: it collides with page 0 of a group whose stem is
  // "a_p<p>" (pages with digits only after the last "_p", so no other collision exists).
  for (const auto& [stem, g] : seen) {
    const size_t at = stem.rfind("_p");
    if (at == std::string::npos || at + 2 >= stem.size()) continue;
    const std::string digits = stem.substr(at + 2), base = stem.substr(0, at);
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits[0] == '0' || digits.size() > 9) continue;
    const auto other = seen.find(base);
    if (other == seen.end()) continue;
    if (pages == 0 || std::stoul(digits) < pages)
      throw Error(dir + ": light group '" + g + "' and page " + digits + " of light group '" + other->second +
                  "' map to the same file name lightmap_" + stem + ".exr" +
                  (pages == 0 ? " (a density-mode bake may fill several pages)" : ""));
  }
  const fs::path target = bakeTarget(dir);
  std::error_code ec;
  // The bake is written into a sibling folder and swapped in: the parent must exist and take
  // new entries. Said now rather than after the bake (an output in a folder that does not exist
  // is refused like any other; a typo must not make a tree of folders).
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(parent, ec))
    throw Error(dir + ": the folder " + parent.string() + " does not exist");
  if (::access(parent.c_str(), W_OK | X_OK) != 0)
    throw Error(dir + ": the folder " + parent.string() + " is not writable: " + std::strerror(errno), Error::System);
  const fs::file_status st = fs::symlink_status(target, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_directory(st)) throw Error(dir + ": exists and is not a directory; refusing to replace it");
  // The whole directory is replaced: only ever a bake directory, never one holding other files.
  const std::string other = foreignFile(target);
  if (!other.empty())
    throw Error(dir + ": holds '" + other + "', which is not a file of a bake directory; refusing to replace it "
                "(choose an empty or new directory)");
}

void writeBakeDirectory(const std::string& dir, const Scene& scene, const BakeResult& r, const BakeOptions& o) {
  const auto t = Clock::now();
  std::vector<std::string> groups;
  for (const Lightmap& lm : r.lightmaps)
    if (lm.page == 0) groups.push_back(lm.group);
  checkBakeDirectory(dir, groups, std::max(1u, r.atlas.pages));
  // The new bake goes into a sibling temporary directory that replaces the old one as a whole at
  // the end: after a kill the directory holds the complete old bake or the complete new one, and
  // no file of a group the new bake does not have.
  const fs::path target = bakeTarget(dir);
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  // Built by append: GCC 12 warns falsely (-Wrestrict) on "." + std::string(...).
  std::string tmpName(1, '.');
  tmpName.append(target.filename().string()).append(".tmp").append(std::to_string(::getpid()));
  const fs::path tmp = parent / tmpName;
  fs::remove_all(tmp, ec);
  if (!fs::create_directory(tmp, ec))
    throw Error(dir + ": cannot create a directory beside it (" + tmp.string() + "): " + ec.message(), Error::System);
  const TemporaryGuard guard(tmp.string(), true);
  try {
    writeFiles(tmp, scene, r, o, t);
    swapIn(dir, tmp, target);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

static void writeFiles(const fs::path& d, const Scene& input, const BakeResult& r, const BakeOptions& o,
                       Clock::time_point t) {
  // Reversed faces that prepareMesh turned over are written turned over, with every per-corner
  // value (lightmap UVs, vertex values) kept at its corner.
  const std::vector<std::vector<uint32_t>> turned = turnedInputTriangles(r.mesh);
  Scene scene = input;
  turnInputTriangles(scene, turned);
  std::vector<std::vector<glm::vec2>> lightmapUVs = r.lightmapUVs;
  turnInputCorners(lightmapUVs, turned);
  ExportOptions eo;
  eo.lightmapUVs = &lightmapUVs;
  // One page: no page list, so that the GLB is the one a one-page bake always wrote.
  const uint32_t pages = std::max(1u, r.atlas.pages);
  const std::vector<std::vector<uint32_t>>* lightmapPages = pages > 1 ? &r.lightmapPages : nullptr;
  eo.lightmapPages = lightmapPages;
  // Per lightmap three independent encodings (the EXR, the exposed PNG, the GLB's normalised
  // PNG), each a few seconds at 4096^2: run side by side, each writing its own file or slot, so
  // the bytes do not depend on the order.
  eo.lightmaps.resize(r.lightmaps.size());
  parallelFor(3 * r.lightmaps.size(), 0, [&](size_t k) {
    const Lightmap& lm = r.lightmaps[k / 3];
    const std::string stem = lightmapFileStem(lm.group, lm.page);
    if (k % 3 == 0) {
      writeLightmapExr((d / ("lightmap_" + stem + ".exr")).string(), lm);
    } else if (k % 3 == 1) {
      const std::vector<uint8_t> png = encodeLightmapPng(lm, o.exposure);
      writeFileAtomic((d / ("lightmap_" + stem + ".png")).string(), png.data(), png.size());
    } else {
      eo.lightmaps[k / 3] = glbLightmap(lm, false);
    }
  });
  // Groups in RadiosityResult order: page 0's lightmaps (r.vertexValues has the same order).
  std::vector<std::string> groups;
  for (const Lightmap& lm : r.lightmaps)
    if (lm.page == 0) groups.push_back(lm.group);
  for (size_t g = 0; g < groups.size(); ++g) {
    const std::string stem = groupFileStem(groups[g]);
    // vertex_<g>.bin: "RAVX", u32 version 1, u32 vertex count, then float32 rgb per vertex of
    // scene.glb (little-endian), in the GLB's vertex order (which follows the pages' primitives).
    std::vector<glm::vec3> vv;
    if (g < r.vertexValues.size()) {
      std::vector<std::vector<glm::vec3>> values = r.vertexValues[g];
      turnInputCorners(values, turned);
      vv = vertexValuesInGltfOrder(scene, values, lightmapPages);
    }
    std::vector<uint8_t> bin(12 + vv.size() * 12);
    const uint32_t head[3] = {0x58564152u /* "RAVX" */, 1u, uint32_t(vv.size())};
    std::memcpy(bin.data(), head, 12);
    if (!vv.empty()) std::memcpy(bin.data() + 12, vv.data(), vv.size() * 12);
    writeFileAtomic((d / ("vertex_" + stem + ".bin")).string(), bin.data(), bin.size());
  }
  // With several groups MOZ_lightmap shows their mix at weight 1 (what `radatlas render` shows by
  // default); each group stays reachable through the materials' extras.radatlas.lightmaps.
  if (groups.size() > 1)
    for (uint32_t p = 0; p < pages; ++p) {
      std::vector<Lightmap> page;
      for (const Lightmap& lm : r.lightmaps)
        if (lm.page == p) page.push_back(lm);
      eo.lightmaps.push_back(glbLightmap(mixLightmaps(page), true));
    }
  writeGltf((d / "scene.glb").string(), scene, eo);  // (TEXCOORD_0 = lightmap UVs where none: writeGltf)
  if (o.writeObj) writeObj((d / "scene.obj").string(), scene, eo);
  const std::string js = bakeJson(scene, r, o);
  writeFileAtomic((d / "bake.json").string(), js.data(), js.size());

  nlohmann::ordered_json tj;
  const RadiosityReport& rr = r.radiosity.report;
  const AtlasReport& a = r.atlas.report;
  tj["seconds"] = {{"prepare", r.timings.prepare}, {"atlas", r.timings.atlas},   {"radiosity", r.timings.radiosity},
                   {"lightmap", r.timings.lightmap}, {"write", since(t)}, {"total", r.timings.total + since(t)}};
  tj["lightmap"] = {{"splat", r.lightmapReport.secondsSplat}, {"gather", r.lightmapReport.secondsGather}};
  tj["atlas"] = {{"charts", a.secondsCharts}, {"param", a.secondsParam}, {"validate", a.secondsValidate},
                 {"pack", a.secondsPack}, {"total", a.secondsTotal}};
  tj["radiosity"] = {{"elements", rr.secondsElements}, {"formFactors", rr.secondsFormFactors},
                     {"solve", rr.secondsSolve},       {"direct", rr.secondsDirect},
                     {"total", rr.secondsTotal},       {"hemicubePixelsPerSecond", rr.hemicubePixelsPerSecond}};
  tj["memory"] = {{"estimatedBytes", std::llround(r.memory.estimatedBytes)},
                  {"availableBytes", std::llround(r.memory.availableBytes)},
                  {"deviceAvailableBytes", std::llround(r.memory.deviceAvailableBytes)}};
  const std::string ts = tj.dump(2) + "\n";
  writeFileAtomic((d / "bake-timings.json").string(), ts.data(), ts.size());
}

}  // namespace radatlas
