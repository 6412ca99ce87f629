// compare-reference: renders a bake directory from its camera and compares it with the
// independent path-traced reference (tools/reference) at the same surface points.
//
//   compare-reference BAKE_DIR [--scene SCENE] [--lights FILE] [--spp N] [--width W] [--height H]
//                     [--seed N] [--threads N] [--regions objects,parts,...] [--camera ...]
//                     [--heatmap FILE] [--images PREFIX] [--scale S] [--exposure E] [--json] [--report FILE]
//
// One ray per pixel centre from the camera (bake.json's, else radatlas::defaultCamera; the
// pinhole of render.h: eye, target, up, vertical field of view, square pixels). At its first hit:
//   bake      a = albedo * sum_g bilinear(lightmap_g level 0, lightmap UV)
//   reference b = albedo * E_ref / pi, E_ref by the path tracer at the same point
// i.e. the reflected radiance; emission (the material's L_e, the same number on both sides: the
// renderer adds it on both faces, the reference on the front only) is left out of every figure,
// else the Cornell light (17 W/(sr m^2), 100x the walls) would decide the RMSE alone; the
// --images PNGs include it. Albedo = Material::albedo; textures are ignored on both sides (the
// solver ignores them too). Whole-image relative RMSE over the covered pixels, per channel c and
// for luminance Y (Rec. 709):
//   rmse_c = sqrt(sum_pixels (a_c - b_c)^2) / sqrt(sum_pixels b_c^2)
// and the reference's own share of it, noise = sqrt(sum se_c^2) / sqrt(sum b_c^2) (se = each
// pixel's standard error); the noise-corrected value is sqrt(max(0, sum (a-b)^2 - sum se^2)) / ...
//
// Lights: bake.json does not store punctual lights or the sky, and scene.glb (what loadBake
// reads) carries geometry, albedo and emission only, all in light group "default". The lights,
// the sky and the materials' light groups (matched by material name) come from, in order:
// --scene SCENE (the scene file that was baked), else the built-in Cornell box when bake.json's
// source is builtin:cornell, else bake.json's source when that file exists; then --lights FILE
// (the lights file passed to `radatlas bake --lights`) is added. When the reference's light groups
// differ from the bake's, or a bake group carries more power than its emissive surfaces while
// the reference has no light or sky for it, the tool stops (exit 2) and says which option is
// missing: a comparison against a reference without the bake's lights would look valid and
// not be.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "radatlas/bake.h"
#include "radatlas/io.h"
#include "radatlas/radiosity.h"
#include "radatlas/render.h"
#include "reference/reference.h"

using namespace radatlas;
using ref::Estimate;

