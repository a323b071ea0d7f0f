#pragma once
// A half-open box of grid-point indices, [lo, hi) on each axis. 64-bit throughout: volumes may
// hold more than 2^32 points.
#include <array>
#include <cstdint>

namespace bc {

using Index3 = std::array<std::int64_t, 3>;

struct GridBox {
  Index3 lo{0, 0, 0};
  Index3 hi{0, 0, 0};

  std::int64_t extent(int axis) const { return hi[axis] - lo[axis]; }
  std::int64_t count() const { return extent(0) * extent(1) * extent(2); }
  bool empty() const { return extent(0) <= 0 || extent(1) <= 0 || extent(2) <= 0; }
  bool operator==(const GridBox&) const = default;
};

}  // namespace bc
