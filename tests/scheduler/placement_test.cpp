// Issue #12: speed-aware placement through the indexes (a BusyIndex per brick cost when there
// are few, speed classes otherwise) and the dispatch that passes over bricks in bulk (rank
// trees) make exactly the decisions of the definition, a scan over every agent with bricks
// taken one by one from the heaps, on random pools driven event by event.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "scheduler/scheduler.h"

namespace bc::sched {
namespace {

struct Pool {
  std::string policy;
  int costs;  // distinct brick costs; 0: each its own
  int agents;
  int speed_classes;
  bool jitter;  // speeds spread within a class (as measured speeds are)
};

// Drives an indexed and a scanning scheduler with the same events (results back in random
// order at random times, pauses, silences, resumptions, speed changes, losses and rejoins,
// ticks at the wake-ups asked for) and asserts the same decisions after every call.
void same_decisions(std::uint32_t seed, const Pool& p) {
  std::mt19937 rng(seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto pick = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  const GridShape grid{{pick(2, 8), pick(2, 8), pick(1, 5)}};
  const VisibilityDag dag(
      grid, Viewpoint{false, {uni(-2, grid.counts[0] + 2), uni(-2, grid.counts[1] + 2), uni(-2, 7)}, {0, 0, 1}});
  SchedulerConfig cfg;
  cfg.policy = parse_policy(p.policy);
  std::vector<double> kinds;
  for (int k = 0; k < p.costs; ++k) kinds.push_back(uni(0.5, 2));
  for (BrickId b = 0; b < dag.brick_count(); ++b) {
    cfg.brick_cost.push_back(p.costs > 0 ? kinds[pick(0, p.costs - 1)] : uni(0.5, 2));
    cfg.tile_bytes.push_back(static_cast<std::uint64_t>(pick(1, 3)) * 1000);
  }
  cfg.held_budget_bytes = static_cast<std::uint64_t>(pick(1, 12)) * 1000;
  cfg.expected_transfer_s = pick(0, 1) * uni(0, 0.3);
  Scheduler fast(dag, cfg);
  cfg.scan_placement = true;
  Scheduler scan(dag, cfg);

  std::vector<double> class_spc;
  for (int k = 0; k < p.speed_classes; ++k) class_spc.push_back(uni(0.5, 8));
  auto speed = [&] { return class_spc[pick(0, p.speed_classes - 1)] * (p.jitter ? uni(1, 1.3) : 1.0); };
  std::vector<std::pair<BrickId, AgentId>> running;
  std::vector<std::uint8_t> paused(p.agents, 0), lost(p.agents, 0);
  double t = 0;
  int calls = 0;
  auto both = [&](auto call) {
    std::vector<Decision> a, b;
    call(fast, a);
    call(scan, b);
    ASSERT_EQ(a, b) << p.policy << " seed " << seed << " call " << calls;
    ++calls;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const Decision& d = a[i];
      if (d.kind == Decision::Kind::kSend) running.push_back({d.brick, d.agent});
      if (d.kind == Decision::Kind::kCancel) std::erase(running, std::pair{d.brick, d.agent});
      if (d.kind == Decision::Kind::kComposite) {
        std::vector<Decision> ca, cb;
        fast.handle(t, Event::composited(d.brick), ca);
        scan.handle(t, Event::composited(d.brick), cb);
        ASSERT_EQ(ca, cb) << p.policy << " seed " << seed << " composite of " << d.brick;
        a.insert(a.end(), ca.begin(), ca.end());
      }
    }
  };
  auto event = [&](const Event& e) { both([&](Scheduler& s, std::vector<Decision>& out) { s.handle(t, e, out); }); };
  for (AgentId a = 0; a < p.agents; ++a) event(Event::joined(a, speed()));
  while (!fast.done() && calls < 20000 && !::testing::Test::HasFatalFailure()) {
    const auto wake = fast.next_wakeup();
    ASSERT_EQ(wake, scan.next_wakeup());
    const int r = pick(0, 99);
    t += pick(0, 3) == 0 ? 0.0 : uni(0, 0.5);
    if (wake && (running.empty() || r < 10)) {
      t = std::max(t, *wake);
      both([&](Scheduler& s, std::vector<Decision>& out) { s.tick(t, out); });
    } else if (!running.empty() && r < 80) {
      const std::size_t i = static_cast<std::size_t>(pick(0, static_cast<int>(running.size()) - 1));
      const auto [b, a] = running[i];
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
      event(Event::result(b, a));
    } else {
      const AgentId a = pick(0, p.agents - 1);
      if (lost[a]) {
        lost[a] = paused[a] = 0;
        event(Event::joined(a, speed()));
      } else if (paused[a]) {
        paused[a] = 0;
        event(Event::resumed(a));
      } else if (r < 88) {
        paused[a] = 1;
        event(r < 85 ? Event::paused(a) : Event::silent(a));
      } else if (r < 96) {
        event(Event::speed(a, speed()));
      } else {
        lost[a] = 1;
        std::erase_if(running, [&](const auto& job) { return job.second == a; });
        event(Event::lost(a));
      }
    }
    if (running.empty() && !fast.next_wakeup()) {  // nothing would happen: bring everyone back
      for (AgentId a = 0; a < p.agents; ++a) {
        if (lost[a])
          event(Event::joined(a, speed()));
        else if (paused[a])
          event(Event::resumed(a));
        lost[a] = paused[a] = 0;
      }
      if (running.empty() && !fast.next_wakeup()) break;
    }
  }
}

TEST(Placement, IndexedPlacementAndBulkDispatchMakeTheDecisionsOfAScanBrickByBrick) {
  const char* policies[] = {"speed-aware", "speculative", "backup", "combined", "dynamic"};
  std::uint32_t seed = 1;
  for (const char* policy : policies) {
    for (int i = 0; i < 120; ++i, ++seed) {
      const Pool p{policy, i % 4 == 3 ? 0 : i % 4 == 2 ? 3 : 1, 1 + (i * 37) % 120, 1 + (i / 4) % 4, (i / 16) % 2 == 1};
      same_decisions(seed, p);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

}  // namespace
}  // namespace bc::sched
