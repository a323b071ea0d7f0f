#include "scheduler/simulator/availability.h"

#include <algorithm>

namespace bc::sched::sim {

Availability::Availability(std::vector<Interval> unavailable) : intervals_(std::move(unavailable)) { normalise(); }

void Availability::add(Interval iv) {
  intervals_.push_back(iv);
  normalise();
}

void Availability::normalise() {
  std::erase_if(intervals_, [](const Interval& iv) { return !(iv.end > iv.begin); });
  std::sort(intervals_.begin(), intervals_.end(),
            [](const Interval& a, const Interval& b) { return a.begin < b.begin; });
  std::vector<Interval> merged;
  for (const Interval& iv : intervals_) {
    if (!merged.empty() && iv.begin <= merged.back().end)
      merged.back().end = std::max(merged.back().end, iv.end);
    else
      merged.push_back(iv);
  }
  intervals_ = std::move(merged);
  prefix_.assign(intervals_.size() + 1, 0.0);
  for (std::size_t i = 0; i < intervals_.size(); ++i)
    prefix_[i + 1] = prefix_[i] + (intervals_[i].end - intervals_[i].begin);
}

bool Availability::available_at(double t) const {
  auto it = std::upper_bound(intervals_.begin(), intervals_.end(), t,
                             [](double x, const Interval& iv) { return x < iv.end; });
  return it == intervals_.end() || t < it->begin;
}

double Availability::finish_time(double start, double work) const {
  // First interval that ends after `start`; walk forward, spending work in the gaps.
  auto it = std::upper_bound(intervals_.begin(), intervals_.end(), start,
                             [](double x, const Interval& iv) { return x < iv.end; });
  double t = start;
  for (; it != intervals_.end(); ++it) {
    if (t < it->begin) {
      const double gap = it->begin - t;
      if (work <= gap) return t + work;
      work -= gap;
    }
    t = std::max(t, it->end);
  }
  return t + work;
}

double Availability::unavailable_before(double t) const {
  auto it = std::upper_bound(intervals_.begin(), intervals_.end(), t,
                             [](double x, const Interval& iv) { return x < iv.begin; });
  const std::size_t i = static_cast<std::size_t>(it - intervals_.begin());  // intervals starting at or before t
  if (i == 0) return 0;
  const Interval& last = intervals_[i - 1];
  return prefix_[i - 1] + (std::min(t, last.end) - last.begin);
}

double Availability::available_between(double a, double b) const {
  if (!(b > a)) return 0;
  return (b - a) - (unavailable_before(b) - unavailable_before(a));
}

}  // namespace bc::sched::sim
