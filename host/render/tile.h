#pragma once
// The tile format (contract §5): premultiplied RGBA over a pixel rectangle, in one of three pixel
// encodings. The single definition of how tiles are laid out and encoded; renderers write it,
// compositors and the wire protocol read it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "host/scene/scene.h"

namespace bc {

struct TileRect {
  int x = 0, y = 0;  // top-left pixel, row 0 at the top
  int width = 0, height = 0;
  bool empty() const { return width <= 0 || height <= 0; }
  std::int64_t pixel_count() const { return std::int64_t(width) * height; }
  bool operator==(const TileRect&) const = default;
};

constexpr std::size_t bytes_per_pixel(TileFormat f) {
  switch (f) {
    case TileFormat::RGBA32F:
      return 16;
    case TileFormat::RGBA16F:
      return 8;
    case TileFormat::RGBA8:
      return 4;
  }
  return 0;
}

// A tile's pixels where they already lie (a received message, a held buffer): what compositors
// and checks read, so that the manager composites a tile without copying it first.
struct TileView {
  TileRect rect;
  TileFormat format = TileFormat::RGBA32F;
  std::span<const std::byte> pixels;  // row-major over rect, bytes_per_pixel(format) each

  // The premultiplied rgba of pixel i (row-major within rect).
  std::array<float, 4> pixel(std::int64_t i) const;
  // Whether every decoded value v is finite with lo <= v <= hi (NaN and infinities are not).
  bool values_within(float lo, float hi) const;
};

struct Tile {
  TileRect rect;
  TileFormat format = TileFormat::RGBA32F;
  std::vector<std::byte> pixels;  // row-major over rect, bytes_per_pixel(format) each

  // Stores premultiplied rgba, one float quadruple per pixel of rect, in `format`.
  static Tile encode(const TileRect& rect, TileFormat format, std::span<const float> rgba);
  operator TileView() const { return {rect, format, pixels}; }
  std::array<float, 4> pixel(std::int64_t i) const { return TileView(*this).pixel(i); }
  bool values_within(float lo, float hi) const { return TileView(*this).values_within(lo, hi); }
};

// contract §5: the smallest sub-rectangle of the tile holding every pixel with a non-zero
// byte, with those pixels (at least one pixel: an all-transparent tile keeps its first). The
// pixels dropped are (0, 0, 0, 0) and compositing them changes nothing, so an agent sends this:
// an empty border costs neither bytes nor compositing.
Tile crop_to_visible(Tile tile);

// Whether `inner` is a non-empty rectangle inside `outer`.
inline bool rect_within(const TileRect& inner, const TileRect& outer) {
  return !inner.empty() && inner.x >= outer.x && inner.y >= outer.y && inner.x + inner.width <= outer.x + outer.width &&
         inner.y + inner.height <= outer.y + outer.height;
}

}  // namespace bc
