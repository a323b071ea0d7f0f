#include "host/frame/stripes.h"

#include <algorithm>

namespace bc {

std::vector<Stripe> plan_stripes(int width, int height, std::uint64_t budget_bytes) {
  const std::uint64_t row_bytes = std::uint64_t(std::max(width, 1)) * kStripeBytesPerPixel;
  const int rows =
      static_cast<int>(std::clamp<std::uint64_t>(budget_bytes / row_bytes, 1, std::uint64_t(std::max(height, 1))));
  std::vector<Stripe> out;
  for (int y = 0; y < height; y += rows) out.push_back({y, std::min(rows, height - y)});
  return out;
}

TileRect clip_to_stripe(const TileRect& rect, const Stripe& stripe) {
  const int y0 = std::max(rect.y, stripe.y0);
  const int y1 = std::min(rect.y + rect.height, stripe.y0 + stripe.rows);
  if (rect.empty() || y1 <= y0) return {rect.x, y0, 0, 0};
  return {rect.x, y0, rect.width, y1 - y0};
}

TileRect in_stripe(TileRect rect, const Stripe& stripe) {
  rect.y -= stripe.y0;
  return rect;
}

}  // namespace bc
