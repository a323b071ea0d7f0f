#include "host/composite/cpu_compositor.h"

#include <cstring>
#include <stdexcept>

namespace bc {

void CpuCompositor::begin(int width, int height) { image_ = Image(width, height); }

void CpuCompositor::composite(const TileView& tile) {
  const TileRect& r = tile.rect;
  if (r.x < 0 || r.y < 0 || r.x + r.width > image_.width || r.y + r.height > image_.height)
    throw std::invalid_argument("CpuCompositor: tile outside the image");
  const bool floats = tile.format == TileFormat::RGBA32F && tile.pixels.size() == std::size_t(r.pixel_count()) * 16;
  for (int y = 0; y < r.height; ++y) {
    float* dst = image_.pixel(r.x, r.y + y);
    if (floats) {
      // rgba32f (contract §5.1: the float's bits) read in place: the same sums as decoding
      // each pixel, without a call and a switch a pixel (the manager composites every tile).
      const std::byte* row = tile.pixels.data() + std::size_t(y) * std::size_t(r.width) * 16;
      for (int x = 0; x < r.width; ++x, dst += 4) {
        float src[4];
        std::memcpy(src, row + std::size_t(x) * 16, 16);
        const float t = 1.0f - dst[3];
        for (int c = 0; c < 4; ++c) dst[c] += t * src[c];
      }
      continue;
    }
    for (int x = 0; x < r.width; ++x, dst += 4) {
      const auto src = tile.pixel(std::int64_t(y) * r.width + x);
      const float t = 1.0f - dst[3];
      for (int c = 0; c < 4; ++c) dst[c] += t * src[c];
    }
  }
}

void CpuCompositor::read_alpha(const TileRect& r, std::span<float> alpha) {
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) alpha[std::size_t(y) * r.width + x] = image_.pixel(r.x + x, r.y + y)[3];
}

Image CpuCompositor::finish() { return std::move(image_); }

}  // namespace bc
