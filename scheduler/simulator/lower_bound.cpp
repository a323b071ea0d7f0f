#include "scheduler/simulator/lower_bound.h"

#include <algorithm>
#include <functional>
#include <map>
#include <numeric>
#include <set>

namespace bc::sched::sim {

namespace {

// Agents that behave alike (speed, join, loss, owner's schedule) count once in the searches.
std::vector<const AgentSpec*> distinct_agents(const Scenario& s) {
  std::vector<const AgentSpec*> out;
  auto same = [](const AgentSpec& a, const AgentSpec& b) {
    const auto& x = a.availability.unavailable();
    const auto& y = b.availability.unavailable();
    return a.seconds_per_cost == b.seconds_per_cost && a.join_at == b.join_at && a.lost_at == b.lost_at &&
           x.size() == y.size() && std::equal(x.begin(), x.end(), y.begin(), [](const Interval& p, const Interval& q) {
             return p.begin == q.begin && p.end == q.end;
           });
  };
  for (const AgentSpec& a : s.agents)
    if (std::none_of(out.begin(), out.end(), [&](const AgentSpec* o) { return same(*o, a); })) out.push_back(&a);
  return out;
}

// The earliest time any agent finishes `work_cost` of work that may start at `ready`.
double earliest_finish(const std::vector<const AgentSpec*>& agents, double ready, double work_cost, double send_s) {
  double best = kNever;
  for (const AgentSpec* a : agents) {
    const double start = std::max(ready, a->join_at) + send_s;
    const double end = a->availability.finish_time(start, work_cost * a->seconds_per_cost);
    if (end <= a->lost_at) best = std::min(best, end);
  }
  return best;
}

}  // namespace

LowerBounds lower_bounds(const Scenario& s) {
  LowerBounds lb;
  const std::int32_t n = s.grid.brick_count();
  std::vector<char> skipped(n, 0);
  for (BrickId b : s.skip) skipped[b] = 1;
  double work = 0, min_cost = kNever, min_return = kNever;
  std::int64_t jobs = 0;
  for (BrickId b = 0; b < n; ++b) {
    if (skipped[b]) continue;
    ++jobs;
    work += s.brick_cost[b];
    min_cost = std::min(min_cost, s.brick_cost[b]);
    min_return = std::min(min_return, s.return_transfer_s(b));
  }
  if (jobs == 0) return lb;
  const auto agents = distinct_agents(s);
  const double send = s.send_transfer_s();
  const double tail = min_return + s.composite_s;  // after the last unit of work

  // Capacity: bisect for the first T at which sum over agents of available seconds / spc >= work.
  auto capacity = [&](double t) {
    double c = 0;
    for (const AgentSpec& a : s.agents) {
      const double from = a.join_at + send, to = std::min(t, a.lost_at);
      c += a.availability.available_between(from, to) / a.seconds_per_cost;
    }
    return c;
  };
  double lo = 0, hi = 1;
  while (capacity(hi) < work && hi < 1e15) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-9 * hi; ++i)
    ((capacity(0.5 * (lo + hi)) >= work) ? hi : lo) = 0.5 * (lo + hi);
  lb.capacity = hi + tail;

  // Indivisible bricks. A brick runs on one agent at a time, so the k costliest bricks get at
  // most the k largest agent capacities; for every k the sum of those must cover the k
  // costliest costs (the uniform-machines bound, with owners' schedules). Each condition is
  // monotone in T, so one bisection finds the first T that meets them all. k = n is the
  // capacity bound again; k small binds pools of few fast agents and costly bricks.
  std::vector<double> costs;
  for (BrickId b = 0; b < n; ++b)
    if (!skipped[b]) costs.push_back(s.brick_cost[b]);
  std::sort(costs.begin(), costs.end(), std::greater<>());
  std::vector<double> need(costs.size());
  std::partial_sum(costs.begin(), costs.end(), need.begin());
  // Whole bricks: an agent finishes at most as many bricks as the cheapest ones its capacity
  // covers, and together they must finish all of them (binds pools of equal bricks on equal
  // agents, where n bricks on m agents take ceil(n / m) rounds, not n / m).
  std::vector<double> cheapest(costs.rbegin(), costs.rend());
  std::partial_sum(cheapest.begin(), cheapest.end(), cheapest.begin());
  std::vector<double> caps(s.agents.size());
  auto covers = [&](double t) {
    std::size_t whole = 0;
    for (std::size_t a = 0; a < s.agents.size(); ++a) {
      const AgentSpec& ag = s.agents[a];
      caps[a] = ag.availability.available_between(ag.join_at + send, std::min(t, ag.lost_at)) / ag.seconds_per_cost;
      whole += static_cast<std::size_t>(std::upper_bound(cheapest.begin(), cheapest.end(), caps[a] * (1 + 1e-12)) -
                                        cheapest.begin());
    }
    if (whole < cheapest.size()) return false;
    std::sort(caps.begin(), caps.end(), std::greater<>());
    double have = 0;
    for (std::size_t k = 0; k < need.size(); ++k) {
      if (k < caps.size()) have += caps[k];
      if (have < need[k] * (1 - 1e-12)) return false;
    }
    return true;
  };
  lo = 0;
  hi = std::max(1.0, lb.capacity);
  while (!covers(hi) && hi < 1e15) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-9 * hi; ++i) (covers(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
  lb.indivisible = hi + tail;

  const double fastest_first = earliest_finish(agents, 0, min_cost, send);
  if (s.submissions_per_s > 0) {
    const double last_submission = static_cast<double>(jobs - 1) / s.submissions_per_s;
    lb.submission = earliest_finish(agents, last_submission, min_cost, send) + tail;
  }
  for (BrickId b = 0; b < n; ++b)
    if (!skipped[b])
      lb.costliest_brick = std::max(lb.costliest_brick, earliest_finish(agents, 0, s.brick_cost[b], send) +
                                                            s.return_transfer_s(b) + s.composite_s);
  lb.compositing = fastest_first + min_return + static_cast<double>(jobs) * s.composite_s;
  lb.all_policies = std::max({lb.capacity, lb.indivisible, lb.submission, lb.costliest_brick, lb.compositing});

  // Critical path: composited time of each brick, in visibility order.
  const VisibilityDag dag(s.grid, s.view);
  std::vector<double> done(n, 0);
  for (BrickId b : dag.topological_order()) {
    double ready = 0;
    for (BrickId f : dag.front(b))
      if (f != kNoBrick) ready = std::max(ready, done[f]);
    if (skipped[b]) {
      done[b] = 0;  // skipped at the start: it clears its back neighbours at once
      continue;
    }
    done[b] = earliest_finish(agents, ready, s.brick_cost[b], send) + s.return_transfer_s(b) + s.composite_s;
    lb.critical_path = std::max(lb.critical_path, done[b]);
  }
  return lb;
}

}  // namespace bc::sched::sim
