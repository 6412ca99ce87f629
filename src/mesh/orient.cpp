// Reversed faces: which triangles to turn over before pairing, and the same turn in a scene
// written out (prepare_internal.h, mesh.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "mesh/prepare_internal.h"

namespace radatlas::mesh_detail {

namespace {
// An open sheet's side with most of its normal-weighted area (this share) facing against its
// windings, beside one facing with them, is turned over.
constexpr double kFacingShare = 0.5;
// An open sheet's smaller side without normals turns when reversed edges are this share of its
// border edges (the others free): elephant-with-holes with every 7th triangle reversed 0.89;
// fordFocus's reversed seams 0.14-0.46 and poolTable's 0.67, between separate parts.
constexpr double kEnclosedShare = 0.75;
}  // namespace

std::vector<float> inputFacing(const Scene& scene, const Welded& w, const std::vector<glm::uvec3>& tri,
                               const std::vector<uint32_t>& keptGlobal) {
  std::vector<float> facing(tri.size(), 0.0f);
  size_t o = 0;
  for (uint32_t i = 0; i < tri.size(); ++i) {
    const uint32_t g = keptGlobal[i];
    while (g >= w.objectTriangleOffset[o + 1]) ++o;
    const Object& ob = scene.objects[o];
    const size_t t = g - w.objectTriangleOffset[o];
    if (ob.cornerNormals.size() != 3 * ob.triangles.size()) continue;
    const glm::dvec3 a(w.weldPosition[tri[i].x]), b(w.weldPosition[tri[i].y]), c(w.weldPosition[tri[i].z]);
    const glm::dvec3 fn = glm::cross(b - a, c - a);
    glm::dvec3 nm(0.0);
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 v(ob.cornerNormals[3 * t + k]);
      const double l = glm::length(v);
      if (std::isfinite(l) && l > 1e-20) nm += v / l;
    }
    const double lf = glm::length(fn), lm = glm::length(nm);
    if (lf > 0 && lm > 1e-6 && std::isfinite(lf) && std::isfinite(lm)) facing[i] = float(glm::dot(fn, nm) / (lf * lm));
  }
  return facing;
}

