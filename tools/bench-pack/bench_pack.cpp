// bench-pack: packs synthetic chart sets with packFixed and prints charts, page, scale,
// utilization (texels whose centre is covered / page texels), time and trial count.
//
//   bench-pack [--n N] [--res R[xH]] [--pad P] [--seed S] [--tiny F] [--scaled T] [--obj OUT.obj]
//              [--from-obj ATLAS.obj] [--from-mesh MESH.off|obj] [--repeat K] [--threads T]
//
// --threads sets PackOptions::threads (0, the default: as the machine has; 1: one thread).
// --from-obj takes the charts of an existing atlas instead (an OBJ whose vt are lightmap UVs, e.g.
// what `radatlas atlas` or xatlas wrote): triangles that share a vt index or a vt value form one
// chart, so real chart shapes can be repacked and timed alone. --repeat runs the packing K times
// and reports the fastest (the machine is shared).
// --from-mesh makes CAD-like charts from a mesh: connected faces facing the same axis direction
// (+-x, +-y, +-z), projected on that axis plane (scene units); with --obj the real positions are
// written, so the evaluator sees the mesh's own 3D topology.
//
// The charts are connected triangle meshes (polyominoes on a small grid, rings, triangles,
// slivers) with log-uniform sizes over two decades and a share F of sub-texel ones, so that an
// OBJ written with --obj can be measured by the independent evaluator (atlas_metrics OUT.obj
// --res WxH --json): each chart is edge-connected; positions are the placed texel coordinates
// (z = 0), so no two charts share a 3D edge and positions never weld across charts.
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <random>
#include <string>
#include <array>
#include <vector>

#include "atlas/pack.h"
#include "radatlas/common.h"

using radatlas::atlas::PackChart;

namespace {

struct Gen {
  std::mt19937_64 rng;
  explicit Gen(uint64_t seed) : rng(seed) {}
  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  int pick(int n) { return int(std::uniform_int_distribution<int>(0, n - 1)(rng)); }

  // A polyomino on a k x k grid grown from one cell (4-connected, so triangles share edges).
  std::vector<glm::dvec2> polyomino() {
    int k = 2 + pick(5), cells = 1 + pick(k * k);
    std::vector<int> on(k * k, 0);
    on[pick(k * k)] = 1;
    for (int c = 1; c < cells; ++c) {
      for (int tries = 0; tries < 100; ++tries) {
        int i = pick(k * k);
        if (on[i]) continue;
        int x = i % k, y = i / k;
        bool adj = (x > 0 && on[i - 1]) || (x + 1 < k && on[i + 1]) || (y > 0 && on[i - k]) || (y + 1 < k && on[i + k]);
        if (adj) {
          on[i] = 1;
          break;
        }
      }
    }
    std::vector<glm::dvec2> t;
    double sx = uni(0.5, 1.5) / k, sy = uni(0.5, 1.5) / k;
    for (int i = 0; i < k * k; ++i) {
      if (!on[i]) continue;
      double x = i % k, y = i / k;
      glm::dvec2 a(x * sx, y * sy), b((x + 1) * sx, y * sy), c((x + 1) * sx, (y + 1) * sy), d(x * sx, (y + 1) * sy);
      t.insert(t.end(), {a, b, c, a, c, d});
    }
    return t;
  }
  std::vector<glm::dvec2> ring() {
    int n = 8 + pick(17);
    double r0 = uni(0.2, 0.45), r1 = 0.5;
    std::vector<glm::dvec2> p0(n), p1(n), t;
    for (int i = 0; i < n; ++i) {
      double a = 2 * M_PI * i / n;
      p0[i] = r0 * glm::dvec2(std::cos(a), std::sin(a));
      p1[i] = r1 * glm::dvec2(std::cos(a), std::sin(a));
    }
    for (int i = 0; i < n; ++i) {
      int j = (i + 1) % n;
      t.insert(t.end(), {p0[i], p1[i], p1[j], p0[i], p1[j], p0[j]});
    }
    return t;
  }
  // A disc-like fan (smooth, convex boundary like many LSCM charts).
  std::vector<glm::dvec2> blob() {
    int n = 6 + pick(20);
    std::vector<glm::dvec2> p(n), t;
    double ax = uni(0.3, 0.5), ay = uni(0.3, 0.5);
    for (int i = 0; i < n; ++i) {
      double a = 2 * M_PI * i / n;
      p[i] = glm::dvec2(ax * std::cos(a), ay * std::sin(a)) * uni(0.8, 1.0);
    }
    for (int i = 0; i < n; ++i) t.insert(t.end(), {glm::dvec2(0), p[i], p[(i + 1) % n]});
    return t;
  }

