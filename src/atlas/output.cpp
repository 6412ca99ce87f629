// Outputs of an atlas besides its UVs: lightmap UVs of input triangles, the JSON report and the
// debug pictures.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "core/png.h"

#include "core/file.h"
#include "atlas/build.h"
#include "atlas/chart.h"
#include "radatlas/atlas.h"

namespace radatlas {

namespace {

uint32_t colourOf(uint32_t chart) {
  const uint64_t h = atlas::mix64(chart * 0x9E3779B97F4A7C15ull + 17);
  // Bright, distinct colours: each channel in [64, 255].
  const uint32_t r = 64 + (h & 0xFF) * 191 / 255, g = 64 + ((h >> 8) & 0xFF) * 191 / 255, b = 64 + ((h >> 16) & 0xFF) * 191 / 255;
  return r | (g << 8) | (b << 16) | 0xFF000000u;
}

/// The largest odd divisor of n (n > 0).
uint32_t oddPart(uint32_t n) { return n >> std::countr_zero(n); }

/// The texel corner nearest to `uv` whose normalised coordinates are exact in float: k / n is a
/// float whose product with n is k again only when n's odd part divides k (k / n = j / 2^e). At
/// a power-of-two size every corner qualifies; at 2145 only 0 and 2145. A corner that is off by
/// one float ulp (2145: 2e-5 texel) lies inside a texel square, touches it, and makes a conflict
/// with the chart there.
glm::vec2 exactCorner(glm::vec2 uv, const Atlas& atlas) {
  glm::vec2 out;
  for (int a = 0; a < 2; ++a) {
    const uint32_t n = std::max(a ? atlas.height : atlas.width, 1u), step = oddPart(n);
    const double k = std::clamp(std::round(double(uv[a]) * n / step), 0.0, double(n / step)) * step;
    out[a] = float(k / n);
  }
  return out;
}

}  // namespace

namespace {

// inputLightmapUVs and inputLightmapPages: one walk, so that a triangle's page is always the page
// of the chart its UVs came from. `pages` may be null.
std::vector<std::vector<glm::vec2>> inputLightmap(const Scene& scene, const PreparedMesh& mesh, const Atlas& atlas,
                                                  std::vector<std::vector<uint32_t>>* pages) {
  std::vector<std::vector<glm::vec2>> out(scene.objects.size());
  if (pages) pages->assign(scene.objects.size(), {});
  auto pageOfPrepared = [&](uint32_t t) { return t < atlas.trianglePage.size() ? atlas.trianglePage[t] : 0u; };
  // Input corner k of kept triangle t is its prepared corner preparedCorner(t, k) (never the
  // nearest by position: welding can move a point past another corner); a duplicate's corners
  // are those of its twin that duplicateCorners gives.
  auto keptCorners = [&](uint32_t t, glm::vec2* uv) {
    for (int k = 0; k < 3; ++k) uv[k] = atlas.cornerUV[3 * t + atlas::preparedCorner(mesh, t, k)];
  };
  // Prepared vertices sorted by position, and one corner of each, for removed triangles.
  std::vector<uint32_t> byPos(mesh.positions.size());
  std::iota(byPos.begin(), byPos.end(), 0u);
  auto less = [](const glm::vec3& a, const glm::vec3& b) {
    return a.x < b.x || (a.x == b.x && (a.y < b.y || (a.y == b.y && a.z < b.z)));
  };
  std::sort(byPos.begin(), byPos.end(), [&](uint32_t a, uint32_t b) {
    return less(mesh.positions[a], mesh.positions[b]) || (mesh.positions[a] == mesh.positions[b] && a < b);
  });
  std::vector<uint32_t> vertexCorner(mesh.positions.size(), ~0u);
  for (size_t t = mesh.triangles.size(); t-- > 0;)
    for (int k = 0; k < 3; ++k) vertexCorner[mesh.triangles[t][k]] = uint32_t(3 * t + k);
  auto pointAt = [&](const glm::vec3& p) {
    auto it = std::lower_bound(byPos.begin(), byPos.end(), p,
                               [&](uint32_t v, const glm::vec3& q) { return less(mesh.positions[v], q); });
    for (; it != byPos.end() && mesh.positions[*it] == p; ++it)
      if (vertexCorner[*it] != ~0u && vertexCorner[*it] < atlas.cornerUV.size()) return atlas.cornerUV[vertexCorner[*it]];
    return glm::vec2(0.0f);
  };
  // The page of the corner pointAt(p) takes (0 when it takes none).
  auto pageAt = [&](const glm::vec3& p) {
    auto it = std::lower_bound(byPos.begin(), byPos.end(), p,
                               [&](uint32_t v, const glm::vec3& q) { return less(mesh.positions[v], q); });
    for (; it != byPos.end() && mesh.positions[*it] == p; ++it)
      if (vertexCorner[*it] != ~0u && vertexCorner[*it] < atlas.cornerUV.size()) return pageOfPrepared(vertexCorner[*it] / 3);
    return 0u;
  };
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const Object& obj = scene.objects[o];
    std::vector<glm::vec2>& uv = out[o];
    uv.assign(obj.triangles.size() * 3, glm::vec2(0.0f));
    std::vector<uint32_t> noPages;
    std::vector<uint32_t>& page = pages ? (*pages)[o] : noPages;
    if (pages) page.assign(obj.triangles.size(), 0);
    auto setPage = [&](size_t i, uint32_t p) {
      if (pages) page[i] = p;
    };
    for (size_t i = 0; i < obj.triangles.size(); ++i) {
      const int32_t code = o < mesh.sourceToPrepared.size() && i < mesh.sourceToPrepared[o].size()
                               ? mesh.sourceToPrepared[o][i]
                               : std::numeric_limits<int32_t>::min();
      if (code >= 0 && size_t(code) < mesh.triangles.size() && atlas.cornerUV.size() >= 3 * mesh.triangles.size()) {
        keptCorners(uint32_t(code), &uv[3 * i]);
        setPage(i, pageOfPrepared(uint32_t(code)));
        continue;
      }
      if (code < 0 && code != std::numeric_limits<int32_t>::min() && size_t(-1 - code) < mesh.removed.size()) {
        const size_t ri = size_t(-1 - code);
        const RemovedTriangle& r = mesh.removed[ri];
        if (ri < atlas.removedHasChart.size() && atlas.removedHasChart[ri] && 3 * ri + 2 < atlas.removedUV.size()) {
          for (int k = 0; k < 3; ++k) uv[3 * i + k] = atlas.removedUV[3 * ri + k];
          setPage(i, ri < atlas.removedPage.size() ? atlas.removedPage[ri] : 0u);
          continue;
        }
        int corner[3];
        if (r.reason == RemovalReason::Duplicate && r.twin < mesh.triangles.size() &&
            atlas.cornerUV.size() >= 3 * mesh.triangles.size() && atlas::duplicateCorners(scene, mesh, r, corner)) {
          for (int k = 0; k < 3; ++k) uv[3 * i + k] = atlas.cornerUV[3 * r.twin + corner[k]];
          setPage(i, pageOfPrepared(r.twin));
          continue;
        }
      }
      // A removed zero-area triangle: one point (no area, so it covers no texel centre), on a
      // texel corner so that it touches no texel either, near a chart vertex at its position
      // when one matches exactly, else at the page origin.
      const glm::vec2 point = exactCorner(pointAt(obj.positions[obj.triangles[i].x]), atlas);
      uv[3 * i] = uv[3 * i + 1] = uv[3 * i + 2] = point;
      setPage(i, pageAt(obj.positions[obj.triangles[i].x]));
    }
  }
  return out;
}

}  // namespace