PartTurns reversedFaceTurns(const std::vector<glm::uvec3>& tri, const std::vector<glm::vec3>& points,
                            const std::vector<uint32_t>& mate, const std::vector<uint32_t>& conflicts,
                            const std::vector<float>& facing) {
  PartTurns out;
  const uint32_t n = uint32_t(tri.size());
  // Patches: triangles linked through paired (consistently oriented) edges. A patch's root is its
  // smallest triangle, so everything below runs in triangle order whatever the union order.
  UnionFind patch(n);
  for (uint32_t h = 0; h < 3 * n; ++h)
    if (mate[h] != ~0u) patch.unite(h / 3, mate[h] / 3);
  std::vector<uint8_t> conflictEdge(size_t(3) * n, 0);
  for (uint32_t h : conflicts) conflictEdge[h] = 1;
  // Patch graph: an edge per conflict (two patches that traverse their shared edge the same way).
  std::vector<std::pair<uint32_t, uint32_t>> links;
  for (size_t c = 0; c + 1 < conflicts.size(); c += 2) {
    const uint32_t a = patch.find(conflicts[c] / 3), b = patch.find(conflicts[c + 1] / 3);
    if (a != b) links.push_back({a, b}), links.push_back({b, a});
  }
  std::sort(links.begin(), links.end());
  links.erase(std::unique(links.begin(), links.end()), links.end());
  // Per patch: area, normal agreement, border and reversed edge counts, signed volume term (6 x the signed volumes of the tetrahedra from the
  // middle of the points' box: what a closed surface encloses does not depend on that point, and
  // a central one keeps the terms small), the sum of their sizes, and whether every edge is
  // paired or a conflict (no border).
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const glm::uvec3& t : tri)
    for (int k = 0; k < 3; ++k) lo = glm::min(lo, glm::dvec3(points[t[k]])), hi = glm::max(hi, glm::dvec3(points[t[k]]));
  const glm::dvec3 mid = 0.5 * (lo + hi);
  std::vector<double> area(n, 0.0), volume6(n, 0.0), volumeScale(n, 0.0), agree(n, 0.0), withNormals(n, 0.0);
  std::vector<uint8_t> open(n, 0);
  std::vector<uint32_t> borderEdges(n, 0), conflictEdges(n, 0), triangles(n, 0);
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t r = patch.find(i);
    ++triangles[r];
    const glm::dvec3 a(points[tri[i].x]), b(points[tri[i].y]), c(points[tri[i].z]);
    const double ar = 0.5 * glm::length(glm::cross(b - a, c - a));
    area[r] += ar;
    if (i < facing.size() && facing[i] != 0.0f) agree[r] += ar * double(facing[i]), withNormals[r] += ar;
    const double t = glm::dot(a - mid, glm::cross(b - mid, c - mid));
    volume6[r] += t;
    volumeScale[r] += std::abs(t);
    for (int k = 0; k < 3; ++k) {
      if (conflictEdge[3 * size_t(i) + k]) ++conflictEdges[r];
      else if (mate[3 * size_t(i) + k] == ~0u) open[r] = 1, ++borderEdges[r];
    }
  }
  // Groups of patches joined by conflicts, two-coloured (across a conflict exactly one side must
  // turn). A group that is closed and two-colourable has one coherent orientation, and the colour
  // to turn is the one that makes the enclosed volume positive (faces outwards), so that a part
  // reversed on most of its surface is turned the right way too; where the volume is too small to
  // tell (a flat closed sheet), the colour of the smaller area turns (ties: the one without the
  // group's first triangle). An open group turns only where its normals tell its front, or where
  // the smaller side is enclosed by the reversed edges (see below).
  std::vector<int8_t> colour(n, -1);
  std::vector<uint8_t> turnPatch(n, 0);
  std::vector<uint32_t> group, stack;
  bool any = false;
  for (uint32_t root = 0; root < n; ++root) {
    if (patch.find(root) != root || colour[root] >= 0) continue;
    auto first = std::lower_bound(links.begin(), links.end(), std::make_pair(root, 0u));
    if (first == links.end() || first->first != root) continue;  // no conflict
    group.clear();
    stack.assign(1, root);
    colour[root] = 0;
    bool closed = true, twoColourable = true;
    double colourArea[2] = {0.0, 0.0}, colourVolume6[2] = {0.0, 0.0}, scale = 0.0;
    double colourAgree[2] = {0.0, 0.0}, colourNormals[2] = {0.0, 0.0};
    size_t colourBorder[2] = {0, 0}, colourConflict[2] = {0, 0};
    while (!stack.empty()) {
      const uint32_t p = stack.back();
      stack.pop_back();
      group.push_back(p);
      closed = closed && !open[p];
      colourArea[colour[p]] += area[p];
      colourVolume6[colour[p]] += volume6[p];
      colourAgree[colour[p]] += agree[p];
      colourNormals[colour[p]] += withNormals[p];
      colourBorder[colour[p]] += borderEdges[p];
      colourConflict[colour[p]] += conflictEdges[p];
      scale += volumeScale[p];
      for (auto it = std::lower_bound(links.begin(), links.end(), std::make_pair(p, 0u));
           it != links.end() && it->first == p; ++it) {
        const uint32_t q = it->second;
        if (colour[q] < 0) {
          colour[q] = int8_t(1 - colour[p]);
          stack.push_back(q);
        } else if (colour[q] == colour[p]) {
          twoColourable = false;  // non-orientable through these conflicts
        }
      }
    }
    if (!twoColourable) continue;
    int8_t turning = colourArea[0] < colourArea[1] ? 0 : 1;
    if (!closed) {
      // An open sheet has no inside to tell its front. Where the input normals tell it (one
      // colour's normals mostly point against its windings while the other's agree with theirs:
      // smooth normals across the reversed edges), the colour against them turns; normals that
      // follow each winding say each triangle's front themselves, and nothing turns. Without
      // normals, the smaller colour turns only where the reversed edges make up most of its
      // border (kEnclosedShare): pieces of one sheet wound the other way, not a separate part
      // that touches it along a seam (fordFocus's headlight lens meets the body on 12 reversed
      // edges and 14 free ones, and turning it baked it dark).
      int8_t against = -1;
      for (int8_t c = 0; c < 2; ++c)
        if (colourNormals[c] > 0 && colourAgree[c] < -kFacingShare * colourNormals[c] &&
            colourNormals[1 - c] > 0 && colourAgree[1 - c] > kFacingShare * colourNormals[1 - c])
          against = c;
      const bool anyNormals = colourNormals[0] > 0 || colourNormals[1] > 0;
      if (against < 0 && !anyNormals &&
          double(colourConflict[turning]) >= kEnclosedShare * double(colourConflict[turning] + colourBorder[turning]))
        against = turning;
      if (against < 0) continue;
      for (uint32_t p : group)
        if (colour[p] == against) turnPatch[p] = 1, any = true;
      continue;
    }
    // The enclosed volume with colour 1 turned over (its terms negated): positive means colour 1
    // is the one to turn.
    const double v6 = colourVolume6[0] - colourVolume6[1];
    if (std::abs(v6) > 1e-6 * scale) turning = v6 > 0 ? 1 : 0;
    for (uint32_t p : group)
      if (colour[p] == turning) turnPatch[p] = 1, any = true;
  }
  // Inside-out parts: a closed patch without conflicts whose windings enclose a negative volume
  // faces inwards. Where its input normals mostly face against those windings (an exporter
  // that reversed a mirrored part's windings but not its normals), it turns over; otherwise it
  // stays, as a room seen from within would, and is counted.
  // Backward sheets: an open patch without conflicts has no volume to tell its front, but where
  // its input normals cover most of it and mostly face against its windings, they are the same
  // exporter's mirrored panel (a car's single-sided body panels, the mirrored half): it turns
  // over, as the colour against its normals of a reversed group does. Before, such a roof panel
  // was lit on its inside (sky 0.139 where the outside's is 0.317).
  for (uint32_t r = 0; r < n; ++r) {
    if (patch.find(r) != r || conflictEdges[r] > 0) continue;
    if (open[r]) {
      if (withNormals[r] >= 0.5 * area[r] && area[r] > 0 && agree[r] < -kFacingShare * withNormals[r]) {
        turnPatch[r] = 1, any = true;
        out.backwardSheetsTurned += triangles[r];
        ++out.backwardSheetsTurnedParts;
      }
      continue;
    }
    if (!(volume6[r] < -1e-6 * volumeScale[r])) continue;
    if (withNormals[r] >= 0.5 * area[r] && agree[r] < -kFacingShare * withNormals[r]) {
      turnPatch[r] = 1, any = true;
      out.insideOutTurned += triangles[r];
      ++out.insideOutTurnedParts;
    } else {
      ++out.insideOutParts;
    }
  }
  if (!any) return out;
  out.turn.assign(n, 0);
  for (uint32_t i = 0; i < n; ++i) out.turn[i] = turnPatch[patch.find(i)];
  return out;
}

}  // namespace radatlas::mesh_detail

