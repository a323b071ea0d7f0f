#pragma once
// The front-neighbour DAG of contract §6 over a regular grid of bricks, for one viewpoint.
// Brick coordinates are in brick units: brick (i, j, k) spans [i, i+1] x [j, j+1] x [k, k+1]
// (the renderer divides grid units by the brick size; a smaller last brick changes nothing,
// since only the comparison with its lower face and its upper face matter).
// Brick id = i + bx*(j + by*k). Knows nothing of volumes, ZeroMQ or Vulkan.
#include <array>
#include <cstdint>
#include <vector>

namespace bc::sched {

using BrickId = std::int32_t;
constexpr BrickId kNoBrick = -1;

struct GridShape {
  std::array<std::int32_t, 3> counts{1, 1, 1};
  std::int32_t brick_count() const { return counts[0] * counts[1] * counts[2]; }
  BrickId id(std::int32_t i, std::int32_t j, std::int32_t k) const { return i + counts[0] * (j + counts[1] * k); }
  std::array<std::int32_t, 3> index(BrickId id) const {
    return {id % counts[0], (id / counts[0]) % counts[1], id / (counts[0] * counts[1])};
  }
};

struct Viewpoint {
  bool orthographic = false;
  std::array<double, 3> eye{0, 0, 0};        // perspective: in brick units
  std::array<double, 3> direction{0, 0, 1};  // orthographic: the view direction (forward)
};

// Obstacle-flag bits (contract §6), in this order: -x, +x, -y, +y, -z, +z. Bit "-x" means the
// front neighbour on x is brick i-1.
enum ObstacleBit : std::uint8_t {
  kMinusX = 1u << 0,
  kPlusX = 1u << 1,
  kMinusY = 1u << 2,
  kPlusY = 1u << 3,
  kMinusZ = 1u << 4,
  kPlusZ = 1u << 5
};

class VisibilityDag {
 public:
  VisibilityDag(GridShape shape, const Viewpoint& view);

  const GridShape& shape() const { return shape_; }
  std::int32_t brick_count() const { return shape_.brick_count(); }

  // Front neighbour on each axis, or kNoBrick.
  const std::array<BrickId, 3>& front(BrickId b) const { return front_[b]; }
  // Bricks whose front neighbour on some axis is `b`, kNoBrick-padded: slot 2*axis + side.
  // Up to two per axis: when the eye lies inside brick b's slab, both neighbours are behind it.
  const std::array<BrickId, 6>& back(BrickId b) const { return back_[b]; }
  // The obstacle flag a brick starts with: one bit per existing front neighbour.
  std::uint8_t initial_flag(BrickId b) const { return initial_flag_[b]; }
  // The bit that compositing brick `front_brick` clears in the flag of its back neighbour on
  // `axis` (front(back)[axis] == front_brick).
  std::uint8_t bit_towards(BrickId back_brick, int axis) const;
  // Longest chain of front neighbours in front of the brick (0 when it has none).
  std::int32_t level(BrickId b) const { return level_[b]; }
  std::int32_t level_count() const { return level_count_; }

  // Every brick, by level then id: one order that only ever composites combinable bricks.
  std::vector<BrickId> topological_order() const;

 private:
  GridShape shape_;
  std::vector<std::array<BrickId, 3>> front_;
  std::vector<std::array<BrickId, 6>> back_;
  std::vector<std::uint8_t> initial_flag_;
  std::vector<std::int32_t> level_;
  std::int32_t level_count_ = 0;
};

}  // namespace bc::sched