  std::vector<PackChart> charts(int n, double tinyShare) {
    std::vector<PackChart> out(n);
    for (int i = 0; i < n; ++i) {
      std::vector<glm::dvec2> t;
      int kind = pick(10);
      if (kind < 4) t = polyomino();
      else if (kind < 5) t = ring();
      else if (kind < 8) t = blob();
      else if (kind < 9) t = {{0, 0}, {uni(0.3, 1), uni(0, 0.5)}, {uni(0, 1), uni(0.3, 1)}};
      else t = {{0, 0}, {uni(0.5, 1), uni(1e-3, 2e-2)}, {0, uni(1e-3, 4e-2)}};
      double size = std::exp(uni(std::log(0.03), std::log(1.0)));
      if (uni(0, 1) < tinyShare) size = uni(1e-4, 5e-3);
      double a = uni(0, 2 * M_PI), c = std::cos(a), s = std::sin(a);
      for (auto& p : t) {
        glm::dvec2 q = p * size;
        out[i].uv.emplace_back(float(c * q.x - s * q.y), float(s * q.x + c * q.y));
      }
    }
    return out;
  }
};

// Charts of an atlas OBJ: connected components of triangles over shared vt indices and values.
std::vector<PackChart> chartsFromObj(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "bench-pack: cannot read %s\n", path.c_str());
    std::exit(2);
  }
  std::vector<glm::vec2> vt;
  std::vector<std::array<int, 3>> tris;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "vt") {
      float u = 0, v = 0;
      ls >> u >> v;
      vt.emplace_back(u, v);
    } else if (tag == "f") {
      std::vector<int> c;
      std::string tok;
      while (ls >> tok) {
        size_t a = tok.find('/');
        if (a == std::string::npos) continue;
        int t = std::atoi(tok.c_str() + a + 1);
        if (t < 0) t = int(vt.size()) + t + 1;
        c.push_back(t - 1);
      }
      for (size_t k = 1; k + 1 < c.size(); ++k) tris.push_back({c[0], c[k], c[k + 1]});
    }
  }
  // Union-find over vt indices, identical values merged.
  std::vector<int> parent(vt.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto findp = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto unite = [&](int a, int b) { parent[findp(a)] = findp(b); };
  std::map<std::pair<float, float>, int> byValue;
  for (int i = 0; i < int(vt.size()); ++i) {
    auto [it, fresh] = byValue.emplace(std::make_pair(vt[i].x, vt[i].y), i);
    if (!fresh) unite(i, it->second);
  }
  for (const auto& t : tris) {
    if (t[0] < 0 || t[1] < 0 || t[2] < 0 || t[0] >= int(vt.size()) || t[1] >= int(vt.size()) || t[2] >= int(vt.size()))
      continue;
    unite(t[0], t[1]);
    unite(t[1], t[2]);
  }
  std::map<int, size_t> chartOf;
  std::vector<PackChart> out;
  for (const auto& t : tris) {
    if (t[0] < 0 || t[0] >= int(vt.size())) continue;
    int root = findp(t[0]);
    auto [it, fresh] = chartOf.emplace(root, out.size());
    if (fresh) out.emplace_back();
    for (int k = 0; k < 3; ++k) out[it->second].uv.push_back(vt[t[k]] * 1000.0f);
  }
  return out;
}

// A mesh (OFF or OBJ: v and f only, polygons fanned, OBJ positions welded when identical).
struct Mesh {
  std::vector<glm::vec3> pos;
  std::vector<std::array<int, 3>> tri;
};

Mesh readMesh(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "bench-pack: cannot read %s\n", path.c_str());
    std::exit(2);
  }
  Mesh m;
  auto fan = [&](const std::vector<int>& c) {
    for (size_t k = 1; k + 1 < c.size(); ++k) m.tri.push_back({c[0], c[k], c[k + 1]});
  };
  if (path.size() > 4 && path.substr(path.size() - 4) == ".off") {
    std::string head;
    in >> head;
    size_t nv = 0, nf = 0, ne = 0;
    in >> nv >> nf >> ne;
    m.pos.resize(nv);
    for (auto& p : m.pos) in >> p.x >> p.y >> p.z;
    for (size_t f = 0; f < nf; ++f) {
      int n = 0;
      in >> n;
      std::vector<int> c(std::max(0, n));
      for (auto& i : c) in >> i;
      fan(c);
    }
  } else {
    std::map<std::array<float, 3>, int> weld;
    std::vector<int> remap;
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string tag;
      ls >> tag;
      if (tag == "v") {
        glm::vec3 p;
        ls >> p.x >> p.y >> p.z;
        auto [it, fresh] = weld.emplace(std::array<float, 3>{p.x, p.y, p.z}, int(m.pos.size()));
        if (fresh) m.pos.push_back(p);
        remap.push_back(it->second);
      } else if (tag == "f") {
        std::vector<int> c;
        std::string tok;
        while (ls >> tok) {
          int i = std::atoi(tok.c_str());
          if (i < 0) i = int(remap.size()) + i + 1;
          if (i >= 1 && i <= int(remap.size())) c.push_back(remap[i - 1]);
        }
        fan(c);
      }
    }
  }
  for (auto& t : m.tri)
    for (int& i : t)
      if (i < 0 || i >= int(m.pos.size())) i = 0;
  return m;
}

