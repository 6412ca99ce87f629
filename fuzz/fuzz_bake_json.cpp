// libFuzzer target: the bake-directory loader (loadBake, docs/LIGHTMAPS.md; run by tools/fuzz.sh)
// with the input as bake.json. The companion files it names by default (scene.glb with one
// lightmapped triangle, lightmap_default.exr, vertex_default.bin) are written once into a
// temporary directory, so inputs that keep the usual names reach the EXR, GLB and vertex readers,
// and inputs that name others exercise path confinement (nothing outside the directory may be
// read). Success and radatlas::Error are both fine; anything else is a finding.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "radatlas/bake.h"
#include "radatlas/export.h"
#include "radatlas/lightmap.h"

namespace {

std::filesystem::path gDirectory;

// Removed at exit, so that runs leave nothing in the temporary folder.
void removeDirectory() {
  std::error_code ec;
  std::filesystem::remove_all(gDirectory, ec);
}

std::string makeDirectory() {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("radatlas-fuzz-bake-" + std::to_string(::getpid()));
  fs::create_directories(d);
  gDirectory = d;
  std::atexit(removeDirectory);
  radatlas::Scene s;
  s.materials.push_back(radatlas::Material{});
  radatlas::Object o;
  o.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  o.triangles = {{0, 1, 2}};
  o.triangleMaterial = {0};
  o.cornerUVs = {{0.1f, 0.1f}, {0.9f, 0.1f}, {0.1f, 0.9f}};
  s.objects.push_back(o);
  const std::vector<std::vector<glm::vec2>> uvs = {o.cornerUVs};
  radatlas::ExportOptions eo;
  eo.lightmapUVs = &uvs;
  radatlas::writeGltf((d / "scene.glb").string(), s, eo);
  radatlas::Lightmap lm;
  lm.group = "default";
  lm.levels.push_back({4, 4, std::vector<glm::vec4>(16, glm::vec4(0.5f, 0.25f, 0.125f, 1.0f))});
  radatlas::writeLightmapExr((d / "lightmap_default.exr").string(), lm);
  const uint32_t head[3] = {0x58564152u, 1u, 3u};
  std::vector<char> bin(12 + 36, 0);
  std::memcpy(bin.data(), head, 12);
  std::ofstream((d / "vertex_default.bin").string(), std::ios::binary).write(bin.data(), std::streamsize(bin.size()));
  return d.string();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = makeDirectory();
  std::ofstream(dir + "/bake.json", std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  try {
    const radatlas::RenderInput in = radatlas::loadBake(dir);
    // What the loader accepts, the renderer relies on: UVs per triangle corner, a lightmap per
    // group with texels, vertex colours (when given) per corner.
    if (in.lightmapUVs.size() != in.scene.objects.size() || in.lightmaps.empty()) std::abort();
    for (size_t o = 0; o < in.scene.objects.size(); ++o)
      if (in.lightmapUVs[o].size() != 3 * in.scene.objects[o].triangles.size()) std::abort();
    for (const radatlas::Lightmap& lm : in.lightmaps)
      if (lm.levels.empty() || lm.levels[0].texels.size() != size_t(lm.levels[0].width) * lm.levels[0].height)
        std::abort();
    for (const auto& g : in.vertexColors)
      for (size_t o = 0; o < g.size(); ++o)
        if (g[o].size() != in.lightmapUVs[o].size()) std::abort();
  } catch (const radatlas::Error&) {
  }
  return 0;
}
