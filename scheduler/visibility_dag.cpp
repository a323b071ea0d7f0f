#include "scheduler/visibility_dag.h"

#include <algorithm>
#include <bit>
#include <stdexcept>

namespace bc::sched {

namespace {

// contract §6: the front neighbour's offset (-1, +1 or 0) on one axis for brick coordinate i.
int front_offset(const Viewpoint& view, int axis, std::int32_t i) {
  if (view.orthographic) {
    const double d = view.direction[axis];
    return d > 0 ? -1 : (d < 0 ? 1 : 0);
  }
  const double e = view.eye[axis];
  if (e < static_cast<double>(i)) return -1;
  if (e >= static_cast<double>(i + 1)) return 1;
  return 0;
}

}  // namespace

VisibilityDag::VisibilityDag(GridShape shape, const Viewpoint& view) : shape_(shape) {
  for (int a = 0; a < 3; ++a)
    if (shape.counts[a] < 1) throw std::invalid_argument("VisibilityDag: brick counts must be >= 1");
  const std::int32_t n = shape_.brick_count();
  front_.assign(n, {kNoBrick, kNoBrick, kNoBrick});
  back_.assign(n, {kNoBrick, kNoBrick, kNoBrick, kNoBrick, kNoBrick, kNoBrick});
  initial_flag_.assign(n, 0);
  level_.assign(n, 0);

  for (BrickId b = 0; b < n; ++b) {
    auto idx = shape_.index(b);
    for (int a = 0; a < 3; ++a) {
      const int off = front_offset(view, a, idx[a]);
      const std::int32_t j = idx[a] + off;
      if (off == 0 || j < 0 || j >= shape_.counts[a]) continue;
      auto nidx = idx;
      nidx[a] = j;
      const BrickId f = shape_.id(nidx[0], nidx[1], nidx[2]);
      front_[b][a] = f;
      initial_flag_[b] |= static_cast<std::uint8_t>(1u << (2 * a + (off > 0 ? 1 : 0)));
    }
  }
  for (BrickId b = 0; b < n; ++b)
    for (int a = 0; a < 3; ++a)
      if (const BrickId f = front_[b][a]; f != kNoBrick) {
        const int side = shape_.index(b)[a] > shape_.index(f)[a] ? 1 : 0;
        back_[f][2 * a + side] = b;
      }

  // Levels by a Kahn pass over the DAG (acyclic by construction: along each axis the front
  // relation moves monotonically towards the eye).
  std::vector<std::uint8_t> pending(n);
  std::vector<BrickId> queue;
  queue.reserve(n);
  for (BrickId b = 0; b < n; ++b) {
    pending[b] = static_cast<std::uint8_t>(std::popcount(initial_flag_[b]));
    if (pending[b] == 0) queue.push_back(b);
  }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const BrickId b = queue[head];
    for (BrickId c : back_[b]) {
      if (c == kNoBrick) continue;
      level_[c] = std::max(level_[c], level_[b] + 1);
      if (--pending[c] == 0) queue.push_back(c);
    }
  }
  if (static_cast<std::int32_t>(queue.size()) != n) throw std::logic_error("VisibilityDag: cycle");
  level_count_ = n ? 1 + *std::max_element(level_.begin(), level_.end()) : 0;
}

std::uint8_t VisibilityDag::bit_towards(BrickId back_brick, int axis) const {
  const BrickId f = front_[back_brick][axis];
  if (f == kNoBrick) return 0;
  const bool plus = shape_.index(f)[axis] > shape_.index(back_brick)[axis];
  return static_cast<std::uint8_t>(1u << (2 * axis + (plus ? 1 : 0)));
}

std::vector<BrickId> VisibilityDag::topological_order() const {
  std::vector<BrickId> order(brick_count());
  for (BrickId b = 0; b < brick_count(); ++b) order[b] = b;
  std::stable_sort(order.begin(), order.end(), [&](BrickId x, BrickId y) { return level_[x] < level_[y]; });
  return order;
}

}  // namespace bc::sched