std::vector<std::vector<glm::vec2>> inputLightmapUVs(const Scene& scene, const PreparedMesh& mesh, const Atlas& atlas) {
  return inputLightmap(scene, mesh, atlas, nullptr);
}

std::vector<std::vector<uint32_t>> inputLightmapPages(const Scene& scene, const PreparedMesh& mesh, const Atlas& atlas) {
  std::vector<std::vector<uint32_t>> pages;
  inputLightmap(scene, mesh, atlas, &pages);
  return pages;
}

namespace {

// A JSON string literal: quotes, backslashes and control characters escaped (page choices and
// warnings hold option names and numbers today, but a file name may one day reach them).
std::string jsonString(const std::string& v) {
  std::string s = "\"";
  for (const char c : v) {
    if (c == '"' || c == '\\') {
      s += '\\';
      s += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", unsigned(static_cast<unsigned char>(c)));
      s += b;
    } else {
      s += c;
    }
  }
  return s + "\"";
}

}  // namespace

std::string atlasReportJson(const Atlas& atlas) {
  const AtlasReport& r = atlas.report;
  std::string s = "{";
  auto num = [&](const char* k, double v, bool last = false) {
    char b[96];
    std::snprintf(b, sizeof b, "\"%s\": %.9g%s", k, std::isfinite(v) ? v : 0.0, last ? "" : ", ");
    s += b;
  };
  num("width", atlas.width);
  num("height", atlas.height);
  num("pages", atlas.pages);
  num("triangles", double(atlas.triangleChart.size()));
  num("initial_charts", double(r.initialCharts));
  num("charts", double(r.charts));
  s += "\"splits\": {";
  num("overlap", double(r.splitsOverlap));
  num("distortion", double(r.splitsDistortion));
  num("fill", double(r.splitsFill));
  num("closed", double(r.splitsClosed));
  num("size", double(r.splitsSize));
  num("pack", double(r.splitsPack), true);
  s += "}, ";
  num("merges", double(r.chartMerges));
  s += std::string("\"unmerged_kept\": ") + (r.unmergedKept ? "true" : "false") + ", ";
  num("utilization", r.utilization);
  num("overlap_texels", double(r.overlapTexels));
  num("fold_repacks", double(r.foldRepacks));
  num("l2_stretch", r.l2Stretch);
  num("linf_stretch", r.linfStretch);
  num("texels_per_unit", r.texelsPerUnit);
  s += "\"seconds\": {";
  num("charts", r.secondsCharts);
  num("parameterise", r.secondsParam);
  num("validate", r.secondsValidate);
  num("pack", r.secondsPack);
  num("total", r.secondsTotal, true);
  s += "}, ";
  num("removed_charts", double(r.removedCharts));
  // Degenerate zero-area triangles: on a chart's edge (part of that chart), or a lone point (a
  // chart without a texel centre to an evaluator: none of its edges is a kept triangle's).
  s += "\"zero_area\": {";
  num("on_chart_edges", double(r.zeroAreaOnEdges));
  num("footprints", double(r.zeroAreaFootprints));
  num("points", double(r.zeroAreaPoints), true);
  s += "}, ";
  s += "\"page_choice\": " + jsonString(r.pageChoice) + ", ";
  s += "\"warnings\": [";
  for (size_t i = 0; i < r.warnings.size(); ++i) s += (i ? ", " : "") + jsonString(r.warnings[i]);
  s += "], ";
  s += "\"min_chart_texels\": {";
  num("shifted", double(r.shiftedCharts));
  num("grown", double(r.grownCharts));
  num("under_minimum", double(r.chartsUnderMinimum));
  num("without_centre", double(r.chartsWithoutCentre), true);
  s += "}, ";
  s += std::string("\"validation\": \"") + (r.validatedOnGpu ? "gpu" : "cpu") + "\", ";
  s += std::string("\"eighth_turns\": ") + (r.eighthTurns ? "true" : "false") + ", ";
  s += std::string("\"tubes_along\": ") + (r.tubesAlong ? "true" : "false") + ", ";
  num("validation_submits", double(r.validationSubmits), true);
  s += "}";
  return s;
}

