// Hemicube geometry (faces, pixel directions, fixed-point delta form factors) and the CPU
// visibility back end: Embree casts one ray per hemicube pixel, the same item semantics as the
// GPU item buffer.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "radiosity/internal.h"

namespace radatlas::rad {

HemicubeLayout::HemicubeLayout(uint32_t resolution) : R(resolution), width(resolution), height(3 * resolution) {
  if (R < 8 || R % 2 || R > 4096) throw Error("radiosity: hemicube resolution must be even, 8..4096");
  // Delta form factor of each pixel, integrated by 4x4 sub-samples, then normalised so the strip
  // sums to exactly 1 (the discretisation error of the total is removed; closure is exact).
  std::vector<double> w(pixels());
  const int S = 4;
  const double px = 2.0 / R;   // pixel size in face units, both directions (side faces: w in [0,1] over R/2 rows)
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x) {
      double sum = 0;
      for (int sy = 0; sy < S; ++sy)
        for (int sx = 0; sx < S; ++sx) {
          const double u = (x + (sx + 0.5) / S) * px - 1.0;
          if (y < R) {
            const double v = (y + (sy + 0.5) / S) * px - 1.0;
            const double q = u * u + v * v + 1.0;
            sum += 1.0 / (M_PI * q * q);
          } else {
            const uint32_t py = (y - R) % (R / 2);
            const double h = (py + (sy + 0.5) / S) * px;
            const double q = u * u + h * h + 1.0;
            sum += h / (M_PI * q * q);
          }
        }
      w[size_t(y) * width + x] = sum / (S * S) * px * px;
    }
  const double total = std::accumulate(w.begin(), w.end(), 0.0);
  dff.resize(pixels());
  std::vector<double> frac(pixels());
  uint64_t assigned = 0;
  for (size_t i = 0; i < pixels(); ++i) {
    const double f = w[i] / total * kFixedOne;
    dff[i] = uint32_t(std::floor(f));
    frac[i] = f - dff[i];
    assigned += dff[i];
  }
  // Largest remainders get the missing units, ties by index: the sum is exactly kFixedOne.
  std::vector<uint32_t> order(pixels());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return frac[a] > frac[b]; });
  for (uint64_t k = 0; assigned + k < kFixedOne; ++k) dff[order[k]] += 1;
}

Frame frameOf(const ElementSet& set, size_t i, float offset) {
  Frame f;
  f.n = set.normal[i];
  glm::vec3 e = set.corners[i][1] - set.corners[i][0];
  e -= glm::dot(e, f.n) * f.n;
  const float len = glm::length(e);
  if (!(len > 0)) e = std::abs(f.n.x) < 0.9f ? glm::cross(glm::vec3(1, 0, 0), f.n) : glm::cross(glm::vec3(0, 1, 0), f.n);
  f.t = glm::normalize(e);
  f.b = glm::cross(f.n, f.t);
  f.eye = set.centroid[i] + offset * f.n;
  return f;
}

namespace {
// Face axes: forward, right, up for the strip rows; shared by the ray and raster back ends.
void faceAxes(const Frame& f, int face, glm::vec3& forward, glm::vec3& right, glm::vec3& up) {
  switch (face) {
    case 0: forward = f.n; right = f.t; up = f.b; return;
    case 1: forward = f.t; break;
    case 2: forward = -f.t; break;
    case 3: forward = f.b; break;
    default: forward = -f.b; break;
  }
  right = glm::cross(f.n, forward);
  up = f.n;
}
}  // namespace

glm::vec3 pixelDirection(const Frame& f, const HemicubeLayout& L, uint32_t x, uint32_t y) {
  glm::vec3 fw, r, up;
  const float u = (float(x) + 0.5f) / float(L.R) * 2.0f - 1.0f;
  if (y < L.R) {
    faceAxes(f, 0, fw, r, up);
    const float v = (float(y) + 0.5f) / float(L.R) * 2.0f - 1.0f;
    return fw + u * r + v * up;
  }
  const uint32_t half = L.R / 2, s = (y - L.R) / half, py = (y - L.R) % half;
  faceAxes(f, 1 + int(s), fw, r, up);
  const float h = (float(py) + 0.5f) / float(half);
  return fw + u * r + h * up;
}

