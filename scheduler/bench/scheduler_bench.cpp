// Cost per scheduling decision at 32^3 bricks and hundreds of agents: a whole frame is
// driven through the Scheduler (every agent returns its job in turn, tiles are composited at
// once), and the time is divided by the decisions made.
#include <benchmark/benchmark.h>

#include <deque>

#include "scheduler/scheduler.h"

namespace {

using namespace bc::sched;

// edge_costs: the last layer of bricks on each axis is half full (a volume that is no multiple
// of the brick size), so bricks have 8 different costs.
void frame(benchmark::State& state, const char* policy, bool edge_costs = false) {
  const int side = static_cast<int>(state.range(0));
  const int agents = static_cast<int>(state.range(1));
  const VisibilityDag dag(GridShape{{side, side, side}},
                          Viewpoint{false, {side / 2.0 + 0.3, -1.5, side * 0.7}, {0, 0, 1}});
  std::int64_t decisions = 0;
  for (auto _ : state) {
    SchedulerConfig cfg;
    cfg.policy = parse_policy(policy);
    cfg.tile_bytes.assign(dag.brick_count(), 1 << 20);
    if (edge_costs) {
      for (BrickId b = 0; b < dag.brick_count(); ++b) {
        double c = 1;
        for (int axis = 0; axis < 3; ++axis)
          if (dag.shape().index(b)[axis] == side - 1) c *= 0.5;
        cfg.brick_cost.push_back(c);
      }
    }
    cfg.held_budget_bytes = 8ull << 20;
    Scheduler s(dag, cfg);
    std::vector<Decision> out;
    std::deque<std::pair<BrickId, AgentId>> running;  // results return in send order
    double t = 0;
    auto absorb = [&] {
      for (std::size_t i = 0; i < out.size(); ++i) {
        const Decision d = out[i];
        if (d.kind == Decision::Kind::kSend) running.push_back({d.brick, d.agent});
        if (d.kind == Decision::Kind::kComposite) s.handle(t, Event::composited(d.brick), out);
      }
      decisions += static_cast<std::int64_t>(out.size());
      out.clear();
    };
    for (AgentId a = 0; a < agents; ++a) {
      s.handle(t, Event::joined(a, 1.0 + (a % 4)), out);
      absorb();
    }
    while (!s.done() && !running.empty()) {
      t += 0.01;
      const auto [b, a] = running.front();
      running.pop_front();
      s.handle(t, Event::result(b, a), out);
      absorb();
    }
    if (!s.done()) state.SkipWithError("frame did not finish");
  }
  state.counters["decisions"] =
      benchmark::Counter(static_cast<double>(decisions), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetItemsProcessed(decisions);
}

void BM_Sequential(benchmark::State& s) { frame(s, "sequential"); }
void BM_Dynamic(benchmark::State& s) { frame(s, "dynamic"); }
void BM_DynamicEh(benchmark::State& s) { frame(s, "dynamic-eh"); }
void BM_CriticalPath(benchmark::State& s) { frame(s, "critical-path"); }
void BM_SpeedAware(benchmark::State& s) { frame(s, "speed-aware"); }
void BM_Speculative(benchmark::State& s) { frame(s, "speculative"); }
void BM_Backup(benchmark::State& s) { frame(s, "backup"); }
void BM_Combined(benchmark::State& s) { frame(s, "combined"); }
void BM_CombinedEdgeCosts(benchmark::State& s) { frame(s, "combined", true); }

}  // namespace

// Grid side (32: 32768 bricks), agents (issue #12: every policy <= 5 us per decision at 4096).
#define BRICKCAST_AGENTS(b) b->Args({32, 256})->Args({32, 1024})->Args({32, 4096})->Unit(benchmark::kMillisecond)
BRICKCAST_AGENTS(BENCHMARK(BM_Sequential));
BRICKCAST_AGENTS(BENCHMARK(BM_Dynamic));
BRICKCAST_AGENTS(BENCHMARK(BM_DynamicEh));
BRICKCAST_AGENTS(BENCHMARK(BM_CriticalPath));
BRICKCAST_AGENTS(BENCHMARK(BM_SpeedAware));
BRICKCAST_AGENTS(BENCHMARK(BM_Speculative));
BRICKCAST_AGENTS(BENCHMARK(BM_Backup));
BRICKCAST_AGENTS(BENCHMARK(BM_Combined));
BRICKCAST_AGENTS(BENCHMARK(BM_CombinedEdgeCosts));

BENCHMARK_MAIN();