// CAD-like charts: edge-connected faces with the same dominant normal axis, projected on it.
std::vector<PackChart> chartsFromMesh(const Mesh& m, std::vector<std::vector<int>>& chartTris) {
  const size_t nt = m.tri.size();
  std::vector<int> label(nt);
  for (size_t t = 0; t < nt; ++t) {
    glm::vec3 a = m.pos[m.tri[t][0]], b = m.pos[m.tri[t][1]], c = m.pos[m.tri[t][2]];
    glm::vec3 n = glm::cross(b - a, c - a), an = glm::abs(n);
    int ax = an.x >= an.y && an.x >= an.z ? 0 : (an.y >= an.z ? 1 : 2);
    label[t] = ax * 2 + (n[ax] < 0 ? 1 : 0);
  }
  std::vector<int> parent(nt);
  std::iota(parent.begin(), parent.end(), 0);
  auto findp = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::map<std::pair<int, int>, int> edgeFace;
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      int a = m.tri[t][k], b = m.tri[t][(k + 1) % 3];
      if (a == b) continue;  // a collapsed edge joins nothing (as in the evaluator)
      auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto [it, fresh] = edgeFace.emplace(key, int(t));
      if (!fresh && label[it->second] == label[t]) parent[findp(int(t))] = findp(it->second);
    }
  std::map<int, size_t> chartOf;
  std::vector<PackChart> out;
  chartTris.clear();
  for (size_t t = 0; t < nt; ++t) {
    auto [it, fresh] = chartOf.emplace(findp(int(t)), out.size());
    if (fresh) {
      out.emplace_back();
      chartTris.emplace_back();
    }
    chartTris[it->second].push_back(int(t));
    const int ax = label[t] / 2, u = (ax + 1) % 3, v = (ax + 2) % 3;
    for (int k = 0; k < 3; ++k) {
      glm::vec3 p = m.pos[m.tri[t][k]];
      out[it->second].uv.emplace_back(p[u], p[v]);
    }
  }
  return out;
}

