#pragma once
// A min-heap of bricks by a fixed rank (the policy's priority order), with lazy deletion:
// a brick whose condition lapsed is dropped when it reaches the top. Insertion is idempotent,
// so the scheduler re-offers a brick whenever its state may have made it eligible. Every
// operation is O(log n).
#include <cstdint>
#include <functional>
#include <queue>
#include <vector>

#include "scheduler/visibility_dag.h"

namespace bc::sched {

class RankHeap {
 public:
  // rank_of[b]: brick b's position in priority order; brick_at[r]: its inverse.
  RankHeap(const std::vector<std::int32_t>& rank_of, const std::vector<BrickId>& brick_at)
      : rank_of_(&rank_of), brick_at_(&brick_at), member_(rank_of.size(), 0) {}

  void insert(BrickId b) {
    if (member_[b]) return;
    member_[b] = 1;
    heap_.push((*rank_of_)[b]);
  }

  // The best brick for which still_valid(b) holds, dropping the stale ones above it.
  template <class Valid>
  BrickId top(Valid still_valid) {
    while (!heap_.empty()) {
      const BrickId b = (*brick_at_)[heap_.top()];
      if (still_valid(b)) return b;
      pop();
    }
    return kNoBrick;
  }

  void pop() {
    member_[(*brick_at_)[heap_.top()]] = 0;
    heap_.pop();
  }

  bool empty() const { return heap_.empty(); }

 private:
  const std::vector<std::int32_t>* rank_of_;
  const std::vector<BrickId>* brick_at_;
  std::vector<std::uint8_t> member_;
  std::priority_queue<std::int32_t, std::vector<std::int32_t>, std::greater<>> heap_;
};

}  // namespace bc::sched
