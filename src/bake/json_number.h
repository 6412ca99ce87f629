// Floats in bake.json: rounded to 6 significant digits, so that the file is stable text.
#pragma once
#include <cmath>

namespace radatlas {

inline double r6(double v) {
  if (!std::isfinite(v) || v == 0) return 0;
  double m = std::pow(10.0, 5 - std::floor(std::log10(std::abs(v))));
  return std::round(v * m) / m;
}

}  // namespace radatlas
