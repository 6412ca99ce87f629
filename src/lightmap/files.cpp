// Lightmap files: half-float RGBA OpenEXR with every mip level (tiled, MIPMAP_LEVELS,
// ROUND_DOWN), and an 8-bit sRGB PNG preview. Both are written by the output rules of
// core/file.h (a temporary beside the target, renamed), so a reader never sees a partial file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <ImfArray.h>
#include <ImfHeader.h>
#include <ImfRgbaFile.h>
#include <ImfTiledRgbaFile.h>
#include <ImfTileDescription.h>
#include <ImfCompression.h>
#include <Iex.h>
#include <unistd.h>

#include "core/png.h"

#include "core/file.h"
#include "radatlas/lightmap.h"

namespace radatlas {

namespace {

uint8_t srgb8(float linear) {
  if (!(linear > 0.0f)) return 0;  // also NaN
  if (linear >= 1.0f) return 255;
  float s = linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
  return uint8_t(std::lround(std::clamp(s, 0.0f, 1.0f) * 255.0f));
}

void checkLevels(const std::string& path, const Lightmap& lm) {
  if (lm.levels.empty() || lm.levels[0].width == 0 || lm.levels[0].height == 0)
    throw Error(path + ": lightmap '" + lm.group + "' is empty");
  for (size_t k = 0; k < lm.levels.size(); ++k) {
    const LightmapLevel& l = lm.levels[k];
    uint32_t w = std::max(1u, lm.levels[0].width >> k), h = std::max(1u, lm.levels[0].height >> k);
    if (l.width != w || l.height != h || l.texels.size() != size_t(w) * h)
      throw Error(path + ": lightmap level " + std::to_string(k) + " has size " + std::to_string(l.width) + "x" +
                  std::to_string(l.height) + " and " + std::to_string(l.texels.size()) + " texels, expected " +
                  std::to_string(w) + "x" + std::to_string(h) + " and " + std::to_string(size_t(w) * h));
  }
}

void fill(Imf::Array2D<Imf::Rgba>& px, const LightmapLevel& l) {
  px.resizeErase(l.height, l.width);
  for (uint32_t j = 0; j < l.height; ++j)
    for (uint32_t i = 0; i < l.width; ++i) {
      const glm::vec4& v = l.texels[size_t(j) * l.width + i];
      // Past the half range a texel would read as inf: the largest half instead (and 0 for NaN).
      auto c = [](float x) { return x > 0.0f ? std::min(x, kLightmapExrMax) : 0.0f; };
      px[j][i] = Imf::Rgba(c(v.x), c(v.y), c(v.z), c(v.w));
    }
}

}  // namespace

void writeLightmapExr(const std::string& path, const Lightmap& lm) {
  checkLevels(path, lm);
  const uint32_t w = lm.levels[0].width, h = lm.levels[0].height;
  uint32_t fullChain = 1;
  while ((std::max(w, h) >> fullChain) > 0) ++fullChain;
  const bool mips = lm.levels.size() > 1;
  if (mips && lm.levels.size() != fullChain)
    throw Error(path + ": lightmap has " + std::to_string(lm.levels.size()) + " levels, a full chain has " +
                std::to_string(fullChain));
  // OpenEXR opens the file by name itself: the output rules (core/file.h) hand it a temporary.
  writeFileAtomicWith(path, [&](const std::string& tmp) {
    try {
      {
        Imf::Header header{int(w), int(h)};
        header.compression() = Imf::ZIP_COMPRESSION;
        const uint32_t tile = 64;
        // No worker threads: the file's bytes must not depend on the machine.
        Imf::TiledRgbaOutputFile out(tmp.c_str(), header, Imf::WRITE_RGBA, tile, tile,
                                     mips ? Imf::MIPMAP_LEVELS : Imf::ONE_LEVEL, Imf::ROUND_DOWN, 0);
        for (size_t k = 0; k < lm.levels.size(); ++k) {
          const LightmapLevel& l = lm.levels[k];
          Imf::Array2D<Imf::Rgba> px;
          fill(px, l);
          out.setFrameBuffer(&px[0][0], 1, l.width);
          out.writeTiles(0, out.numXTiles(int(k)) - 1, 0, out.numYTiles(int(k)) - 1, int(k));
        }
      }
      // OpenEXR writes the tile offset table in the file's destructor and swallows errors there
      // (a full disk): read the table back, so that a truncated file is never renamed into place.
      Imf::TiledRgbaInputFile check(tmp.c_str(), 0);
      if (!check.isComplete()) throw Error("cannot write EXR: the file is incomplete after writing", Error::System);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw Error(std::string("cannot write EXR: ") + e.what(), Error::System);
    }
  });
}

Lightmap readLightmapExr(const std::string& path) {
  Lightmap lm;
  lm.group = std::filesystem::path(path).stem().string();
  if (lm.group.rfind("lightmap_", 0) == 0) lm.group = lm.group.substr(9);
  auto allocate = [](LightmapLevel& l) {
    l.texels.resize(size_t(l.width) * l.height);
    return Imf::Array2D<Imf::Rgba>(l.height, l.width);
  };
  try {
    if (!std::filesystem::exists(path)) throw Error(path + ": no such file");
    bool tiled = false;
    {
      Imf::RgbaInputFile probe(path.c_str());
      tiled = probe.header().hasTileDescription();
    }
    auto store = [](LightmapLevel& l, Imf::Array2D<Imf::Rgba>& px) {
      for (uint32_t j = 0; j < l.height; ++j)
        for (uint32_t i = 0; i < l.width; ++i) {
          const Imf::Rgba& p = px[j][i];
          l.texels[size_t(j) * l.width + i] = glm::vec4(float(p.r), float(p.g), float(p.b), float(p.a));
        }
    };
    if (tiled) {
      Imf::TiledRgbaInputFile in(path.c_str());
      int levels = in.levelMode() == Imf::MIPMAP_LEVELS ? in.numLevels() : 1;
      if (in.levelMode() == Imf::RIPMAP_LEVELS) throw Error(path + ": ripmapped EXR is not a lightmap");
      for (int k = 0; k < levels; ++k) {
        LightmapLevel l;
        l.width = uint32_t(in.levelWidth(k));
        l.height = uint32_t(in.levelHeight(k));
        const Imath::Box2i dw = in.dataWindowForLevel(k);
        Imf::Array2D<Imf::Rgba> px = allocate(l);
        in.setFrameBuffer(&px[0][0] - dw.min.x - size_t(dw.min.y) * l.width, 1, l.width);
        in.readTiles(0, in.numXTiles(k) - 1, 0, in.numYTiles(k) - 1, k);
        store(l, px);
        lm.levels.push_back(std::move(l));
      }
    } else {
      Imf::RgbaInputFile in(path.c_str());
      const Imath::Box2i dw = in.dataWindow();
      LightmapLevel l;
      l.width = uint32_t(dw.max.x - dw.min.x + 1);
      l.height = uint32_t(dw.max.y - dw.min.y + 1);
      Imf::Array2D<Imf::Rgba> px = allocate(l);
      in.setFrameBuffer(&px[0][0] - dw.min.x - size_t(dw.min.y) * l.width, 1, l.width);
      in.readPixels(dw.min.y, dw.max.y);
      store(l, px);
      lm.levels.push_back(std::move(l));
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (auto nl = what.find('\n'); nl != std::string::npos) what.resize(nl);
    throw Error(path + ": cannot read EXR: " + what);
  }
  return lm;
}

std::vector<uint8_t> encodeLightmapPng(const Lightmap& lm, float exposure) {
  if (lm.levels.empty() || lm.levels[0].width == 0 || lm.levels[0].height == 0)
    throw Error("lightmap '" + lm.group + "' is empty");
  if (!std::isfinite(exposure) || exposure < 0) throw Error("encodeLightmapPng: exposure must be a finite number >= 0");
  const LightmapLevel& l = lm.levels[0];
  if (l.texels.size() != size_t(l.width) * l.height)
    throw Error("lightmap '" + lm.group + "': level 0 has " + std::to_string(l.texels.size()) + " texels for its " +
                std::to_string(l.width) + "x" + std::to_string(l.height));
  std::vector<uint8_t> rgba(size_t(l.width) * l.height * 4);
  for (size_t t = 0; t < l.texels.size(); ++t) {
    const glm::vec4& v = l.texels[t];
    rgba[4 * t + 0] = srgb8(v.x * exposure);
    rgba[4 * t + 1] = srgb8(v.y * exposure);
    rgba[4 * t + 2] = srgb8(v.z * exposure);
    rgba[4 * t + 3] = 255;
  }
  std::vector<uint8_t> png = encodePngRgba(rgba.data(), l.width, l.height);
  if (png.empty()) throw Error("lightmap '" + lm.group + "': PNG encoding failed", Error::System);
  return png;
}

void writeLightmapPng(const std::string& path, const Lightmap& lm, float exposure) {
  std::vector<uint8_t> png = encodeLightmapPng(lm, exposure);
  writeFileAtomic(path, png.data(), png.size());
}

}  // namespace radatlas
