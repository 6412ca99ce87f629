// `radatlas info FILE`: what is in a scene file, counted exactly (see MeshInfo in mesh.h).
#include <cstdio>

#include "cli/cli.h"

namespace radatlas::cli {

namespace {
struct Row { const char* key; const char* label; size_t value; };
}

void registerInfo(CLI::App& app, Globals& g) {
  CLI::App* cmd = app.add_subcommand("info", "Describe a mesh or scene file (or the built-in Cornell box)");
  auto* file = new std::string;  // lives as long as the app (CLI11 binds by reference)
  auto* weld = new double(PrepareOptions{}.weldTolerance);
  cmd->add_option("FILE", *file, "OBJ, PLY, OFF, STL, glTF or GLB file; omitted or 'cornell' = built-in scene")->check(nonEmptyPath());
  cmd->add_option("--weld", *weld, "Weld tolerance, relative to the bounding-box diagonal")
      ->check(numberIn(0.0, 0.1));
  addInputFlags(cmd, g);
  cmd->callback([&g, file, weld] {
    ProgressPrinter progress(g);
    auto cb = progress.callback();
    report(cb, "import", 0.0);
    Scene scene = loadScene(*file, g);
    report(cb, "import", 1.0);
    PrepareOptions po;
    po.weldTolerance = *weld;
    report(cb, "analyse", 0.0);
    MeshInfo info = analyzeScene(scene, po);
    report(cb, "analyse", 1.0);
    progress.finish();
    const Row rows[] = {
        {"objects", "objects", info.objects},
        {"triangles", "triangles", info.triangles},
        {"vertices", "vertices", info.vertices},
        {"welded_vertices", "welded vertices", info.weldedVertices},
        {"polygons_triangulated", "polygons triangulated", info.polygonsTriangulated},
        {"materials", "materials", info.materials},
        {"emissive_materials", "emissive materials", info.emissiveMaterials},
        {"lights", "lights", info.lights},
        {"components", "connected components", info.components},
        {"boundary_loops", "boundary loops", info.boundaryLoops},
        {"nonmanifold_edges", "non-manifold edges", info.nonManifoldEdges},
        {"nonmanifold_vertices", "non-manifold vertices", info.nonManifoldVertices},
        {"inconsistent_edges", "inconsistently oriented edges", info.inconsistentEdges},
        {"reoriented_triangles", "reversed triangles turned over", info.reorientedTriangles},
        {"inside_out_parts_turned", "inside-out parts turned over", info.insideOutTurnedParts},
        {"inside_out_parts", "closed parts wound inwards", info.insideOutParts},
        {"backward_sheets_turned", "backward sheets turned", info.backwardSheetsTurnedParts},
        {"degenerate_triangles", "degenerate triangles", info.degenerateTriangles},
        {"duplicate_triangles", "duplicate triangles", info.duplicateTriangles},
        {"t_junctions", "T-junctions", info.tJunctions},
    };
    std::string source = scene.source.empty() ? *file : scene.source;
    // World bounds: the analysis sees positions less Scene::origin.
    const glm::dvec3 lo = scene.world(info.boundsMin), hi = scene.world(info.boundsMax);
    if (g.json) {
      nlohmann::json j;
      j["file"] = source;
      for (const Row& r : rows) j[r.key] = r.value;
      j["bounds"] = {{"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}};
      j["origin"] = {scene.origin.x, scene.origin.y, scene.origin.z};
      if (scene.unit.empty()) j["unit"] = nullptr;  // OBJ, PLY, OFF, STL: the file does not say
      else j["unit"] = scene.unit;
      j["warnings"] = scene.warnings;
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    std::string out = source + "\n";
    char line[256];
    for (const Row& r : rows) {
      std::snprintf(line, sizeof line, "  %-30s %zu\n", r.label, r.value);
      out += line;
    }
    // Six digits as ever; far from 0 (an origin), enough for the model's own size to show.
    const std::string unit = scene.unit.empty() ? "(scene units; the file does not say which)" : scene.unit;
    if (scene.origin != glm::dvec3(0.0))
      std::snprintf(line, sizeof line, "  %-30s (%.12g, %.12g, %.12g) .. (%.12g, %.12g, %.12g) %s\n", "bounding box", lo.x,
                    lo.y, lo.z, hi.x, hi.y, hi.z, unit.c_str());
    else
      std::snprintf(line, sizeof line, "  %-30s (%g, %g, %g) .. (%g, %g, %g) %s\n", "bounding box", lo.x, lo.y, lo.z,
                    hi.x, hi.y, hi.z, unit.c_str());
    out += line;
    if (scene.origin != glm::dvec3(0.0)) {
      std::snprintf(line, sizeof line, "  %-30s (%.17g, %.17g, %.17g): positions are kept relative to it\n", "origin",
                    scene.origin.x, scene.origin.y, scene.origin.z);
      out += line;
    }
    for (const std::string& w : scene.warnings) out += "  warning: " + w + "\n";
    print(g, out);
  });
}

}  // namespace radatlas::cli
