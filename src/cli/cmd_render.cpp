// `radatlas render BAKE_OR_SCENE -o image.png`: the Vulkan preview of a bake directory (or of a
// scene baked on the fly with default options).
#include <cmath>
#include <cstdio>
#include <cctype>
#include <filesystem>
#include <sstream>

#include "cli/cli.h"
#include "core/file.h"

namespace radatlas::cli {

namespace {

struct RenderArgs {
  std::string input, out, camera, size = "512x512", weights, mode = "lightmap", res = "256";
  float exposure = 1.0f, elementTexels = 16.0f;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

double number(const std::string& what, const std::string& s) {
  double v = 0;
  size_t used = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::out_of_range&) {
    throw Error(what + ": '" + s + "' is out of the float range (+-3.4e38)");
  } catch (const std::exception&) {
    throw Error(what + ": '" + s + "' is not a number");
  }
  if (used != s.size()) throw Error(what + ": '" + s + "' is not a number");
  if (!(std::abs(v) <= 3.4e38)) throw Error(what + ": '" + s + "' is out of the float range (+-3.4e38)");
  return v;
}

// A file of a bake directory (docs/LIGHTMAPS.md): render reads these, so -o must not be one.
bool isBakeFileName(const std::string& name) {
  return name == "bake.json" || name.rfind("scene.", 0) == 0 || name.rfind("lightmap_", 0) == 0 ||
         name.rfind("vertex_", 0) == 0;
}

}  // namespace

void registerRender(CLI::App& app, Globals& g) {
  CLI::App* cmd = app.add_subcommand("render", "Render a bake directory (or a scene, baked first) to PNG");
  auto* a = new RenderArgs;
  cmd->add_option("BAKE_OR_SCENE", a->input, "Bake directory (from radatlas bake), or a scene file / 'cornell'")
      ->required()
      ->check(nonEmptyPath());
  cmd->add_option("-o,--output", a->out, "PNG file to write")->required()->check(nonEmptyPath());
  cmd->add_option("--camera", a->camera, "eye,target,up,fov: 10 numbers (x,y,z x3, vertical fov in degrees)");
  cmd->add_option("--size", a->size, "Image size WxH")->capture_default_str();
  cmd->add_option("--weights", a->weights, "Light group weights: group=w,... (missing groups: 1)");
  cmd->add_option("--exposure", a->exposure, "Multiplies radiance before sRGB encoding")->capture_default_str();
  cmd->add_option("--mode", a->mode, "lightmap or vertex")->check(CLI::IsMember({"lightmap", "vertex"}))
      ->capture_default_str();
  CLI::Option* resOpt =
      cmd->add_option("--res", a->res, "When given a scene: lightmap size of the quick bake")->capture_default_str();
  CLI::Option* elementOpt =
      cmd->add_option("--element-texels", a->elementTexels, "When given a scene: radiosity element size in texels")
          ->check(numberIn(0.25, 1024.0))
          ->capture_default_str();
  addInputFlags(cmd, g);
  cmd->callback([&g, a, resOpt, elementOpt] {
    RenderOptions o;
    o.exposure = a->exposure;
    if (!std::isfinite(o.exposure) || o.exposure < 0) throw Error("--exposure must be finite and >= 0");
    o.mode = a->mode == "vertex" ? RenderOptions::Mode::Vertex : RenderOptions::Mode::Lightmap;
    {
      auto x = a->size.find('x');
      if (x == std::string::npos) throw Error("--size: '" + a->size + "' is not WxH");
      float w = float(number("--size", a->size.substr(0, x))), h = float(number("--size", a->size.substr(x + 1)));
      if (w < 1 || h < 1 || w > 16384 || h > 16384 || w != std::floor(w) || h != std::floor(h))
        throw Error("--size: " + a->size + " must be whole numbers in 1..16384");
      o.width = uint32_t(w);
      o.height = uint32_t(h);
    }
    if (!a->weights.empty())
      for (const std::string& item : split(a->weights, ',')) {
        auto eq = item.rfind('=');
        if (eq == std::string::npos || eq == 0) throw Error("--weights: '" + item + "' is not group=weight");
        const std::string group = item.substr(0, eq);
        for (const auto& [seen, w] : o.weights)
          if (seen == group) throw Error("--weights: group '" + group + "' is given twice");
        o.weights.emplace_back(group, float(number("--weights", item.substr(eq + 1))));
      }

    outputTarget(a->out);  // a device, FIFO or directory at -o: refused before the work
    // The image is a PNG whatever its name: a name that says otherwise is refused, not written.
    {
      std::string ext = std::filesystem::path(a->out).extension().string();
      for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
      if (ext != ".png") throw Error("-o: " + a->out + ": render writes PNG images; name the file .png");
    }
    const bool bakeDir = std::filesystem::is_directory(a->input);
    if (bakeDir && (resOpt->count() > 0 || elementOpt->count() > 0))
      throw Error(std::string(resOpt->count() ? "--res" : "--element-texels") +
                  " sets the quick bake of a scene; " + a->input + " is a bake directory, rendered as it was baked");
    if (bakeDir) {
      // The files of the bake are the inputs (compared by inode: links to them count too).
      std::vector<std::string> inputs;
      std::error_code ec;
      for (auto it = std::filesystem::directory_iterator(a->input, ec); !ec && it != std::filesystem::directory_iterator();
           it.increment(ec))
        if (isBakeFileName(it->path().filename().string())) inputs.push_back(it->path().string());
      refuseOutputsOverInputs(inputs, {{"-o", a->out}});
    }
    ProgressPrinter progress(g);
    auto cb = progress.callback();
    auto gpu = makeGpu(g);
    RenderInput in;
    if (bakeDir) {
      report(cb, "load", 0.0);
      BakeLoadOptions lo;
      lo.allowOutsidePaths = g.allowOutsidePaths;
      in = loadBake(a->input, lo);
      report(cb, "load", 1.0);
    } else {
      Scene scene = loadScene(a->input, g);
      refuseOutputsOverInputs(sceneInputs(scene), {{"-o", a->out}});
      BakeOptions bo;
      // As bake --res (the one resolution parser): one group of 8192^2 float texels is 1 GiB.
      parseResolution("--res", a->res, 16, 8192, bo.atlas.width, bo.atlas.height);
      bo.radiosity.elementTexels = a->elementTexels;
      BakeResult b = bakeScene(*gpu, scene, bo, cb);
      in = renderInputFromBake(scene, b);
    }
    o.camera = defaultCamera(in.scene);
    if (!a->camera.empty()) {
      std::vector<std::string> v = split(a->camera, ',');
      if (v.size() != 10) throw Error("--camera: expected 10 numbers eye,target,up,fov, got " + std::to_string(v.size()));
      double f[10];
      for (int i = 0; i < 10; ++i) f[i] = number("--camera", v[i]);
      // Eye and target are world positions; the scene's are less its origin (Scene::origin).
      o.camera.eye = in.scene.local({f[0], f[1], f[2]});
      o.camera.target = in.scene.local({f[3], f[4], f[5]});
      o.camera.up = glm::vec3(f[6], f[7], f[8]);
      o.camera.verticalFovDegrees = float(f[9]);
    }
    report(cb, "render", 0.0);
    std::vector<uint8_t> px = renderPreview(*gpu, in, o);
    report(cb, "render", 1.0);
    writePng(a->out, o.width, o.height, px);
    progress.finish();
    if (g.json) {
      nlohmann::ordered_json j;
      j["output"] = a->out;
      j["width"] = o.width;
      j["height"] = o.height;
      j["mode"] = a->mode;
      const glm::dvec3 eye = in.scene.world(o.camera.eye), target = in.scene.world(o.camera.target);
      j["camera"] = {{"eye", {eye.x, eye.y, eye.z}},
                     {"target", {target.x, target.y, target.z}},
                     {"up", {o.camera.up.x, o.camera.up.y, o.camera.up.z}},
                     {"verticalFovDegrees", o.camera.verticalFovDegrees}};
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    print(g, "wrote " + a->out + " (" + std::to_string(o.width) + "x" + std::to_string(o.height) + ", " + a->mode + ")\n");
  });
}

}  // namespace radatlas::cli
