#include "host/volume/brick_grid.h"

#include <algorithm>
#include <string>

#include "host/error.h"

namespace bc {

BrickGrid::BrickGrid(const Index3& dims, std::int64_t brick_size) : dims_(dims), b_(brick_size) {
  if (brick_size < 1) throw Error("render.brick_size: must be >= 1, got " + std::to_string(brick_size));
  for (int a = 0; a < 3; ++a) {
    if (dims[a] < 2) throw Error("volume dims: every axis needs at least 2 grid points");
    counts_[a] = (dims[a] - 1 + b_ - 1) / b_;
  }
}

Index3 level_dims(const Index3& dims, int level) {
  Index3 d;
  for (int a = 0; a < 3; ++a) d[a] = ((dims[a] - 1) + (std::int64_t(1) << level) - 1) / (std::int64_t(1) << level) + 1;
  return d;
}

GridBox BrickGrid::level_cells(const Index3& brick, int level) const {
  const GridBox c = cells(brick);
  const std::int64_t f = std::int64_t(1) << level;
  GridBox box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = c.lo[a] / f;
    box.hi[a] = std::max(box.lo[a] + 1, (c.hi[a] + f - 1) / f);
  }
  return box;
}

GridBox BrickGrid::points(const Index3& brick, int ghost, int level) const {
  if (level == 0) return points(brick, ghost);
  const Index3 n = level_dims(dims_, level);
  GridBox box = level_cells(brick, level);
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = std::max<std::int64_t>(0, box.lo[a] - ghost);
    box.hi[a] = std::min<std::int64_t>(n[a], box.hi[a] + 1 + ghost);
  }
  return box;
}

GridBox BrickGrid::cells(const Index3& brick) const {
  GridBox box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = brick[a] * b_;
    box.hi[a] = std::min(box.lo[a] + b_, dims_[a] - 1);
  }
  return box;
}

GridBox BrickGrid::points(const Index3& brick, int ghost) const {
  GridBox box = cells(brick);
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = std::max<std::int64_t>(0, box.lo[a] - ghost);
    box.hi[a] = std::min<std::int64_t>(dims_[a], box.hi[a] + 1 + ghost);
  }
  return box;
}

}  // namespace bc
