// bake_example: import a scene (or take the built-in Cornell box), bake it, write a bake directory.
//   bake_example [SCENE] -o OUTDIR [--res N]
// The whole pipeline through the bake layer (docs/API.md); errors are radatlas::Error.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <radatlas/radatlas.h>

int main(int argc, char** argv) {
  std::string scenePath, out;
  uint32_t res = 256;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-o" && i + 1 < argc) out = argv[++i];
    else if (a == "--res" && i + 1 < argc) res = uint32_t(std::strtoul(argv[++i], nullptr, 10));
    else scenePath = a;
  }
  if (out.empty()) {
    std::fprintf(stderr, "usage: bake_example [SCENE] -o OUTDIR [--res N]\n");
    return 2;
  }
  try {
    // Import (or the built-in scene). Scene::warnings lists what the importer tolerated.
    radatlas::Scene scene = scenePath.empty() ? radatlas::cornellBox() : radatlas::importScene(scenePath);
    for (const std::string& w : scene.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());

    // One GPU context for the whole run, passed down to every stage (nothing global).
    std::shared_ptr<radatlas::gpu::Context> gpu = radatlas::gpu::createContext();

    radatlas::BakeOptions options;
    options.atlas.width = options.atlas.height = res;  // one lightmap page of res x res texels
    options.radiosity.elementTexels = 16;              // coarse elements: a quick bake
    const radatlas::BakeResult bake = radatlas::bakeScene(*gpu, scene, options);
    radatlas::writeBakeDirectory(out, scene, bake, options);

    std::printf("%s: %zu triangles, %zu charts, %zu elements, %zu light group(s) -> %s on %s\n",
                scene.source.c_str(), scene.triangleCount(), bake.atlas.charts.size(),
                bake.radiosity.elements.size(), bake.lightmaps.size(), out.c_str(),
                radatlas::gpu::deviceName(*gpu).c_str());
    return 0;
  } catch (const radatlas::Error& e) {
    // Input: bad file or options; System: GPU or I/O failure.
    std::fprintf(stderr, "error: %s\n", e.what());
    return e.kind() == radatlas::Error::Input ? 2 : 3;
  }
}
