// xatlas_driver: runs xatlas (github jpcy/xatlas, not vendored) on one mesh the way
// ../shared/tools/atlas-metrics/REFERENCE.md describes, so that bench-atlas can measure both tools in one
// run with the same evaluator: AddMesh, ComputeCharts with default ChartOptions, PackCharts with
// resolution R, padding 2, bilinear, blockAlign false, bruteForce as asked.
//
//   xatlas_driver MESH.{off,obj} OUT.obj --res R [--brute]
//
// Writes OUT.obj (v, vt normalised by the atlas width and height xatlas chose, f v/vt) and prints one JSON
// line on stdout: atlas width/height, atlas count, charts, xatlas's own utilization, and the wall and CPU
// seconds of the xatlas calls alone (the process time, import and export included, is what /usr/bin/time
// around this command measures). Polygons are fan-triangulated (corner 0, k, k+1) as in REFERENCE.md.
// Built by build-xatlas-driver.sh with g++ -O2 -DNDEBUG -std=c++17 -pthread.
#include "xatlas.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Mesh {
    std::vector<float> positions;   // x, y, z per vertex
    std::vector<uint32_t> indices;  // 3 per triangle
};

[[noreturn]] void fail(const std::string &msg) {
    std::fprintf(stderr, "xatlas_driver: %s\n", msg.c_str());
    std::exit(2);
}

void addPolygon(Mesh &m, const std::vector<long> &poly, const std::string &path) {
    for (long v : poly)
        if (v < 0 || size_t(v) * 3 >= m.positions.size()) fail(path + ": face index out of range");
    for (size_t k = 1; k + 1 < poly.size(); ++k) {
        m.indices.push_back(uint32_t(poly[0]));
        m.indices.push_back(uint32_t(poly[k]));
        m.indices.push_back(uint32_t(poly[k + 1]));
    }
}

// OFF: "OFF", counts, vertices, then faces "n i0 i1 ...". Comments (#) are skipped.
Mesh readOff(const std::string &path) {
    std::ifstream in(path);
    if (!in) fail(path + ": cannot open");
    std::stringstream ss;
    std::string line;
    while (std::getline(in, line)) {
        size_t h = line.find('#');
        if (h != std::string::npos) line.resize(h);
        ss << line << '\n';
    }
    std::string magic;
    ss >> magic;
    if (magic != "OFF") fail(path + ": not an OFF file");
    long nv = 0, nf = 0, ne = 0;
    if (!(ss >> nv >> nf >> ne) || nv < 0 || nf < 0) fail(path + ": bad OFF header");
    Mesh m;
    m.positions.resize(size_t(nv) * 3);
    for (auto &p : m.positions)
        if (!(ss >> p)) fail(path + ": truncated vertex list");
    for (long f = 0; f < nf; ++f) {
        long n = 0;
        if (!(ss >> n) || n < 3) fail(path + ": bad face " + std::to_string(f));
        std::vector<long> poly(static_cast<size_t>(n));
        for (auto &v : poly)
            if (!(ss >> v)) fail(path + ": truncated face list");
        std::getline(ss, line);  // optional per-face colour
        addPolygon(m, poly, path);
    }
    return m;
}

// OBJ: v and f only (the first number of each corner; negative indices are relative).
Mesh readObj(const std::string &path) {
    std::ifstream in(path);
    if (!in) fail(path + ": cannot open");
    Mesh m;
    std::string line;
    std::vector<long> poly;
    while (std::getline(in, line)) {
        if (line.size() < 2) continue;
        if (line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
            float x = 0, y = 0, z = 0;
            if (std::sscanf(line.c_str() + 2, "%f %f %f", &x, &y, &z) != 3) fail(path + ": bad vertex line");
            m.positions.insert(m.positions.end(), {x, y, z});
        } else if (line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
            poly.clear();
            std::istringstream ls(line.substr(2));
            std::string corner;
            const long nv = long(m.positions.size() / 3);
            while (ls >> corner) {
                long v = std::strtol(corner.c_str(), nullptr, 10);
                poly.push_back(v < 0 ? nv + v : v - 1);
            }
            if (poly.size() >= 3) addPolygon(m, poly, path);
        }
    }
    return m;
}

double cpuSeconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

}  // namespace

int main(int argc, char **argv) {
    std::string inPath, outPath;
    uint32_t res = 0;
    bool brute = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--res" && i + 1 < argc) {
            long r = std::strtol(argv[++i], nullptr, 10);
            if (r <= 0 || r > 32768) fail("--res: expected 1..32768");
            res = uint32_t(r);
        } else if (a == "--brute") {
            brute = true;
        } else if (inPath.empty()) {
            inPath = a;
        } else if (outPath.empty()) {
            outPath = a;
        } else {
            fail("unexpected argument " + a);
        }
    }
    if (inPath.empty() || outPath.empty() || res == 0) fail("usage: xatlas_driver MESH OUT.obj --res R [--brute]");
    const bool off = inPath.size() > 4 && inPath.compare(inPath.size() - 4, 4, ".off") == 0;
    Mesh mesh = off ? readOff(inPath) : readObj(inPath);
    if (mesh.indices.empty()) fail(inPath + ": no triangles");

    auto t0 = std::chrono::steady_clock::now();
    double c0 = cpuSeconds();  // process CPU time: counts xatlas's worker threads too
    xatlas::Atlas *atlas = xatlas::Create();
    xatlas::MeshDecl decl;
    decl.vertexPositionData = mesh.positions.data();
    decl.vertexCount = uint32_t(mesh.positions.size() / 3);
    decl.vertexPositionStride = sizeof(float) * 3;
    decl.indexData = mesh.indices.data();
    decl.indexCount = uint32_t(mesh.indices.size());
    decl.indexFormat = xatlas::IndexFormat::UInt32;
    xatlas::AddMeshError err = xatlas::AddMesh(atlas, decl);
    if (err != xatlas::AddMeshError::Success) fail(inPath + ": AddMesh: " + xatlas::StringForEnum(err));
    xatlas::ComputeCharts(atlas);
    xatlas::PackOptions po;
    po.resolution = res;
    po.padding = 2;
    po.bilinear = true;
    po.blockAlign = false;
    po.bruteForce = brute;
    xatlas::PackCharts(atlas, po);
    double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double cpu = cpuSeconds() - c0;

    if (atlas->meshCount != 1 || atlas->width == 0 || atlas->height == 0) fail(inPath + ": xatlas made no atlas");
    const xatlas::Mesh &om = atlas->meshes[0];
    FILE *f = std::fopen(outPath.c_str(), "w");
    if (!f) fail(outPath + ": cannot write");
    const float w = float(atlas->width), h = float(atlas->height);
    for (uint32_t i = 0; i < om.vertexCount; ++i) {
        const float *p = &mesh.positions[size_t(om.vertexArray[i].xref) * 3];
        std::fprintf(f, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]);
    }
    // Faces xatlas ignores (zero area) keep UV (0, 0), as in REFERENCE.md.
    for (uint32_t i = 0; i < om.vertexCount; ++i)
        std::fprintf(f, "vt %.9g %.9g\n", om.vertexArray[i].uv[0] / w, om.vertexArray[i].uv[1] / h);
    for (uint32_t t = 0; t + 2 < om.indexCount; t += 3) {
        uint32_t a = om.indexArray[t] + 1, b = om.indexArray[t + 1] + 1, c = om.indexArray[t + 2] + 1;
        std::fprintf(f, "f %u/%u %u/%u %u/%u\n", a, a, b, b, c, c);
    }
    if (std::fclose(f) != 0) fail(outPath + ": write failed");
    std::printf("{\"width\":%u,\"height\":%u,\"atlases\":%u,\"charts\":%u,\"triangles\":%zu,\"brute\":%s,"
                "\"xatlas_utilization\":%.6f,\"wall_s\":%.3f,\"cpu_s\":%.3f}\n",
                atlas->width, atlas->height, atlas->atlasCount, atlas->chartCount, mesh.indices.size() / 3,
                brute ? "true" : "false", atlas->utilization ? atlas->utilization[0] : 0.0f, wall, cpu);
    xatlas::Destroy(atlas);
    return 0;
}