namespace {

constexpr double kPi = 3.14159265358979323846;

double luminance(const glm::dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

glm::vec3 bilinear(const LightmapLevel& L, glm::vec2 uv) {
  const float x = uv.x * float(L.width) - 0.5f, y = uv.y * float(L.height) - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float fx = x - fx0, fy = y - fy0;
  auto at = [&](int i, int j) {
    i = std::clamp(i, 0, int(L.width) - 1);
    j = std::clamp(j, 0, int(L.height) - 1);
    return glm::vec3(L.texels[size_t(j) * L.width + size_t(i)]);
  };
  const int i0 = int(fx0), j0 = int(fy0);
  return (1 - fy) * ((1 - fx) * at(i0, j0) + fx * at(i0 + 1, j0)) + fy * ((1 - fx) * at(i0, j0 + 1) + fx * at(i0 + 1, j0 + 1));
}

uint8_t srgb8(double v) {
  v = std::clamp(v, 0.0, 1.0);
  const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  return uint8_t(std::lround(s * 255.0));
}

// Diverging map for the signed relative difference d in [-1, 1]: blue (bake darker) - white -
// red (bake brighter).
glm::u8vec3 diverging(double d) {
  d = std::clamp(d, -1.0, 1.0);
  const double a = std::abs(d);
  if (d >= 0) return {255, uint8_t(std::lround(255 * (1 - a))), uint8_t(std::lround(255 * (1 - a)))};
  return {uint8_t(std::lround(255 * (1 - a))), uint8_t(std::lround(255 * (1 - a))), 255};
}

std::string axisLabel(const glm::vec3& n) {
  const glm::vec3 a = glm::abs(n);
  const int k = a.x >= a.y && a.x >= a.z ? 0 : a.y >= a.z ? 1 : 2;
  return std::string(n[k] >= 0 ? "+" : "-") + "xyz"[k];
}

std::string pct(double v) {
  if (!std::isfinite(v)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%+.2f%%", 100 * v);
  return b;
}

std::string fixed(double v, int digits = 4) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

Camera parseCamera(const std::string& s) {
  std::vector<float> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stof(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw Error("--camera: '" + item + "' is not a number");
    }
  }
  if (v.size() != 10) throw Error("--camera: want ex,ey,ez,tx,ty,tz,ux,uy,uz,fov (10 numbers)");
  Camera c;
  c.eye = {v[0], v[1], v[2]};
  c.target = {v[3], v[4], v[5]};
  c.up = {v[6], v[7], v[8]};
  c.verticalFovDegrees = v[9];
  return c;
}

struct Options {
  std::string bake, scene, lights, heatmap, images, report, regions = "objects,parts", camera;
  uint32_t spp = 256, width = 256, height = 256, minPixels = 16;
  uint64_t seed = 1;
  unsigned threads = 0;
  float scale = 0.2f, exposure = 1.0f;
  bool json = false;
};

int run(const Options& o) {
  namespace fs = std::filesystem;
  std::vector<std::string> regionModes;
  {
    std::stringstream ss(o.regions);
    std::string m;
    while (std::getline(ss, m, ',')) {
      if (m != "objects" && m != "materials" && m != "faces" && m != "parts")
        throw Error("--regions: '" + m + "' (a comma list of objects, materials, faces, parts)");
      regionModes.push_back(m);
    }
    if (regionModes.empty()) throw Error("--regions: empty");
  }
  if (o.width == 0 || o.height == 0 || o.width > 8192 || o.height > 8192) throw Error("--width/--height: 1..8192");
  if (o.spp == 0) throw Error("--spp: at least 1");
  if (!(o.scale > 0)) throw Error("--scale: must be > 0");

  RenderInput in = loadBake(o.bake);
  nlohmann::json bj;
  {
    std::ifstream f(fs::path(o.bake) / "bake.json");
    bj = nlohmann::json::parse(f);
  }
  const std::string source = bj.value("source", "");

  // Where lights, sky and light groups come from (see the file comment).
  Scene extra;
  std::string lightsFrom = "none";
  if (!o.scene.empty()) {
    extra = importScene(o.scene);
    lightsFrom = o.scene;
  } else if (source == "builtin:cornell") {
    extra = cornellBox();
    lightsFrom = "builtin:cornell";
  } else if (!source.empty() && fs::is_regular_file(source)) {
    extra = importScene(source);
    lightsFrom = source + " (bake.json source)";
  }
  if (!o.lights.empty()) {
    loadLightsFile(o.lights, extra);
    lightsFrom += " + " + o.lights;
  }
  Scene scene = in.scene;
  scene.lights = extra.lights;
  scene.sky = extra.sky;
  std::map<std::string, std::string> groupOf;
  for (const Material& m : extra.materials) groupOf[m.name] = m.lightGroup;
  for (Material& m : scene.materials)
    if (auto it = groupOf.find(m.name); it != groupOf.end()) m.lightGroup = it->second;

  // The groups must agree, or the comparison means nothing.
  std::vector<std::string> bakeGroups;
  for (const Lightmap& lm : in.lightmaps)
    if (lm.page == 0) bakeGroups.push_back(lm.group);  // every group has a page 0
  const std::vector<std::string> refGroups = ref::emittingGroups(scene);
  for (const std::string& g : bakeGroups)
    if (std::find(refGroups.begin(), refGroups.end(), g) == refGroups.end())
      throw Error(o.bake + ": light group '" + g + "' has no emitter, light or sky in the reference scene (lights from " +
                  lightsFrom + "): pass --scene (the scene file baked) and/or --lights (the lights file given to bake)");
  for (const std::string& g : refGroups)
    if (std::find(bakeGroups.begin(), bakeGroups.end(), g) == bakeGroups.end())
      throw Error(o.bake + ": the reference scene (lights from " + lightsFrom + ") has light group '" + g +
                  "', the bake does not: wrong --scene or --lights?");
  for (const auto& gj : bj["groups"]) {
    const std::string g = gj.value("name", "");
    const double baked = gj.value("emittedPower", 0.0);
    bool other = g == "sky" && (scene.sky.x > 0 || scene.sky.y > 0 || scene.sky.z > 0);
    for (const Light& l : scene.lights) other = other || l.group == g;
    if (other) continue;
    double emissive = 0;
    for (const Object& obj : scene.objects)
      for (size_t t = 0; t < obj.triangles.size(); ++t) {
        const Material& m = scene.materials[obj.triangleMaterial[t]];
        if (m.lightGroup != g) continue;
        const glm::dvec3 a(obj.positions[obj.triangles[t].x]), b(obj.positions[obj.triangles[t].y]),
            c(obj.positions[obj.triangles[t].z]);
        emissive += 0.5 * glm::length(glm::cross(b - a, c - a)) * kPi * (double(m.emission.x) + m.emission.y + m.emission.z) / 3;
      }
    if (baked > 1.01 * emissive + 1e-9)
      throw Error(o.bake + ": bake.json says group '" + g + "' emits " + fixed(baked, 6) + " W, its emissive surfaces only " +
                  fixed(emissive, 6) + " W and the reference has no light or sky in it (lights from " + lightsFrom +
                  "): pass --lights (the lights file given to bake) or --scene");
  }

  const Camera cam = !o.camera.empty() ? parseCamera(o.camera) : defaultCamera(in.scene);
  const glm::vec3 fwd = glm::normalize(cam.target - cam.eye);
  const glm::vec3 right = glm::normalize(glm::cross(fwd, cam.up));
  const glm::vec3 up = glm::cross(right, fwd);
  if (!std::isfinite(right.x) || !(cam.verticalFovDegrees > 0 && cam.verticalFovDegrees < 180))
    throw Error("camera: degenerate (eye = target, up parallel to the view, or fov outside (0,180))");
  const float th = std::tan(float(cam.verticalFovDegrees * kPi / 360.0)), tw = th * float(o.width) / float(o.height);

  const auto t0 = std::chrono::steady_clock::now();
  ref::ReferenceScene rs(scene);
  const size_t N = size_t(o.width) * o.height;
  std::vector<ref::Hit> hits(N);
  for (uint32_t j = 0; j < o.height; ++j)
    for (uint32_t i = 0; i < o.width; ++i) {
      const float x = (2.0f * (float(i) + 0.5f) / float(o.width) - 1.0f) * tw;
      const float y = (1.0f - 2.0f * (float(j) + 0.5f) / float(o.height)) * th;
      hits[size_t(j) * o.width + i] = rs.intersect(cam.eye, glm::normalize(fwd + x * right + y * up));
    }

  // Per group: the bake's radiance and the reference's.
  ref::ReferenceOptions ro;
  ro.samples = o.spp;
  ro.seed = o.seed;
  ro.threads = o.threads;
  std::vector<glm::dvec3> bakeTotal(N, glm::dvec3(0.0));
  std::vector<Estimate> refTotal(N);
  std::vector<glm::dvec3> emissionA(N, glm::dvec3(0.0)), emissionB(N, glm::dvec3(0.0));
  struct GroupFigures { std::string name; glm::dvec3 rmse; double rmseY; };
  std::vector<GroupFigures> perGroup;
  size_t covered = 0, back = 0;
  for (const ref::Hit& h : hits) {
    covered += h.hit;
    back += h.hit && !h.front;
  }
  if (covered == 0) throw Error("camera: no pixel sees the scene");
  auto rmseOf = [&](const std::vector<glm::dvec3>& a, const std::vector<Estimate>& b, glm::dvec3& rgb, double& Y,
                    glm::dvec3* noise, double* noiseY, double* correctedY) {
    glm::dvec3 d2(0.0), b2(0.0), se2(0.0);
    double dY = 0, bY = 0, seY = 0;
    for (size_t p = 0; p < N; ++p) {
      if (!hits[p].hit) continue;
      const glm::dvec3 d = a[p] - b[p].value;
      d2 += d * d;
      b2 += b[p].value * b[p].value;
      se2 += b[p].standardError * b[p].standardError;
      dY += luminance(d) * luminance(d);
      bY += luminance(b[p].value) * luminance(b[p].value);
      const glm::dvec3 s = b[p].standardError;   // luminance error, channels' errors taken as independent
      seY += 0.2126 * 0.2126 * s.x * s.x + 0.7152 * 0.7152 * s.y * s.y + 0.0722 * 0.0722 * s.z * s.z;
    }
    rgb = glm::sqrt(d2 / glm::max(b2, glm::dvec3(1e-300)));
    Y = std::sqrt(dY / std::max(bY, 1e-300));
    if (noise) *noise = glm::sqrt(se2 / glm::max(b2, glm::dvec3(1e-300)));
    if (noiseY) *noiseY = std::sqrt(seY / std::max(bY, 1e-300));
    if (correctedY) *correctedY = std::sqrt(std::max(0.0, dY - seY) / std::max(bY, 1e-300));
  };
  // A multi-page bake: each hit samples the lightmap of its triangle's page (loadBake checked that
  // every group has every page).
  std::map<std::pair<std::string, uint32_t>, const Lightmap*> onPage;
  for (const Lightmap& l : in.lightmaps) {
    if (l.levels.empty()) throw Error(o.bake + ": lightmap of group '" + l.group + "' has no level");
    onPage[{l.group, l.page}] = &l;
  }
  for (const Lightmap& lm : in.lightmaps) {
    if (lm.page != 0) continue;
    std::vector<glm::dvec3> a(N, glm::dvec3(0.0));
    for (size_t p = 0; p < N; ++p) {
      const ref::Hit& h = hits[p];
      if (!h.hit) continue;
      const Object& obj = scene.objects[h.object];
      const Material& m = scene.materials[obj.triangleMaterial[h.triangle]];
      const glm::vec2* uv = &in.lightmapUVs[h.object][3 * size_t(h.triangle)];
      const glm::vec2 luv = (1.0f - h.bary.x - h.bary.y) * uv[0] + h.bary.x * uv[1] + h.bary.y * uv[2];
      const uint32_t page = h.object < in.lightmapPages.size() && size_t(h.triangle) < in.lightmapPages[h.object].size()
                                ? in.lightmapPages[h.object][size_t(h.triangle)]
                                : 0u;
      const auto it = onPage.find({lm.group, page});
      if (it == onPage.end())
        throw Error(o.bake + ": no lightmap of group '" + lm.group + "' on page " + std::to_string(page));
      a[p] = glm::dvec3(m.albedo) * glm::dvec3(bilinear(it->second->levels[0], luv));
      if (m.lightGroup == lm.group) emissionA[p] += glm::dvec3(m.emission);   // the renderer adds it on both sides
    }
    ro.group = lm.group;
    std::vector<Estimate> b = rs.radiance(hits, ro);
    // The figures compare reflected light: emission is the same number on both sides (the
    // material's), and the Cornell light's 17 W/(sr m^2) would outweigh everything else.
    for (size_t p = 0; p < N; ++p) {
      if (!hits[p].hit) continue;
      const Material& m = scene.materials[scene.objects[hits[p].object].triangleMaterial[hits[p].triangle]];
      if (hits[p].front && m.lightGroup == lm.group) {
        b[p].value -= glm::dvec3(m.emission);
        emissionB[p] += glm::dvec3(m.emission);
      }
    }
    GroupFigures gf{lm.group, {}, 0};
    rmseOf(a, b, gf.rmse, gf.rmseY, nullptr, nullptr, nullptr);
    perGroup.push_back(gf);
    for (size_t p = 0; p < N; ++p) {
      bakeTotal[p] += a[p];
      refTotal[p] = ref::sumOf(refTotal[p], b[p]);
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  glm::dvec3 rmse, noise;
  double rmseY, noiseY, correctedY;
  rmseOf(bakeTotal, refTotal, rmse, rmseY, &noise, &noiseY, &correctedY);

  // Regions, for every mode asked.
  struct Region { std::string name; size_t pixels; glm::dvec3 bake; Estimate ref; glm::dvec3 rel, relSe; double worst; };
  struct RegionSet { std::string mode; std::vector<Region> regions; int worst = -1; };
  std::vector<RegionSet> regionSets;
  for (const std::string& mode : regionModes) {
    std::map<std::string, std::vector<size_t>> regionPixels;
    // parts: each face region cut in four at the centre of its visible points, along the two
    // world axes in its plane ("floor +y x< z<": the floor's pixels below the centre in x and z).
    std::map<std::string, std::pair<glm::vec3, glm::vec3>> faceBounds;
    if (mode == "parts")
      for (const ref::Hit& h : hits) {
        if (!h.hit) continue;
        const std::string face = scene.objects[h.object].name + " " + axisLabel(h.normal);
        auto [it, fresh] = faceBounds.try_emplace(face, h.position, h.position);
        it->second.first = glm::min(it->second.first, h.position);
        it->second.second = glm::max(it->second.second, h.position);
      }
    for (size_t p = 0; p < N; ++p) {
      const ref::Hit& h = hits[p];
      if (!h.hit) continue;
      const Object& obj = scene.objects[h.object];
      std::string name;
      if (mode == "materials") name = scene.materials[obj.triangleMaterial[h.triangle]].name;
      else if (mode == "faces" || mode == "parts") name = obj.name + " " + axisLabel(h.normal);
      else name = obj.name;
      if (mode == "parts") {
        const auto& [lo, hi] = faceBounds[name];
        const glm::vec3 c = 0.5f * (lo + hi);
        const int k = axisLabel(h.normal)[1] - 'x';
        for (int a = 0; a < 3; ++a)
          if (a != k) name += std::string(" ") + "xyz"[a] + (h.position[a] < c[a] ? "<" : ">");
      }
      regionPixels[name].push_back(p);
    }
    RegionSet set;
    set.mode = mode;
    for (const auto& [name, px] : regionPixels) {   // std::map: sorted by name
      Region r{name, px.size(), glm::dvec3(0.0), ref::meanOf(refTotal, px), {}, {}, 0};
      for (size_t p : px) r.bake += bakeTotal[p];
      r.bake /= double(px.size());
      for (int c = 0; c < 3; ++c) {
        r.rel[c] = r.ref.value[c] > 0 ? r.bake[c] / r.ref.value[c] - 1 : NAN;
        r.relSe[c] = r.ref.value[c] > 0 ? r.ref.standardError[c] / r.ref.value[c] : NAN;
        if (std::isfinite(r.rel[c])) r.worst = std::max(r.worst, std::abs(r.rel[c]));
      }
      if (r.pixels >= o.minPixels && (set.worst < 0 || r.worst > set.regions[size_t(set.worst)].worst))
        set.worst = int(set.regions.size());
      set.regions.push_back(r);
    }
    regionSets.push_back(std::move(set));
  }

  // Pictures.
  const std::string heatmap = !o.heatmap.empty() ? o.heatmap : (fs::path(o.bake) / "compare-heatmap.png").string();
  {
    std::vector<uint8_t> px(4 * N, 0);
    for (size_t p = 0; p < N; ++p) {
      if (!hits[p].hit) continue;
      const double b = luminance(refTotal[p].value), a = luminance(bakeTotal[p]);
      const double d = b > 0 ? (a - b) / b : (a > 0 ? 1.0 : 0.0);
      const glm::u8vec3 c = diverging(d / o.scale);
      px[4 * p] = c.x;
      px[4 * p + 1] = c.y;
      px[4 * p + 2] = c.z;
      px[4 * p + 3] = 255;
    }
    writePng(heatmap, o.width, o.height, px);
  }
  if (!o.images.empty()) {
    for (int which = 0; which < 2; ++which) {
      std::vector<uint8_t> px(4 * N, 0);
      for (size_t p = 0; p < N; ++p) {
        if (!hits[p].hit) continue;
        const glm::dvec3 v = (which == 0 ? bakeTotal[p] + emissionA[p] : refTotal[p].value + emissionB[p]) * double(o.exposure);
        px[4 * p] = srgb8(v.x);
        px[4 * p + 1] = srgb8(v.y);
        px[4 * p + 2] = srgb8(v.z);
        px[4 * p + 3] = 255;
      }
      writePng(o.images + (which == 0 ? "-bake.png" : "-reference.png"), o.width, o.height, px);
    }
  }

  // Per-pixel noise of the reference (median relative standard error of luminance).
  std::vector<double> relSe;
  for (size_t p = 0; p < N; ++p)
    if (hits[p].hit && luminance(refTotal[p].value) > 0)
      relSe.push_back(luminance(refTotal[p].standardError) / luminance(refTotal[p].value));
  std::sort(relSe.begin(), relSe.end());
  const double medianPixelSe = relSe.empty() ? 0 : relSe[relSe.size() / 2];

  if (o.json || !o.report.empty()) {
    nlohmann::ordered_json j;
    auto v3 = [](const glm::dvec3& v) { return nlohmann::ordered_json::array({v.x, v.y, v.z}); };
    j["bake"] = o.bake;
    j["source"] = source;
    j["lightsFrom"] = lightsFrom;
    j["width"] = o.width;
    j["height"] = o.height;
    j["spp"] = o.spp;
    j["seed"] = o.seed;
    j["coveredPixels"] = covered;
    j["backFacingPixels"] = back;
    j["rmse"] = {{"rgb", v3(rmse)}, {"luminance", rmseY}, {"referenceNoiseRgb", v3(noise)},
                 {"referenceNoiseLuminance", noiseY}, {"noiseCorrectedLuminance", correctedY}};
    j["medianPixelRelativeStandardError"] = medianPixelSe;
    nlohmann::ordered_json gs = nlohmann::ordered_json::array();
    for (const auto& g : perGroup) gs.push_back({{"name", g.name}, {"rmseRgb", v3(g.rmse)}, {"rmseLuminance", g.rmseY}});
    j["groups"] = gs;
    auto regionJson = [&](const Region& r) {
      nlohmann::ordered_json x = {{"name", r.name}, {"pixels", r.pixels}, {"bake", v3(r.bake)}, {"reference", v3(r.ref.value)},
                                  {"referenceStandardError", v3(r.ref.standardError)}, {"relative", v3(r.rel)},
                                  {"relativeStandardError", v3(r.relSe)}};
      x["worst"] = r.worst;
      return x;
    };
    // "regions" and "worstRegion": the first mode; "regionSets": every mode.
    nlohmann::ordered_json sets = nlohmann::ordered_json::array();
    for (const RegionSet& set : regionSets) {
      nlohmann::ordered_json rs_ = nlohmann::ordered_json::array();
      for (const Region& r : set.regions) rs_.push_back(regionJson(r));
      nlohmann::ordered_json x = {{"by", set.mode}, {"regions", rs_}};
      if (set.worst >= 0) x["worstRegion"] = regionJson(set.regions[size_t(set.worst)]);
      sets.push_back(x);
    }
    j["regions"] = sets[0]["regions"];
    j["regionsBy"] = regionSets[0].mode;
    if (sets[0].contains("worstRegion")) j["worstRegion"] = sets[0]["worstRegion"];
    j["regionSets"] = sets;
    j["heatmap"] = heatmap;
    j["heatmapScale"] = o.scale;
    j["seconds"] = seconds;
    const std::string text = j.dump(2) + "\n";
    if (!o.report.empty()) {
      const std::string tmp = o.report + ".tmp";
      std::ofstream f(tmp, std::ios::binary);
      f << text;
      f.close();
      if (!f || std::rename(tmp.c_str(), o.report.c_str()) != 0) throw Error(o.report + ": cannot write", Error::System);
    }
    if (o.json) {
      std::printf("%s", text.c_str());
      return 0;
    }
  }
  std::printf("compare-reference %s (source %s; lights from %s)\n", o.bake.c_str(), source.c_str(), lightsFrom.c_str());
  std::printf("%ux%u pixels, %zu covered (%zu see a back face), %u spp, seed %llu, reference %.1f s\n", o.width,
              o.height, covered, back, o.spp, (unsigned long long)o.seed, seconds);
  std::printf("whole-image relative RMSE: R %.2f%%  G %.2f%%  B %.2f%%  luminance %.2f%%\n", 100 * rmse.x, 100 * rmse.y,
              100 * rmse.z, 100 * rmseY);
  std::printf("  reference noise in it: luminance %.2f%% (RGB %.2f/%.2f/%.2f%%), noise-corrected luminance RMSE %.2f%%; "
              "median pixel standard error %.2f%%\n",
              100 * noiseY, 100 * noise.x, 100 * noise.y, 100 * noise.z, 100 * correctedY, 100 * medianPixelSe);
  if (perGroup.size() > 1)
    for (const auto& g : perGroup)
      std::printf("  group %s: RMSE R %.2f%% G %.2f%% B %.2f%% luminance %.2f%%\n", g.name.c_str(), 100 * g.rmse.x,
                  100 * g.rmse.y, 100 * g.rmse.z, 100 * g.rmseY);
  for (const RegionSet& set : regionSets) {
    std::printf("\n| region (%s) | pixels | bake RGB | reference RGB | diff R | diff G | diff B | ref s.e. R/G/B |\n",
                set.mode.c_str());
    std::printf("|---|---:|---|---|---:|---:|---:|---|\n");
    for (const Region& r : set.regions)
      std::printf("| %s | %zu | %s %s %s | %s %s %s | %s | %s | %s | %.2f/%.2f/%.2f%% |\n", r.name.c_str(), r.pixels,
                  fixed(r.bake.x).c_str(), fixed(r.bake.y).c_str(), fixed(r.bake.z).c_str(), fixed(r.ref.value.x).c_str(),
                  fixed(r.ref.value.y).c_str(), fixed(r.ref.value.z).c_str(), pct(r.rel.x).c_str(), pct(r.rel.y).c_str(),
                  pct(r.rel.z).c_str(), 100 * r.relSe.x, 100 * r.relSe.y, 100 * r.relSe.z);
    if (set.worst >= 0)
      std::printf("\nworst region (%s): %s, %.2f%% (largest |diff| of a channel; regions of at least %u pixels)\n",
                  set.mode.c_str(), set.regions[size_t(set.worst)].name.c_str(), 100 * set.regions[size_t(set.worst)].worst,
                  o.minPixels);
  }
  std::printf("heat map: %s (luminance (bake - reference) / reference, red +, blue -, saturated at +-%.0f%%)\n",
              heatmap.c_str(), 100 * o.scale);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"compare-reference: a bake against the independent path-traced reference (tools/reference)",
               "compare-reference"};
  Options o;
  app.add_option("BAKE_DIR", o.bake, "Bake directory (radatlas bake -o)")->required();
  app.add_option("--scene", o.scene, "The scene file that was baked: its lights, sky and material light groups");
  app.add_option("--lights", o.lights, "The lights file given to radatlas bake --lights");
  app.add_option("--spp", o.spp, "Reference paths per pixel")->capture_default_str();
  app.add_option("--width", o.width, "Image width")->capture_default_str();
  app.add_option("--height", o.height, "Image height")->capture_default_str();
  app.add_option("--seed", o.seed, "Reference seed (same seed, same bytes)")->capture_default_str();
  app.add_option("--threads", o.threads, "Threads (0 = all cores; the result does not depend on it)")->capture_default_str();
  app.add_option("--regions", o.regions,
                 "Region means: a comma list of objects, materials, faces (object + normal axis), parts (faces cut in four)")
      ->capture_default_str();
  app.add_option("--min-pixels", o.minPixels, "Smallest region that can be the worst")->capture_default_str();
  app.add_option("--camera", o.camera, "ex,ey,ez,tx,ty,tz,ux,uy,uz,fov instead of the bake's camera");
  app.add_option("--heatmap", o.heatmap, "Heat-map PNG (default BAKE_DIR/compare-heatmap.png)");
  app.add_option("--images", o.images, "Also write PREFIX-bake.png and PREFIX-reference.png");
  app.add_option("--scale", o.scale, "Relative difference at which the heat map saturates")->capture_default_str();
  app.add_option("--exposure", o.exposure, "Exposure of the --images PNGs")->capture_default_str();
  app.add_flag("--json", o.json, "JSON on stdout instead of the table");
  app.add_option("--report", o.report, "Also write the JSON to this file");
  try {
    app.parse(argc, argv);
    return run(o);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "compare-reference: %s (see --help)\n", e.what());
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "compare-reference: %s\n", e.what());
    return e.kind() == radatlas::Error::Input ? 2 : 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "compare-reference: %s\n", e.what());
    return 3;
  }
}
