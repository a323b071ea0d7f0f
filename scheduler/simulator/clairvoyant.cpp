#include "scheduler/simulator/clairvoyant.h"

#include <algorithm>
#include <functional>
#include <queue>
#include <utility>

namespace bc::sched::sim {

namespace {

// Composites tiles arriving at `arrive` as soon as combinable, one compositor; the makespan
// and the peak number of tiles held (arrived before combinable).
ClairvoyantSchedule composite(const Scenario& s, const VisibilityDag& dag, const std::vector<double>& arrive,
                              const std::vector<char>& skipped) {
  const int n = dag.brick_count();
  std::vector<int> left(n, 0);
  std::vector<double> fronts_done(n, 0);
  for (BrickId b = 0; b < n; ++b)
    for (BrickId f : dag.front(b))
      if (f != kNoBrick) ++left[b];
  using Item = std::pair<double, BrickId>;  // (when combinable and back, brick): ties in id order
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  for (BrickId b = 0; b < n; ++b)
    if (left[b] == 0) q.push({arrive[b], b});
  double free = 0, makespan = 0;
  std::vector<std::pair<double, int>> held;  // +1 at arrival, -1 once combinable
  while (!q.empty()) {
    const auto [ready, b] = q.top();
    q.pop();
    double done = fronts_done[b];  // a skipped brick clears its back neighbours at once
    if (!skipped[b]) {
      done = std::max(ready, free) + s.composite_s;
      free = done;
      makespan = std::max(makespan, done);
      if (fronts_done[b] > arrive[b]) {
        held.push_back({arrive[b], +1});
        held.push_back({fronts_done[b], -1});
      }
    }
    for (BrickId c : dag.back(b)) {
      if (c == kNoBrick) continue;
      fronts_done[c] = std::max(fronts_done[c], done);
      if (--left[c] == 0) q.push({std::max(arrive[c], fronts_done[c]), c});
    }
  }
  std::sort(held.begin(), held.end());  // at one instant, a release before an arrival
  int now = 0, peak = 0;
  for (const auto& [t, d] : held) peak = std::max(peak, now += d);
  return {makespan, peak};
}

}  // namespace

ClairvoyantSchedule clairvoyant_schedule(const Scenario& s) {
  const VisibilityDag dag(s.grid, s.view);
  const int n = dag.brick_count();
  std::vector<char> skipped(n, 0);
  for (BrickId b : s.skip) skipped[b] = 1;
  const std::vector<BrickId> topo = dag.topological_order();
  std::vector<double> chain(n, 0);  // costliest chain of back neighbours from the brick on
  for (auto it = topo.rbegin(); it != topo.rend(); ++it) {
    double m = 0;
    for (BrickId c : dag.back(*it))
      if (c != kNoBrick) m = std::max(m, chain[c]);
    chain[*it] = m + (skipped[*it] ? 0 : s.brick_cost[*it]);
  }
  std::vector<std::vector<BrickId>> orders(3, topo);
  std::stable_sort(orders[1].begin(), orders[1].end(), [&](BrickId a, BrickId b) {
    return dag.level(a) != dag.level(b) ? dag.level(a) < dag.level(b) : s.brick_cost[a] > s.brick_cost[b];
  });
  std::stable_sort(orders[2].begin(), orders[2].end(), [&](BrickId a, BrickId b) { return chain[a] > chain[b]; });
  std::size_t budget_tiles = 0;  // tiles of the pools' one size that fit the budget
  std::uint64_t tile = 0;
  for (BrickId b = 0; b < n; ++b) tile = std::max(tile, s.tile_bytes[b]);
  budget_tiles = tile == 0 ? n : static_cast<std::size_t>(s.held_budget_bytes / tile);

  ClairvoyantSchedule best;
  // no_hold: a brick finishes no earlier than its front neighbours arrive (the agent waits), so
  // nothing is ever held; else each brick finishes as early as it can.
  for (const bool no_hold : {false, true})
    for (const auto& order : orders) {
      std::vector<double> free_at(s.agents.size(), 0), arrive(n, 0);
      for (BrickId b : order) {
        if (skipped[b]) continue;
        double not_before = 0;
        if (no_hold)
          for (BrickId f : dag.front(b))
            if (f != kNoBrick) not_before = std::max(not_before, arrive[f] - s.return_transfer_s(b));
        double best_end = kNever, best_raw = -kNever;
        std::size_t pick = s.agents.size();
        for (std::size_t a = 0; a < s.agents.size(); ++a) {
          const AgentSpec& ag = s.agents[a];
          const double start = std::max(free_at[a], ag.join_at) + s.send_transfer_s();
          const double raw = ag.availability.finish_time(start, s.brick_cost[b] * ag.seconds_per_cost);
          if (raw > ag.lost_at) continue;
          const double end = std::max(raw, not_before);
          // The earliest end; among equal ends, the agent that would have been free last.
          if (end < best_end || (end == best_end && raw > best_raw)) {
            best_end = end;
            best_raw = raw;
            pick = a;
          }
        }
        if (pick == s.agents.size()) return {};  // no agent can finish it
        free_at[pick] = best_end;
        arrive[b] = best_end + s.return_transfer_s(b);
      }
      const ClairvoyantSchedule c = composite(s, dag, arrive, skipped);
      if (static_cast<std::size_t>(c.peak_held_tiles) <= budget_tiles && c.makespan < best.makespan) best = c;
    }
  return best;
}

}  // namespace bc::sched::sim
