#pragma once
// The median of a growing set of numbers, O(log n) per insertion (two heaps).
#include <functional>
#include <queue>
#include <vector>

namespace bc::sched {

class RunningMedian {
 public:
  void add(double x) {
    if (low_.empty() || x <= low_.top())
      low_.push(x);
    else
      high_.push(x);
    if (low_.size() > high_.size() + 1) {
      high_.push(low_.top());
      low_.pop();
    } else if (high_.size() > low_.size()) {
      low_.push(high_.top());
      high_.pop();
    }
  }
  bool empty() const { return low_.empty(); }
  std::size_t size() const { return low_.size() + high_.size(); }
  double median() const {
    if (low_.size() > high_.size()) return low_.top();
    return 0.5 * (low_.top() + high_.top());
  }

 private:
  std::priority_queue<double> low_;                                        // the smaller half
  std::priority_queue<double, std::vector<double>, std::greater<>> high_;  // the larger half
};

}  // namespace bc::sched
