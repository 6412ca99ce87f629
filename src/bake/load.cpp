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

RenderInput loadBakeDirectory(const std::string& directory, const std::string& jsonPath,
                              const BakeLoadOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir(directory);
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
      auto d3 = [](const nlohmann::json& a) { return glm::dvec3(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>()); };
      // World positions; the scene's (from scene.glb) are less its origin.
      cam.eye = in.scene.local(d3(c.at("eye")));
      cam.target = in.scene.local(d3(c.at("target")));
      cam.up = glm::vec3(d3(c.at("up")));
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
  // Which lightmap files to read: with "pages" (density mode) every page lists one per group,
  // else the groups' own "exr" is page 0, the only page. Checked whole before anything is read.
  struct LightmapFile {
    std::string group, path;
    uint32_t page;
  };
  std::vector<LightmapFile> lightmapFiles;
  uint32_t pageCount = 1;
  if (j.contains("pages")) {
    const auto& pages = j["pages"];
    if (!pages.is_array() || pages.empty()) throw Error(jsonPath + ": pages must be a non-empty array");
    pageCount = uint32_t(pages.size());
    std::set<std::pair<std::string, uint32_t>> seen;
    for (size_t p = 0; p < pages.size(); ++p) {
      const std::string at = "pages[" + std::to_string(p) + "]";
      const auto& pg = pages[p];
      if (!pg.is_object() || !pg.contains("index") || !pg["index"].is_number_unsigned() || pg["index"].get<uint64_t>() != p)
        throw Error(jsonPath + ": " + at + ".index must be " + std::to_string(p));
      if (!pg.contains("lightmaps") || !pg["lightmaps"].is_array() || pg["lightmaps"].size() != names.size())
        throw Error(jsonPath + ": " + at + ".lightmaps must list one lightmap per group (" + std::to_string(names.size()) + ")");
      for (size_t k = 0; k < pg["lightmaps"].size(); ++k) {
        const auto& e = pg["lightmaps"][k];
        const std::string ek = at + ".lightmaps[" + std::to_string(k) + "]";
        if (!e.is_object() || !e.contains("group") || !e["group"].is_string() || !e.contains("exr"))
          throw Error(jsonPath + ": " + ek + " lacks group or exr");
        const std::string group = e["group"].get<std::string>();
        if (!names.count(group)) throw Error(jsonPath + ": " + ek + ": group '" + group + "' is not in groups");
        if (!seen.insert({group, uint32_t(p)}).second)
          throw Error(jsonPath + ": " + ek + ": group '" + group + "' is listed twice on page " + std::to_string(p));
        lightmapFiles.push_back({group, bakeFile(jsonPath, e["exr"], ek + ".exr", options), uint32_t(p)});
      }
    }
  } else {
    for (size_t gi = 0; gi < j["groups"].size(); ++gi) {
      const auto& g = j["groups"][gi];
      lightmapFiles.push_back({g["name"].get<std::string>(),
                               bakeFile(jsonPath, g["exr"], "groups[" + std::to_string(gi) + "].exr", options), 0});
    }
  }
  // One file for two lightmaps would be read twice: as many reads as files in the directory.
  {
    std::set<std::string> paths;
    for (const LightmapFile& f : lightmapFiles)
      if (!paths.insert(f.path).second) throw Error(jsonPath + ": " + f.path + " is named for two lightmaps");
  }
  // The page of every triangle: "objects" lists scene.glb's nodes and their primitives in order.
  if (j.contains("objects")) {
    const auto& objs = j["objects"];
    if (!objs.is_array() || objs.size() != in.scene.objects.size())
      throw Error(jsonPath + ": objects must list scene.glb's " + std::to_string(in.scene.objects.size()) + " objects");
    in.lightmapPages.resize(objs.size());
    for (size_t o = 0; o < objs.size(); ++o) {
      const std::string at = "objects[" + std::to_string(o) + "]";
      if (!objs[o].is_object() || !objs[o].contains("primitives") || !objs[o]["primitives"].is_array())
        throw Error(jsonPath + ": " + at + " lacks primitives");
      std::vector<uint32_t>& tp = in.lightmapPages[o];
      const size_t n = in.scene.objects[o].triangles.size();
      for (const auto& prim : objs[o]["primitives"]) {
        if (!prim.is_object() || !prim.contains("page") || !prim["page"].is_number_unsigned() ||
            !prim.contains("triangles") || !prim["triangles"].is_number_unsigned())
          throw Error(jsonPath + ": " + at + ".primitives: each needs page and triangles (unsigned integers)");
        const uint64_t page = prim["page"].get<uint64_t>(), count = prim["triangles"].get<uint64_t>();
        if (page >= pageCount)
          throw Error(jsonPath + ": " + at + ": page " + std::to_string(page) + " of " + std::to_string(pageCount) + " pages");
        if (count > n - tp.size())
          throw Error(jsonPath + ": " + at + ": primitives hold more triangles than scene.glb's " + std::to_string(n));
        tp.insert(tp.end(), size_t(count), uint32_t(page));
      }
      if (tp.size() != n)
        throw Error(jsonPath + ": " + at + ": primitives hold " + std::to_string(tp.size()) + " triangles, scene.glb " +
                    std::to_string(n));
    }
  } else if (pageCount > 1) {
    throw Error(jsonPath + ": " + std::to_string(pageCount) + " pages but no objects (the page of each triangle)");
  }
  // Every page of every group is the atlas's size as bake.json says it: a lightmap from another
  // bake (a different size) would be sampled through these UVs into a wrong picture.
  uint32_t atlasW = 0, atlasH = 0;
  if (j.contains("atlas") && j["atlas"].is_object() && j["atlas"].contains("width") && j["atlas"].contains("height")) {
    atlasW = j["atlas"]["width"].get<uint32_t>();
    atlasH = j["atlas"]["height"].get<uint32_t>();
  }
  for (const LightmapFile& f : lightmapFiles) {
    Lightmap lm = readLightmapExr(f.path);
    const uint32_t w = lm.levels.empty() ? 0 : lm.levels[0].width, h = lm.levels.empty() ? 0 : lm.levels[0].height;
    if (atlasW == 0 && atlasH == 0) atlasW = w, atlasH = h;  // the first one then sets it
    if (w != atlasW || h != atlasH)
      throw Error(f.path + ": " + std::to_string(w) + "x" + std::to_string(h) + " texels, but the bake's atlas is " +
                  std::to_string(atlasW) + "x" + std::to_string(atlasH) + " (" + jsonPath + "): not this bake's lightmap");
    lm.group = f.group;
    lm.page = f.page;
    in.lightmaps.push_back(std::move(lm));
  }
  for (size_t gi = 0; gi < j["groups"].size(); ++gi) {
    const auto& g = j["groups"][gi];
    const std::string at = "groups[" + std::to_string(gi) + "]";
    std::vector<std::vector<glm::vec3>> perObject;
    if (g.contains("vertex") && g["vertex"].is_string()) {
      const std::string vp = bakeFile(jsonPath, g["vertex"], at + ".vertex", options);
      std::vector<glm::vec3> flat = readVertexBin(vp);
      for (size_t v = 0; v < flat.size(); ++v)
        if (!(flat[v].x >= 0 && flat[v].y >= 0 && flat[v].z >= 0 && flat[v].x <= 3.4e38f && flat[v].y <= 3.4e38f &&
              flat[v].z <= 3.4e38f))
          throw Error(vp + ": vertex " + std::to_string(v) + " has a negative or non-finite value");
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

}  // namespace

RenderInput loadBake(const std::string& directory, const BakeLoadOptions& options) {
  const std::string jsonPath = (std::filesystem::path(directory) / "bake.json").string();
  // A value of the wrong JSON type anywhere the checks above do not look first (an array where a
  // string belongs, ...) is the file's fault, named as such, never an internal error.
  try {
    return loadBakeDirectory(directory, jsonPath, options);
  } catch (const nlohmann::json::exception& e) {
    std::string m = e.what();
    if (auto nl = m.find('\n'); nl != std::string::npos) m.resize(nl);
    throw Error(jsonPath + ": a value of the wrong type or shape: " + m);
  }
}

RenderInput renderInputFromBake(const Scene& scene, const BakeResult& bake) {
  RenderInput in;
  in.scene = scene;
  in.lightmapUVs = bake.lightmapUVs;
  in.lightmaps = bake.lightmaps;
  if (bake.atlas.pages > 1) in.lightmapPages = bake.lightmapPages;
  in.vertexColors = bake.vertexValues;
  return in;
}

}  // namespace radatlas
