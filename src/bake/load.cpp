// loadBake: a bake directory back into a RenderInput (scene.glb through io's glTF importer);
// renderInputFromBake: the same from memory.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "radatlas/io.h"
#include "radatlas/bake.h"

namespace radatlas {

namespace {

std::vector<glm::vec3> readVertexBin(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path + ": cannot open");
  uint32_t head[3] = {0, 0, 0};
  f.read(reinterpret_cast<char*>(head), 12);
  if (!f || head[0] != 0x58564152u) throw Error(path + ": not a radatlas vertex file (magic RAVX)");
  if (head[1] != 1) throw Error(path + ": unsupported vertex file version " + std::to_string(head[1]));
  if (head[2] > (1u << 28)) throw Error(path + ": vertex count " + std::to_string(head[2]) + " is absurd");
  std::vector<glm::vec3> v(head[2]);
  f.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size() * 12));
  if (!f) throw Error(path + ": truncated (" + std::to_string(head[2]) + " vertices announced)");
  return v;
}

}  // namespace

RenderInput loadBake(const std::string& directory) {
  namespace fs = std::filesystem;
  const fs::path dir(directory);
  const std::string jsonPath = (dir / "bake.json").string();
  if (!fs::is_directory(dir)) throw Error(directory + ": not a bake directory");
  std::ifstream jf(jsonPath);
  if (!jf) throw Error(jsonPath + ": missing (not a bake directory?)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(jf);
  } catch (const std::exception& e) {
    std::string m = e.what();
    if (auto nl = m.find('\n'); nl != std::string::npos) m.resize(nl);
    throw Error(jsonPath + ": invalid JSON: " + m);
  }
  if (!j.is_object() || j.value("format", "") != "radatlas-bake") throw Error(jsonPath + ": not a radatlas bake.json");
  if (j.value("formatVersion", 0) != 1) throw Error(jsonPath + ": unsupported formatVersion");

  RenderInput in;
  const std::string glb = (dir / j["files"].value("scene", "scene.glb")).string();
  in.scene = importScene(glb);
  for (size_t o = 0; o < in.scene.objects.size(); ++o) {
    Object& obj = in.scene.objects[o];
    if (obj.cornerLightmapUVs.empty() && !obj.triangles.empty())
      throw Error(glb + ": object " + std::to_string(o) + " has no TEXCOORD_1 (lightmap UVs) on every primitive");
    in.lightmapUVs.push_back(std::move(obj.cornerLightmapUVs));
    obj.cornerLightmapUVs.clear();
  }
  size_t vertices = 0;
  for (size_t o = 0; o < in.scene.objects.size(); ++o) {
    if (in.lightmapUVs[o].size() != 3 * in.scene.objects[o].triangles.size())
      throw Error(glb + ": object " + std::to_string(o) + " has " + std::to_string(in.lightmapUVs[o].size()) +
                  " lightmap UVs for " + std::to_string(in.scene.objects[o].triangles.size()) + " triangles");
    vertices += in.lightmapUVs[o].size();
  }
  if (j.contains("camera")) {
    const auto& c = j["camera"];
    try {
      Camera cam;
      auto v3 = [](const nlohmann::json& a) { return glm::vec3(a.at(0).get<float>(), a.at(1).get<float>(), a.at(2).get<float>()); };
      cam.eye = v3(c.at("eye"));
      cam.target = v3(c.at("target"));
      cam.up = v3(c.at("up"));
      cam.verticalFovDegrees = c.at("verticalFovDegrees").get<float>();
      in.scene.camera = cam;
    } catch (const std::exception&) {
      throw Error(jsonPath + ": camera must have eye, target, up (3 numbers each) and verticalFovDegrees");
    }
  }
  if (!j.contains("groups") || !j["groups"].is_array() || j["groups"].empty())
    throw Error(jsonPath + ": no light groups");
  for (const auto& g : j["groups"]) {
    if (!g.is_object() || !g.contains("name") || !g.contains("exr") || !g["exr"].is_string())
      throw Error(jsonPath + ": a group lacks name or exr");
    Lightmap lm = readLightmapExr((dir / g["exr"].get<std::string>()).string());
    lm.group = g["name"].get<std::string>();
    in.lightmaps.push_back(std::move(lm));
    std::vector<std::vector<glm::vec3>> perObject;
    if (g.contains("vertex") && g["vertex"].is_string()) {
      const std::string vp = (dir / g["vertex"].get<std::string>()).string();
      std::vector<glm::vec3> flat = readVertexBin(vp);
      if (flat.size() != vertices)
        throw Error(vp + ": " + std::to_string(flat.size()) + " vertices, scene.glb has " + std::to_string(vertices));
      size_t at = 0;
      for (size_t o = 0; o < in.scene.objects.size(); ++o) {
        perObject.emplace_back(flat.begin() + long(at), flat.begin() + long(at + in.lightmapUVs[o].size()));
        at += in.lightmapUVs[o].size();
      }
    }
    in.vertexColors.push_back(std::move(perObject));
  }
  return in;
}

RenderInput renderInputFromBake(const Scene& scene, const BakeResult& bake) {
  RenderInput in;
  in.scene = scene;
  in.lightmapUVs = bake.lightmapUVs;
  in.lightmaps = bake.lightmaps;
  in.vertexColors = bake.vertexValues;
  return in;
}

}  // namespace radatlas