void hemicubeFaceAxes(const Frame& f, int face, glm::vec3& forward, glm::vec3& right, glm::vec3& up) {
  faceAxes(f, face, forward, right, up);
}

void FormFactorRows::append(const std::vector<std::pair<uint32_t, uint32_t>>& fixedEntries, uint32_t skyFixed) {
  for (const auto& [j, v] : fixedEntries) {
    col.push_back(j);
    value.push_back(float(double(v) / HemicubeLayout::kFixedOne));
  }
  rowStart.push_back(col.size());
  sky.push_back(float(double(skyFixed) / HemicubeLayout::kFixedOne));
}

FormFactorRows FormFactorRows::afterSplit(const std::vector<uint8_t>& split, const std::vector<uint32_t>& first,
                                          const FormFactorRows& fresh) const {
  FormFactorRows R;
  size_t nextFresh = 0;
  for (size_t i = 0; i < rows(); ++i) {
    if (split[i]) {
      for (uint32_t c = 0; c < 4; ++c, ++nextFresh) {
        for (uint64_t k = fresh.rowStart[nextFresh]; k < fresh.rowStart[nextFresh + 1]; ++k) {
          R.col.push_back(fresh.col[k]);
          R.value.push_back(fresh.value[k]);
        }
        R.rowStart.push_back(R.col.size());
        R.sky.push_back(fresh.sky[nextFresh]);
      }
    } else {
      for (uint64_t k = rowStart[i]; k < rowStart[i + 1]; ++k) {
        const uint32_t j = col[k];
        if (split[j]) {
          for (uint32_t c = 0; c < 4; ++c) {
            R.col.push_back(first[j] + c);
            R.value.push_back(value[k] * 0.25f);
          }
        } else {
          R.col.push_back(first[j]);
          R.value.push_back(value[k]);
        }
      }
      R.rowStart.push_back(R.col.size());
      R.sky.push_back(sky[i]);
    }
  }
  return R;
}

FormFactorRows hemicubeRowsCpu(const ElementSet& set, const RayScene& rays, const std::vector<uint32_t>& which,
                               const HemicubeParams& p) {
  const HemicubeLayout L(p.resolution);
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> rows(which.size());
  std::vector<uint32_t> sky(which.size(), 0);
  const size_t n = set.size();
  parallelFor(which.size(), p.threads, [&](size_t k) {
    thread_local std::vector<uint32_t> acc;
    thread_local std::vector<uint32_t> touched;
    thread_local std::vector<glm::vec3> dirs;
    thread_local std::vector<uint32_t> ids;
    if (acc.size() < n) acc.assign(n, 0);
    touched.clear();
    const uint32_t i = which[k];
    if (!(set.area[i] > 0)) return;   // a degenerate element sees nothing and is not lit
    const Frame f = frameOf(set, i, p.eyeOffset);
    dirs.resize(L.pixels());
    ids.resize(L.pixels());
    for (uint32_t y = 0; y < L.height; ++y)
      for (uint32_t x = 0; x < L.width; ++x) dirs[size_t(y) * L.width + x] = pixelDirection(f, L, x, y);
    rays.intersectMany(f.eye, dirs.data(), dirs.size(), p.nearPlane, p.farPlane, ids.data());
    uint32_t skyFixed = 0;
    for (size_t q = 0; q < L.pixels(); ++q) {
      const uint32_t id = ids[q];
      if (L.dff[q] == 0) continue;
      if (id == RayScene::kMiss) {
        skyFixed += L.dff[q];
      } else if (id < n && id != i) {
        if (acc[id] == 0) touched.push_back(id);
        acc[id] += L.dff[q];
      }
    }
    std::sort(touched.begin(), touched.end());
    auto& row = rows[k];
    row.reserve(touched.size());
    for (uint32_t j : touched) {
      row.emplace_back(j, acc[j]);
      acc[j] = 0;
    }
    sky[k] = skyFixed;
  });
  FormFactorRows out;
  for (size_t k = 0; k < which.size(); ++k) out.append(rows[k], sky[k]);
  return out;
}

}  // namespace radatlas::rad
