#include "host/render/tile_footprint.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bc {

TileRect tile_footprint(const FrameSetup& frame, const BrickGrid& grid, const Index3& brick) {
  const int w = frame.image.width, h = frame.image.height;
  const GridBox cells = grid.cells(brick);
  double xmin = std::numeric_limits<double>::infinity(), ymin = xmin;
  double xmax = -xmin, ymax = -xmin;
  for (int c = 0; c < 8; ++c) {
    glm::dvec3 g;
    for (int a = 0; a < 3; ++a) g[a] = static_cast<double>((c >> a) & 1 ? cells.hi[a] : cells.lo[a]);
    const glm::dvec3 p = frame.volume.origin + g * frame.volume.spacing;
    const auto q = frame.rays.project(p);
    // A corner at or behind the eye's plane: the brick may cover any pixel.
    if (!q.in_front) return TileRect{0, 0, w, h};
    xmin = std::min(xmin, q.x), xmax = std::max(xmax, q.x);
    ymin = std::min(ymin, q.y), ymax = std::max(ymax, q.y);
  }
  // Pixels whose centres (x + 0.5 in pixel space, i.e. x here) fall in the box, padded by 1.
  const double lo_x = std::ceil(xmin) - 1, hi_x = std::floor(xmax) + 1;
  const double lo_y = std::ceil(ymin) - 1, hi_y = std::floor(ymax) + 1;
  const int x0 = static_cast<int>(std::clamp(lo_x, 0.0, double(w)));
  const int x1 = static_cast<int>(std::clamp(hi_x + 1, 0.0, double(w)));
  const int y0 = static_cast<int>(std::clamp(lo_y, 0.0, double(h)));
  const int y1 = static_cast<int>(std::clamp(hi_y + 1, 0.0, double(h)));
  if (x1 <= x0 || y1 <= y0) return TileRect{x0, y0, 0, 0};
  return TileRect{x0, y0, x1 - x0, y1 - y0};
}

}  // namespace bc
