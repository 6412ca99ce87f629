// loadBake: a bake directory back into a RenderInput (scene.glb through io's glTF importer);
// renderInputFromBake: the same from memory.
#include <cmath>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include <sys/stat.h>

#include <set>

#include "core/file.h"
#include "radatlas/io.h"
#include "radatlas/bake.h"

namespace radatlas {

namespace {

// vertex_<g>.bin: "RAVX", u32 version 1, u32 count, count float32 rgb. The count is checked
// against the file's size before anything is allocated.
std::vector<glm::vec3> readVertexBin(const std::string& path) {
  const std::string bytes = readRegularFile(path);
  uint32_t head[3] = {0, 0, 0};
  if (bytes.size() >= 12) std::memcpy(head, bytes.data(), 12);
  if (bytes.size() < 12 || head[0] != 0x58564152u) throw Error(path + ": not a radatlas vertex file (magic RAVX)");
  if (head[1] != 1) throw Error(path + ": unsupported vertex file version " + std::to_string(head[1]));
  if (bytes.size() != 12 + uint64_t(head[2]) * 12)
    throw Error(path + ": announces " + std::to_string(head[2]) + " vertices (" + std::to_string(12 + uint64_t(head[2]) * 12) +
                " bytes) but has " + std::to_string(bytes.size()) + " bytes");
  std::vector<glm::vec3> v(head[2]);
  if (!v.empty()) std::memcpy(v.data(), bytes.data() + 12, v.size() * 12);
  return v;
}

// A file named in bake.json at `key` (a JSON path, for messages): inside the bake directory
// unless allowOutsidePaths, and a regular file (OpenEXR would block on a FIFO).
std::string bakeFile(const std::string& jsonPath, const nlohmann::json& name, const std::string& key,
                     const BakeLoadOptions& options) {
  if (!name.is_string()) throw Error(jsonPath + ": " + key + " must be a string");
  const std::string path = resolveInside(jsonPath, name.get<std::string>(), key, options.allowOutsidePaths);
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw Error(jsonPath + ": " + key + ": " + path + ": no such file");
  if (!S_ISREG(st.st_mode)) throw Error(jsonPath + ": " + key + ": " + path + " is not a regular file");
  return path;
}

}  // namespace

RenderInput loadBake(const std::string& directory, const BakeLoadOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir(directory);
  const std::string jsonPath = (dir / "bake.json").string();
  if (!fs::is_directory(dir)) throw Error(directory + ": not a bake directory");
  if (!fs::exists(fs::symlink_status(jsonPath))) throw Error(jsonPath + ": missing (not a bake directory?)");
  const std::string text = readRegularFile(jsonPath);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    std::string m = e.what();
    if (auto nl = m.find('\n'); nl != std::string::npos) m.resize(nl);
    throw Error(jsonPath + ": invalid JSON: " + m);
  }
  if (!j.is_object() || j.value("format", "") != "radatlas-bake") throw Error(jsonPath + ": not a radatlas bake.json");
  if (j.value("formatVersion", 0) != 1) throw Error(jsonPath + ": unsupported formatVersion");

  RenderInput in;
  const nlohmann::json files = j.contains("files") && j["files"].is_object() ? j["files"] : nlohmann::json::object();
  const std::string glb = bakeFile(jsonPath, files.contains("scene") ? files["scene"] : nlohmann::json("scene.glb"),
                                   "files.scene", options);
  ImportOptions io;
  io.allowOutsidePaths = options.allowOutsidePaths;
  in.scene = importScene(glb, io);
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
  std::set<std::string> names;
  for (size_t gi = 0; gi < j["groups"].size(); ++gi) {
    const auto& g = j["groups"][gi];
    const std::string at = "groups[" + std::to_string(gi) + "]";
    if (!g.is_object() || !g.contains("name") || !g["name"].is_string() || !g.contains("exr") || !g["exr"].is_string())
      throw Error(jsonPath + ": " + at + " lacks name or exr");
    // Before any lightmap is read: a thousand copies of one group took a thousand lightmaps' memory.
    if (!names.insert(g["name"].get<std::string>()).second)
      throw Error(jsonPath + ": " + at + ": group '" + g["name"].get<std::string>() + "' is listed twice");
  }
  for (size_t gi = 0; gi < j["groups"].size(); ++gi) {
    const auto& g = j["groups"][gi];
    const std::string at = "groups[" + std::to_string(gi) + "]";
    Lightmap lm = readLightmapExr(bakeFile(jsonPath, g["exr"], at + ".exr", options));
    lm.group = g["name"].get<std::string>();
    in.lightmaps.push_back(std::move(lm));
    std::vector<std::vector<glm::vec3>> perObject;
    if (g.contains("vertex") && g["vertex"].is_string()) {
      const std::string vp = bakeFile(jsonPath, g["vertex"], at + ".vertex", options);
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
