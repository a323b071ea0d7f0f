#include "host/render/tile.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/gtc/packing.hpp>

namespace bc {

Tile Tile::encode(const TileRect& rect, TileFormat format, std::span<const float> rgba) {
  Tile t;
  t.rect = rect;
  t.format = format;
  const std::size_t n = static_cast<std::size_t>(rect.pixel_count());
  t.pixels.resize(n * bytes_per_pixel(format));
  switch (format) {
    case TileFormat::RGBA32F:
      std::memcpy(t.pixels.data(), rgba.data(), n * 16);
      break;
    case TileFormat::RGBA16F:
      for (std::size_t i = 0; i < 4 * n; ++i) {
        const std::uint16_t h = glm::packHalf1x16(rgba[i]);
        std::memcpy(t.pixels.data() + 2 * i, &h, 2);
      }
      break;
    case TileFormat::RGBA8:
      for (std::size_t i = 0; i < 4 * n; ++i)
        t.pixels[i] = static_cast<std::byte>(std::lround(std::clamp(rgba[i], 0.0f, 1.0f) * 255.0f));
      break;
  }
  return t;
}

std::array<float, 4> Tile::pixel(std::int64_t i) const {
  std::array<float, 4> out{};
  const std::byte* p = pixels.data() + i * bytes_per_pixel(format);
  switch (format) {
    case TileFormat::RGBA32F:
      std::memcpy(out.data(), p, 16);
      break;
    case TileFormat::RGBA16F:
      for (int c = 0; c < 4; ++c) {
        std::uint16_t h;
        std::memcpy(&h, p + 2 * c, 2);
        out[c] = glm::unpackHalf1x16(h);
      }
      break;
    case TileFormat::RGBA8:
      for (int c = 0; c < 4; ++c) out[c] = static_cast<float>(std::to_integer<int>(p[c])) / 255.0f;
      break;
  }
  return out;
}

}  // namespace bc
