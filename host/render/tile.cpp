#include "host/render/tile.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/gtc/packing.hpp>

namespace bc {

Tile crop_to_visible(Tile tile) {
  const std::size_t bpp = bytes_per_pixel(tile.format);
  const int w = tile.rect.width, h = tile.rect.height;
  if (w <= 0 || h <= 0) return tile;
  // Pixels are compared as whole words: 16, 8 or 4 bytes, zero exactly when every channel is.
  auto zero = [&](int x, int y) {
    const std::byte* p = tile.pixels.data() + (std::size_t(y) * w + x) * bpp;
    std::uint32_t word[4] = {0, 0, 0, 0};
    std::memcpy(word, p, bpp);
    return (word[0] | word[1] | word[2] | word[3]) == 0;
  };
  int x0 = w, x1 = -1, y0 = h, y1 = -1;
  for (int y = 0; y < h; ++y) {
    int l = 0;
    while (l < w && zero(l, y)) ++l;
    if (l == w) continue;  // a transparent row
    int r = w - 1;
    while (r > l && zero(r, y)) --r;
    x0 = std::min(x0, l), x1 = std::max(x1, r);
    y0 = std::min(y0, y), y1 = y;
  }
  if (x1 < 0) x0 = x1 = y0 = y1 = 0;  // all transparent: one pixel
  if (x0 == 0 && y0 == 0 && x1 == w - 1 && y1 == h - 1) return tile;
  Tile out;
  out.format = tile.format;
  out.rect = {tile.rect.x + x0, tile.rect.y + y0, x1 - x0 + 1, y1 - y0 + 1};
  out.pixels.resize(std::size_t(out.rect.pixel_count()) * bpp);
  for (int y = y0; y <= y1; ++y)
    std::memcpy(out.pixels.data() + std::size_t(y - y0) * out.rect.width * bpp,
                tile.pixels.data() + (std::size_t(y) * w + x0) * bpp, std::size_t(out.rect.width) * bpp);
  return out;
}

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

std::array<float, 4> TileView::pixel(std::int64_t i) const {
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

bool TileView::values_within(float lo, float hi) const {
  const std::int64_t n = rect.pixel_count();
  if (format == TileFormat::RGBA32F && pixels.size() == std::size_t(n) * 16) {
    // The manager checks every tile it receives: one pass over the floats, without a branch a
    // value, so that it vectorises (a NaN fails both comparisons, an infinity one of them).
    bool ok = true;
    for (std::size_t i = 0; i < std::size_t(n) * 4; ++i) {
      float v;
      std::memcpy(&v, pixels.data() + 4 * i, 4);
      ok &= (v >= lo) & (v <= hi);
    }
    return ok;
  }
  for (std::int64_t i = 0; i < n; ++i)
    for (float v : pixel(i))
      if (!(v >= lo && v <= hi)) return false;
  return true;
}

}  // namespace bc
