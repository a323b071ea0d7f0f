#pragma once
// The split of a volume's cells into cubic bricks of `b` cells a side (contract §5), and which
// grid points each brick owns (contract §4) and reads. Brick id = i + bx*(j + by*k), as in the
// scheduler and the trace format.
#include <array>
#include <cstdint>

#include "host/volume/grid_box.h"

namespace bc {

// contract §13: the grid points per axis of pyramid level `level`, n_l - 1 = ceil((n - 1) / 2^l)
// (halving the cells level by level, odd counts rounded up, comes to the same).
Index3 level_dims(const Index3& dims, int level);

class BrickGrid {
 public:
  BrickGrid(const Index3& dims, std::int64_t brick_size);

  const Index3& dims() const { return dims_; }
  std::int64_t brick_size() const { return b_; }
  const Index3& counts() const { return counts_; }
  std::int64_t brick_count() const { return counts_[0] * counts_[1] * counts_[2]; }

  std::int64_t id(const Index3& brick) const { return brick[0] + counts_[0] * (brick[1] + counts_[1] * brick[2]); }
  Index3 index(std::int64_t id) const {
    return {id % counts_[0], (id / counts_[0]) % counts_[1], id / (counts_[0] * counts_[1])};
  }

  // Cell range [a, min(a+b, dims-1)) on each axis; as a box of grid-unit bounds it is also the
  // brick's geometric extent [a, a+b] (clipped) used for tiles and ownership.
  GridBox cells(const Index3& brick) const;

  // Grid points the brick's samples read: a .. a+b (clipped), plus `ghost` more layers on each
  // side where they exist (gradients need one).
  GridBox points(const Index3& brick, int ghost = 0) const;

  // contract §13 at pyramid level `level` (level_dims below): the level's cells covering the
  // brick's box [a / 2^l, min(a + b, dims - 1) / 2^l] (outward to whole cells), and the points
  // they read plus `ghost` level-l layers, clipped. Level 0 gives cells() and points().
  GridBox level_cells(const Index3& brick, int level) const;
  GridBox points(const Index3& brick, int ghost, int level) const;

  // True when the brick is the last on `axis`, so it also owns g = dims-1 (contract §4).
  bool is_last(const Index3& brick, int axis) const { return brick[axis] == counts_[axis] - 1; }

 private:
  Index3 dims_;
  std::int64_t b_;
  Index3 counts_;
};

}  // namespace bc
