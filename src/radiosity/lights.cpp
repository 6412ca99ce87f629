// The lights file (JSON, docs/LIGHTS.md) and the list of light groups of a scene.
#include <algorithm>
#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "core/file.h"
#include "radatlas/radiosity.h"

namespace radatlas {

namespace {
using nlohmann::json;

// Beyond RadiosityOptions / GatherOptions::exactLights lights a point casts at most
// 2 * lightSamples shadow rays whatever the count (punctual.h), but still weighs every light
// without a ray (tens of ns each: 10,000 lights added ~1-5 s to the Cornell box at --res 64, ~5,300
// evaluated points, under load), so 65,536 lights cost a few ms per evaluated point, minutes for
// a 1024^2 lightmap, and the file itself some 6 MB of JSON. More than that wants a light
// hierarchy (a light tree), which radatlas does not have.
constexpr size_t kMaxLights = 65536;

[[noreturn]] void fail(const std::string& name, const std::string& where, const std::string& what) {
  throw Error(name + ": " + where + (where.empty() ? "" : ": ") + what);
}

glm::dvec3 dvec3Of(const std::string& name, const std::string& where, const json& j, const char* key) {
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    fail(name, where, std::string("'") + key + "' must be an array of 3 numbers");
  const glm::dvec3 r(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  // The float range too: a finite double past it would become an infinite float.
  if (!(std::abs(r.x) <= 3.4e38) || !(std::abs(r.y) <= 3.4e38) || !(std::abs(r.z) <= 3.4e38))
    fail(name, where, std::string("'") + key + "' is not finite");
  return r;
}

// Light values (intensity, power, colour, sky) are summed over the scene, multiplied by form
// factors and squared in residuals in 32-bit floats: 1e38 came out non-finite only after the solve.
// 1e15 leaves a factor of 1e23 for that (the sun is about 1e5 lux).
constexpr double kMaxLightValue = 1e15;

double lightValue(const std::string& name, const std::string& where, const char* key, double v) {
  if (v > kMaxLightValue) fail(name, where, std::string("'") + key + "' is beyond 1e15 (the solver's floats overflow)");
  return v;
}

glm::vec3 vec3Of(const std::string& name, const std::string& where, const json& j, const char* key) {
  return glm::vec3(dvec3Of(name, where, j, key));
}

double numberOf(const std::string& name, const std::string& where, const json& j, const char* key) {
  const json& v = j.at(key);
  if (!v.is_number()) fail(name, where, std::string("'") + key + "' must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(name, where, std::string("'") + key + "' is not finite");
  return d;
}

std::string stringOf(const std::string& name, const std::string& where, const json& j, const char* key) {
  const json& v = j.at(key);
  if (!v.is_string()) fail(name, where, std::string("'") + key + "' must be a string");
  return v.get<std::string>();
}

// Positions in the file are world positions; the scene's are less its origin.
Light parseLight(const std::string& name, const std::string& where, const json& j, const Scene& scene) {
  if (!j.is_object()) fail(name, where, "a light must be an object");
  static const std::set<std::string> known = {"type", "name", "position", "direction", "color", "intensity",
                                              "power", "innerConeDegrees", "outerConeDegrees", "range", "group"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key())) fail(name, where, "unknown key '" + it.key() + "'");
  if (!j.contains("type")) fail(name, where, "missing 'type' (point, spot or directional)");
  const std::string type = stringOf(name, where, j, "type");
  Light l;
  if (type == "point") l.type = Light::Type::Point;
  else if (type == "spot") l.type = Light::Type::Spot;
  else if (type == "directional") l.type = Light::Type::Directional;
  else fail(name, where, "unknown type '" + type + "' (point, spot or directional)");
  if (j.contains("name")) l.name = stringOf(name, where, j, "name");
  if (l.type != Light::Type::Directional) {
    if (!j.contains("position")) fail(name, where, "missing 'position'");
    l.position = scene.local(dvec3Of(name, where, j, "position"));
  } else if (j.contains("position")) {
    fail(name, where, "a directional light has no 'position'");
  }
  if (l.type != Light::Type::Point) {
    if (!j.contains("direction")) fail(name, where, "missing 'direction'");
    const glm::vec3 d = vec3Of(name, where, j, "direction");
    if (!(glm::length(d) > 0)) fail(name, where, "'direction' must not be zero");
    l.direction = glm::normalize(d);
  } else if (j.contains("direction")) {
    fail(name, where, "a point light has no 'direction'");
  }
  if (j.contains("color")) {
    l.color = vec3Of(name, where, j, "color");
    if (l.color.x < 0 || l.color.y < 0 || l.color.z < 0) fail(name, where, "'color' must not be negative");
    lightValue(name, where, "color", std::max({l.color.x, l.color.y, l.color.z}));
  }
  const bool hasI = j.contains("intensity"), hasP = j.contains("power");
  if (hasI && hasP) fail(name, where, "give 'intensity' or 'power', not both");
  if (!hasI && !hasP) fail(name, where, "missing 'intensity'");
  if (hasP) {
    if (l.type == Light::Type::Directional) fail(name, where, "a directional light takes 'intensity' (lux), not 'power'");
    const double p = numberOf(name, where, j, "power");
    if (p < 0) fail(name, where, "'power' must not be negative");
    lightValue(name, where, "power", p);
    l.intensity = float(p / (4.0 * M_PI));   // W -> W/sr, as glTF's KHR_lights_punctual does for spots too
  } else {
    const double i = numberOf(name, where, j, "intensity");
    if (i < 0) fail(name, where, "'intensity' must not be negative");
    lightValue(name, where, "intensity", i);
    l.intensity = float(i);
  }
  lightValue(name, where, "intensity' x 'color", double(l.intensity) * std::max({l.color.x, l.color.y, l.color.z}));
  if (l.type == Light::Type::Spot) {
    double inner = 0, outer = 45;
    if (j.contains("innerConeDegrees")) inner = numberOf(name, where, j, "innerConeDegrees");
    if (j.contains("outerConeDegrees")) outer = numberOf(name, where, j, "outerConeDegrees");
    if (!(outer > 0 && outer <= 90)) fail(name, where, "'outerConeDegrees' must be in (0, 90]");
    if (!(inner >= 0 && inner < outer)) fail(name, where, "'innerConeDegrees' must be in [0, outerConeDegrees)");
    l.innerConeAngle = float(inner * M_PI / 180.0);
    l.outerConeAngle = float(outer * M_PI / 180.0);
  } else if (j.contains("innerConeDegrees") || j.contains("outerConeDegrees")) {
    fail(name, where, "cone angles are for spot lights only");
  }
  if (j.contains("range")) {
    if (l.type == Light::Type::Directional) fail(name, where, "a directional light has no 'range'");
    const double r = numberOf(name, where, j, "range");
    if (r < 0) fail(name, where, "'range' must not be negative (0 = infinite)");
    l.range = float(r);
  }
  if (j.contains("group")) {
    l.group = stringOf(name, where, j, "group");
    if (l.group.empty()) fail(name, where, "'group' must not be empty");
  }
  return l;
}
}  // namespace

void loadLightsJson(const std::string& name, const std::string& text, Scene& scene) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    std::string msg = e.what();
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    fail(name, "", "invalid JSON (" + msg + ")");
  } catch (const json::out_of_range& e) {
    // A number beyond double (1e400): nlohmann names the token, not where it is.
    std::string msg = e.what();
    std::string where;
    const size_t q = msg.find('\'');
    if (q != std::string::npos && msg.size() > q + 2) {
      const std::string token = msg.substr(q + 1, msg.size() - q - 2);
      const size_t at = text.find(token);
      if (!token.empty() && at != std::string::npos)
        where = "line " + std::to_string(1 + std::count(text.begin(), text.begin() + ptrdiff_t(at), '\n'));
      fail(name, where, "number " + token + " out of range");
    }
    fail(name, where, "number out of range");
  } catch (const json::exception& e) {
    fail(name, "", std::string("invalid JSON (") + e.what() + ")");
  }
  const json* list = &doc;
  glm::vec3 sky = scene.sky;
  if (doc.is_object()) {
    for (auto it = doc.begin(); it != doc.end(); ++it)
      if (it.key() != "lights" && it.key() != "sky") fail(name, "", "unknown key '" + it.key() + "' (lights, sky)");
    if (doc.contains("sky")) {
      sky = vec3Of(name, "", doc, "sky");
      lightValue(name, "", "sky", std::max({sky.x, sky.y, sky.z}));
      if (sky.x < 0 || sky.y < 0 || sky.z < 0) fail(name, "", "'sky' must not be negative");
    }
    if (!doc.contains("lights")) {
      if (!doc.contains("sky")) fail(name, "", "missing 'lights'");
      scene.sky = sky;
      return;
    }
    list = &doc["lights"];
  }
  if (!list->is_array()) fail(name, "", "'lights' must be an array");
  if (list->size() > kMaxLights)
    fail(name, "", std::to_string(list->size()) + " lights, more than the " + std::to_string(kMaxLights) +
                       " supported (every light is weighed at every evaluated point; docs/LIGHTS.md)");
  std::vector<Light> lights;
  for (size_t i = 0; i < list->size(); ++i)
    lights.push_back(parseLight(name, "lights[" + std::to_string(i) + "]", (*list)[i], scene));
  scene.lights.insert(scene.lights.end(), lights.begin(), lights.end());
  scene.sky = sky;
}

void loadLightsFile(const std::string& path, Scene& scene) {
  loadLightsJson(path, readRegularFile(path), scene);  // regular files only: a FIFO never blocks
}

std::vector<std::string> lightGroups(const Scene& scene) {
  std::set<std::string> g;
  for (const Material& m : scene.materials)
    if (m.emission.x > 0 || m.emission.y > 0 || m.emission.z > 0) g.insert(m.lightGroup);
  for (const Light& l : scene.lights)
    if (l.intensity > 0 && (l.color.x > 0 || l.color.y > 0 || l.color.z > 0)) g.insert(l.group);
  if (scene.sky.x > 0 || scene.sky.y > 0 || scene.sky.z > 0) g.insert("sky");
  return {g.begin(), g.end()};
}

}  // namespace radatlas
