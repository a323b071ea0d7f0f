#pragma once
// When an agent's owner lets it compute: a sorted list of disjoint unavailable intervals.
// A job's work advances only while the agent is available (the paper, section 5.1: an
// interrupted job pauses and resumes).
#include <vector>

namespace bc::sched::sim {

struct Interval {
  double begin = 0;
  double end = 0;
};

class Availability {
 public:
  Availability() = default;
  explicit Availability(std::vector<Interval> unavailable);  // any order; overlaps merge

  // Add one more unavailable interval (an owner who turns up while the simulation runs).
  void add(Interval iv);

  bool available_at(double t) const;
  // The time at which `work` seconds of available time, starting at `start`, are done.
  double finish_time(double start, double work) const;
  // Available seconds in [a, b].
  double available_between(double a, double b) const;
  const std::vector<Interval>& unavailable() const { return intervals_; }

 private:
  void normalise();
  double unavailable_before(double t) const;  // unavailable seconds in (-inf, t]

  std::vector<Interval> intervals_;
  std::vector<double> prefix_;  // prefix_[i]: total length of intervals_[0..i)
};

}  // namespace bc::sched::sim
