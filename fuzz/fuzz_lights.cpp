// libFuzzer target: the lights-file parser (loadLightsJson, docs/LIGHTS.md; run by tools/fuzz.sh).
// Success and radatlas::Error are both fine; anything else is a finding.
#include <cmath>
#include <cstdlib>
#include <string>

#include "radatlas/radiosity.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  radatlas::Scene scene;
  try {
    radatlas::loadLightsJson("fuzz.json", std::string(reinterpret_cast<const char*>(data), size), scene);
    // What the parser accepts, the bake relies on: finite, non-negative, normalised directions.
    for (const radatlas::Light& l : scene.lights) {
      if (!std::isfinite(l.intensity) || l.intensity < 0) std::abort();
      if (!(l.color.x >= 0 && l.color.y >= 0 && l.color.z >= 0)) std::abort();
      for (int k = 0; k < 3; ++k)
        if (!std::isfinite(l.position[k]) || !std::isfinite(l.direction[k])) std::abort();
      if (l.group.empty()) std::abort();
    }
    if (!(scene.sky.x >= 0 && scene.sky.y >= 0 && scene.sky.z >= 0)) std::abort();
  } catch (const radatlas::Error&) {
  }
  return 0;
}
