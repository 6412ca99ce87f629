#include "core/png.h"

#include <stb/stb_image_write.h>

namespace radatlas {

std::vector<uint8_t> encodePngRgba(const uint8_t* rgba, uint32_t width, uint32_t height) {
  // stb reads the filter from a global: set once, before the first encoding of the process (a
  // static's initialisation runs once, and other threads wait for it).
  static const bool paeth = [] {
    stbi_write_force_png_filter = 4;
    return true;
  }();
  (void)paeth;
  std::vector<uint8_t> png;
  auto sink = [](void* ctx, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(ctx);
    out->insert(out->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  };
  if (!stbi_write_png_to_func(sink, &png, int(width), int(height), 4, rgba, int(width) * 4)) return {};
  return png;
}

}  // namespace radatlas
