#pragma once
// A float RGBA image: premultiplied colour and alpha before the background (contract §5).
#include <array>
#include <vector>

namespace bc {

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgba;  // row-major, row 0 at the top, 4 floats per pixel

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(static_cast<std::size_t>(w) * h * 4, 0.0f) {}
  float* pixel(int x, int y) { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
  const float* pixel(int x, int y) const { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
};

// Largest absolute difference over every channel of two images of the same size.
double max_abs_difference(const Image& a, const Image& b);

}  // namespace bc
