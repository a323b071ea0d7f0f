#pragma once
// Bricks by the policy's rank, with exact membership, for dispatches that pass over many
// bricks at once (issue #12): a segment tree over ranks counting members and keeping, per
// subtree, the least of two values per member (for speculable bricks, the latest expected
// composite time of their fronts, and that again only while none is overdue). Every query
// and update is O(log n).
#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace bc::sched {

class RankTree {
 public:
  explicit RankTree(std::int32_t n) {
    while (size_ < n) size_ *= 2;
    count_.assign(2 * static_cast<std::size_t>(size_), 0);
    least_[0].assign(2 * static_cast<std::size_t>(size_), kInf);
    least_[1].assign(2 * static_cast<std::size_t>(size_), kInf);
  }

  bool member(std::int32_t r) const { return count_[size_ + r] != 0; }

  // Rank r in (with values v0, v1) or out.
  void set(std::int32_t r, bool in, double v0, double v1) {
    std::size_t i = static_cast<std::size_t>(size_ + r);
    count_[i] = in ? 1 : 0;
    least_[0][i] = in ? v0 : kInf;
    least_[1][i] = in ? v1 : kInf;
    for (i /= 2; i >= 1; i /= 2) {
      count_[i] = count_[2 * i] + count_[2 * i + 1];
      for (auto& v : least_) v[i] = std::min(v[2 * i], v[2 * i + 1]);
    }
  }

  // The smallest member rank >= from, or -1.
  std::int32_t first_from(std::int32_t from) const {
    return find(1, 0, size_, from, [&](std::size_t i) { return count_[i] != 0; });
  }

  // The smallest member rank >= from whose value `which` is < x, or -1.
  std::int32_t first_below_from(std::int32_t from, int which, double x) const {
    return find(1, 0, size_, from, [&](std::size_t i) { return least_[which][i] < x; });
  }

  // Members with rank >= from.
  std::int32_t count_from(std::int32_t from) const {
    std::int32_t before = 0;
    for (std::size_t i = static_cast<std::size_t>(size_ + from); i > 1; i /= 2)
      if (i & 1) before += count_[i - 1];
    return count_[1] - before;
  }

  // The rank of the k-th member (k >= 1) with rank >= from; k <= count_from(from).
  std::int32_t kth_from(std::int32_t from, std::int32_t k) const {
    k += count_[1] - count_from(from);
    std::size_t i = 1;
    while (i < static_cast<std::size_t>(size_)) {
      if (count_[2 * i] >= k) {
        i = 2 * i;
      } else {
        k -= count_[2 * i];
        i = 2 * i + 1;
      }
    }
    return static_cast<std::int32_t>(i) - size_;
  }

  std::int32_t size() const { return size_; }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  // First leaf >= from in node i (covering [lo, hi)) whose subtree passes `ok`.
  template <class Ok>
  std::int32_t find(std::size_t i, std::int32_t lo, std::int32_t hi, std::int32_t from, const Ok& ok) const {
    if (hi <= from || !ok(i)) return -1;
    if (hi - lo == 1) return lo;
    const std::int32_t mid = (lo + hi) / 2;
    const std::int32_t left = find(2 * i, lo, mid, from, ok);
    return left >= 0 ? left : find(2 * i + 1, mid, hi, from, ok);
  }

  std::int32_t size_ = 1;
  std::vector<std::int32_t> count_;
  std::vector<double> least_[2];
};

}  // namespace bc::sched
