// GPU validation: the set-up thread, and the raster of many charts per submission, each in its
// own tile of one counter image.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "atlas/build.h"
#include "atlas/chart.h"
#include "core/parallel.h"
#include "gpu/raster_count.h"

namespace radatlas::atlas {

GpuSetup::GpuSetup(const GpuSource& source, bool start) {
  if (!start) {
    started_ = false;
    return;
  }
  thread_ = std::thread([this, &source] {
    try {
      ctx_ = &source();
      raster_.emplace(*ctx_);
      raster_->warmUp(gpu::Coverage::Centre);
    } catch (...) {
      error_ = std::current_exception();
    }
  });
}

GpuSetup::~GpuSetup() {
  if (thread_.joinable()) thread_.join();
}

void GpuSetup::wait() {
  if (!started_) return;
  if (thread_.joinable()) {
    const auto t = Clock::now();
    thread_.join();
    waited_ = since(t);
  }
  if (error_) std::rethrow_exception(error_);
}

std::vector<RasterResult> rasterizeCharts(gpu::CounterRaster* raster, uint32_t imageSize,
                                          const std::vector<const RasterChart*>& charts, double density,
                                          size_t& submits, unsigned threads) {
  const size_t n = charts.size();
  std::vector<RasterResult> out(n);
  if (n == 0) return out;
  struct TileOf { uint32_t w, h; };
  std::vector<TileOf> dims(n);
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec2 s = charts[i]->size;
    double d = density;
    const double m = std::max(s.x, s.y);
    // A tile keeps a one-texel margin on each side so that no chart reaches its neighbour.
    if (m * d > double(imageSize) - 4.0) d = (double(imageSize) - 4.0) / m;
    out[i].density = d;
    dims[i] = {uint32_t(std::ceil(s.x * d)) + 2, uint32_t(std::ceil(s.y * d)) + 2};
    out[i].rectTexels = (s.x * d) * (s.y * d);
  }
  // Shelves in order of decreasing tile height (stable, so deterministic).
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return dims[a].h > dims[b].h; });

  // Shelves of a strip about as wide as the square root of the tiles' area: a strip as wide as
  // the image lets each shelf's first (tallest) tile set its height over thousands of texels of
  // shorter ones, and the image to clear, read back and reduce was about twice the tiles' area.
  double tilesArea = 0;
  uint32_t widest = 1;
  for (size_t i = 0; i < n; ++i) tilesArea += double(dims[i].w) * dims[i].h, widest = std::max(widest, dims[i].w);
  const uint32_t strip = uint32_t(std::clamp(std::ceil(std::sqrt(tilesArea * 1.15)), double(widest), double(imageSize)));

  std::vector<glm::vec2> corners;
  std::vector<gpu::Tile> tiles;
  std::vector<uint32_t> members;
  std::vector<size_t> firstCorner;  // per member, its first corner in `corners` (CPU path)
  uint32_t x = 0, y = 0, shelf = 0, usedW = 0, usedH = 0;
  auto flush = [&] {
    if (members.empty()) return;
    if (raster) {
      // The counter image only needs to cover what this batch used.
      const std::vector<gpu::TileStats> st =
          raster->countTiles(corners, std::max(usedW, 1u), std::max(usedH, 1u), gpu::Coverage::Centre, tiles);
      ++submits;
      for (size_t k = 0; k < members.size(); ++k) out[members[k]].used = st[k].used, out[members[k]].overlap = st[k].overlap;
    } else {
      // Tiles never overlap and a chart's triangles lie inside its tile (one texel of margin),
      // so the whole image's counts restricted to a tile are those of its own chart.
      firstCorner.push_back(corners.size());
      parallelFor(members.size(), threads, [&](size_t k) {
        const gpu::Tile& t = tiles[k];
        std::vector<uint32_t> counts(size_t(t.width) * t.height, 0);
        const std::span<const glm::vec2> own(corners.data() + firstCorner[k], firstCorner[k + 1] - firstCorner[k]);
        gpu::addTrianglesCpuWindow(own, t, gpu::Coverage::Centre, counts);
        uint32_t used = 0, overlap = 0;
        for (uint32_t c : counts) used += c >= 1, overlap += c >= 2;
        out[members[k]].used = used, out[members[k]].overlap = overlap;
      });
    }
    corners.clear(), tiles.clear(), members.clear(), firstCorner.clear();
    x = y = shelf = usedW = usedH = 0;
  };
  for (uint32_t i : order) {
    const TileOf t = dims[i];
    if (x + t.w > strip) x = 0, y += shelf, shelf = 0;
    if (y + t.h > imageSize) {
      flush();
    }
    const gpu::Tile tile{x, y, t.w, t.h};
    const float d = float(out[i].density);
    const glm::vec2 o(float(x + 1), float(y + 1));
    firstCorner.push_back(corners.size());
    for (const glm::vec2& c : charts[i]->corners) corners.push_back(c * d + o);
    tiles.push_back(tile);
    members.push_back(i);
    x += t.w;
    shelf = std::max(shelf, t.h);
    usedW = std::max(usedW, x);
    usedH = std::max(usedH, y + t.h);
  }
  flush();
  return out;
}

}  // namespace radatlas::atlas