// Union of covered texel centres (closed test; shared edges are counted once by the union).
size_t coveredCentres(const std::vector<std::vector<glm::vec2>>& placed, int W, int H) {
  std::vector<uint8_t> cov(size_t(W) * H, 0);
  for (const auto& t : placed)
    for (size_t k = 0; k + 2 < t.size(); k += 3) {
      glm::dvec2 a = t[k], b = t[k + 1], c = t[k + 2];
      double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
      if (area == 0) continue;
      if (area < 0) std::swap(b, c);
      int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, c.x}) - 0.5)));
      int x1 = std::min(W - 1, int(std::ceil(std::max({a.x, b.x, c.x}))));
      int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, c.y}) - 0.5)));
      int y1 = std::min(H - 1, int(std::ceil(std::max({a.y, b.y, c.y}))));
      auto e = [](glm::dvec2 p, glm::dvec2 q, glm::dvec2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          glm::dvec2 p(x + 0.5, y + 0.5);
          if (e(a, b, p) >= 0 && e(b, c, p) >= 0 && e(c, a, p) >= 0) cov[size_t(y) * W + x] = 1;
        }
    }
  size_t n = 0;
  for (uint8_t v : cov) n += v;
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  int n = 100, seed = 1;
  uint32_t W = 1024, H = 1024;
  float pad = 2, scaled = 0;
  double tiny = 0.15;
  std::string obj, fromObj, fromMesh;
  int repeat = 1;
  unsigned threads = 0;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench-pack: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--n") n = std::atoi(next());
    else if (a == "--seed") seed = std::atoi(next());
    else if (a == "--pad") pad = float(std::atof(next()));
    else if (a == "--tiny") tiny = std::atof(next());
    else if (a == "--scaled") scaled = float(std::atof(next()));
    else if (a == "--obj") obj = next();
    else if (a == "--from-obj") fromObj = next();
    else if (a == "--from-mesh") fromMesh = next();
    else if (a == "--repeat") repeat = std::max(1, std::atoi(next()));
    else if (a == "--threads") threads = unsigned(std::max(0, std::atoi(next())));
    else if (a == "--res") {
      const char* v = next();
      W = H = uint32_t(std::atoi(v));
      if (const char* x = std::strchr(v, 'x')) H = uint32_t(std::atoi(x + 1));
    } else {
      std::fprintf(stderr, "bench-pack: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  Gen g{uint64_t(seed)};
  Mesh mesh;
  std::vector<std::vector<int>> chartTris;
  std::vector<PackChart> charts;
  if (!fromMesh.empty()) {
    mesh = readMesh(fromMesh);
    charts = chartsFromMesh(mesh, chartTris);
  } else {
    charts = fromObj.empty() ? g.charts(n, tiny) : chartsFromObj(fromObj);
  }
  n = int(charts.size());
  radatlas::atlas::PackOptions o;
  o.threads = threads;
  o.width = W;
  o.height = H;
  o.padding = pad;
  try {
    radatlas::atlas::PackResult r;
    double ms = 1e300, cpuMs = 1e300;
    for (int rep = 0; rep < repeat; ++rep) {
      auto t0 = std::chrono::steady_clock::now();
      std::clock_t c0 = std::clock();
      r = scaled > 0 ? radatlas::atlas::packScaled(charts, scaled, o) : radatlas::atlas::packFixed(charts, o);
      ms = std::min(ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      cpuMs = std::min(cpuMs, 1000.0 * double(std::clock() - c0) / CLOCKS_PER_SEC);
    }
    std::vector<std::vector<glm::vec2>> placed;
    for (size_t i = 0; i < charts.size(); ++i) placed.push_back(radatlas::atlas::placeChart(charts[i], r.scale, r.placements[i]));
    size_t cov = r.pages == 1 ? coveredCentres(placed, int(r.width), int(r.height)) : 0;
    std::printf("charts %d  page %ux%u  pages %u  pad %.1f  scale %.4f  utilization %.4f  time %.1f ms (cpu %.1f ms)  trials %u\n", n,
                r.width, r.height, r.pages, pad, r.scale, double(cov) / (double(r.width) * r.height), ms, cpuMs, r.trials);
    if (!obj.empty()) {
      FILE* f = std::fopen(obj.c_str(), "w");
      if (!f) {
        std::fprintf(stderr, "bench-pack: cannot write %s\n", obj.c_str());
        return 3;
      }
      size_t base = 1;
      if (!chartTris.empty()) {
        // The mesh's own positions; one vt per triangle corner.
        for (const auto& p : mesh.pos) std::fprintf(f, "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
        std::vector<std::array<size_t, 3>> vtOf(mesh.tri.size());
        for (size_t i = 0; i < charts.size(); ++i)
          for (size_t k = 0; k < chartTris[i].size(); ++k)
            for (int c = 0; c < 3; ++c) {
              std::fprintf(f, "vt %.9g %.9g\n", placed[i][3 * k + c].x / float(r.width),
                           placed[i][3 * k + c].y / float(r.height));
              vtOf[chartTris[i][k]][c] = base++;
            }
        for (size_t t = 0; t < mesh.tri.size(); ++t)
          std::fprintf(f, "f %d/%zu %d/%zu %d/%zu\n", mesh.tri[t][0] + 1, vtOf[t][0], mesh.tri[t][1] + 1, vtOf[t][1],
                       mesh.tri[t][2] + 1, vtOf[t][2]);
        charts.clear();
      }
      for (size_t i = 0; i < charts.size(); ++i) {
        for (size_t k = 0; k < charts[i].uv.size(); ++k) {
          std::fprintf(f, "v %.9g %.9g 0\n", placed[i][k].x, placed[i][k].y);
          std::fprintf(f, "vt %.9g %.9g\n", placed[i][k].x / float(r.width), placed[i][k].y / float(r.height));
        }
        for (size_t k = 0; k + 2 < charts[i].uv.size(); k += 3)
          std::fprintf(f, "f %zu/%zu %zu/%zu %zu/%zu\n", base + k, base + k, base + k + 1, base + k + 1, base + k + 2,
                       base + k + 2);
        base += charts[i].uv.size();
      }
      std::fclose(f);
    }
  } catch (const radatlas::Error& e) {
    std::fprintf(stderr, "bench-pack: %s\n", e.what());
    return 2;
  }
  return 0;
}