std::vector<std::vector<uint8_t>> atlasDebugImages(const PreparedMesh& mesh, const Atlas& atlas) {
  const uint32_t W = atlas.width, H = atlas.height;
  std::vector<std::vector<uint8_t>> pages(atlas.pages);
  for (auto& p : pages) {
    p.assign(size_t(W) * H * 4, 0);
    for (size_t i = 0; i < size_t(W) * H; ++i) p[4 * i] = p[4 * i + 1] = p[4 * i + 2] = 24, p[4 * i + 3] = 255;
  }
  const size_t nt = std::min(mesh.triangles.size(), atlas.triangleChart.size());
  for (size_t t = 0; t < nt && 3 * t + 2 < atlas.cornerUV.size(); ++t) {
    const uint32_t page = atlas.trianglePage[t];
    if (page >= pages.size()) continue;
    std::vector<uint8_t>& img = pages[page];
    const uint32_t col = colourOf(atlas.triangleChart[t]);
    glm::dvec2 q[3];
    for (int k = 0; k < 3; ++k) q[k] = glm::dvec2(atlas.cornerUV[3 * t + k]) * glm::dvec2(W, H);
    double area = (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[1].y - q[0].y) * (q[2].x - q[0].x);
    if (area == 0) continue;
    const double sgn = area > 0 ? 1 : -1;
    const int x0 = std::max(0, int(std::floor(std::min({q[0].x, q[1].x, q[2].x}))));
    const int x1 = std::min(int(W) - 1, int(std::ceil(std::max({q[0].x, q[1].x, q[2].x}))));
    const int y0 = std::max(0, int(std::floor(std::min({q[0].y, q[1].y, q[2].y}))));
    const int y1 = std::min(int(H) - 1, int(std::ceil(std::max({q[0].y, q[1].y, q[2].y}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const glm::dvec2 c(x + 0.5, y + 0.5);
        bool inside = true;
        for (int k = 0; k < 3 && inside; ++k) {
          const glm::dvec2 a = q[k], b = q[(k + 1) % 3];
          inside = sgn * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)) >= 0;
        }
        if (!inside) continue;
        // Row 0 of the image is v = 1 (the top), as image viewers show it.
        uint8_t* px = &img[(size_t(H - 1 - y) * W + x) * 4];
        px[0] = col & 0xFF, px[1] = (col >> 8) & 0xFF, px[2] = (col >> 16) & 0xFF, px[3] = 255;
      }
  }
  return pages;
}

std::vector<std::string> writeAtlasDebugPngs(const std::string& path, const PreparedMesh& mesh, const Atlas& atlas) {
  const std::vector<std::vector<uint8_t>> pages = atlasDebugImages(mesh, atlas);
  std::vector<std::string> written;
  for (size_t p = 0; p < pages.size(); ++p) {
    std::string name = path;
    if (p > 0) {
      const size_t dot = path.find_last_of('.'), slash = path.find_last_of('/');
      const size_t at = dot != std::string::npos && (slash == std::string::npos || dot > slash) ? dot : path.size();
      name = path.substr(0, at) + "-" + std::to_string(p) + path.substr(at);
    }
    // Encoded in memory, written by the output rules (core/file.h): no partial file, targets
    // that are not regular files refused, write errors named.
    const std::vector<uint8_t> png = encodePngRgba(pages[p].data(), atlas.width, atlas.height);
    if (png.empty()) throw Error(name + ": cannot encode PNG", Error::System);
    writeFileAtomic(name, png.data(), png.size());
    written.push_back(name);
  }
  return written;
}

}  // namespace radatlas