namespace radatlas {

std::vector<std::vector<uint32_t>> turnedInputTriangles(const PreparedMesh& mesh) {
  std::vector<std::vector<uint32_t>> out(mesh.sourceToPrepared.size());
  if (mesh.turnedOver.empty()) return out;
  // Removed triangles keep their windings: a duplicate's chart (buildAtlas with the scene) is laid
  // out in its own corner order.
  for (size_t o = 0; o < mesh.sourceToPrepared.size(); ++o)
    for (size_t i = 0; i < mesh.sourceToPrepared[o].size(); ++i) {
      const int32_t code = mesh.sourceToPrepared[o][i];
      if (code >= 0 && size_t(code) < mesh.turnedOver.size() && mesh.turnedOver[size_t(code)]) out[o].push_back(uint32_t(i));
    }
  return out;
}

void turnInputTriangles(Scene& scene, const std::vector<std::vector<uint32_t>>& turned) {
  for (size_t o = 0; o < scene.objects.size() && o < turned.size(); ++o) {
    Object& obj = scene.objects[o];
    auto corners = [&](auto& perCorner) {
      for (uint32_t t : turned[o])
        if (3 * size_t(t) + 2 < perCorner.size()) std::swap(perCorner[3 * size_t(t) + 1], perCorner[3 * size_t(t) + 2]);
    };
    for (uint32_t t : turned[o])
      if (t < obj.triangles.size()) std::swap(obj.triangles[t].y, obj.triangles[t].z);
    corners(obj.cornerNormals);
    corners(obj.cornerUVs);
    corners(obj.cornerLightmapUVs);
    // Normals written for the old winding (pointing against the turned face) turn with it; smooth
    // normals that already pointed to the front stay.
    if (obj.cornerNormals.size() == 3 * obj.triangles.size())
      for (uint32_t t : turned[o]) {
        if (t >= obj.triangles.size()) continue;
        const glm::uvec3 f = obj.triangles[t];
        if (f.x >= obj.positions.size() || f.y >= obj.positions.size() || f.z >= obj.positions.size()) continue;
        const glm::dvec3 a(obj.positions[f.x]), b(obj.positions[f.y]), c(obj.positions[f.z]);
        const glm::dvec3 fn = glm::cross(b - a, c - a);
        for (int k = 0; k < 3; ++k) {
          glm::vec3& n = obj.cornerNormals[3 * size_t(t) + k];
          if (glm::dot(glm::dvec3(n), fn) < 0.0) n = -n;
        }
      }
  }
}

}  // namespace radatlas
