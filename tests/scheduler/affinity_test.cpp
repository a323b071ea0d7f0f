// Bricks stay where they are (docs/scheduling.md, affinity): across frames a brick goes back to
// the agent that holds it when that costs no more than the scheduler's own choice.
#include <gtest/gtest.h>

#include <queue>
#include <tuple>

#include "scheduler/scheduler.h"

namespace bc::sched {
namespace {

using K = Decision::Kind;

const Viewpoint kCorner{false, {-1, -1, -1}, {0, 0, 1}};  // levels are i + j + k

// One frame on a pool where every job takes `job_s[agent]` seconds: the agents join together at
// t = 0 (as the manager joins a frame's pool); agent i is group groups[i] (the manager numbers a
// frame's agents in the order their scenes became ready, the groups are its processes). Returns,
// per brick, the group whose result was used, and how many of them were home.
struct FrameRun {
  std::vector<AgentId> rendered_by;
  int at_home = 0;
};

FrameRun run_frame(const GridShape& grid, const std::string& policy, const std::vector<std::int32_t>& groups,
                   std::vector<std::int32_t> home, double fetch_s = 0, std::vector<double> job_s = {}) {
  const VisibilityDag dag(grid, kCorner);
  SchedulerConfig cfg;
  cfg.policy = parse_policy(policy);
  cfg.home = home;
  cfg.fetch_s = fetch_s;
  Scheduler s(dag, cfg);
  if (job_s.empty()) job_s.assign(groups.size(), 1.0);
  FrameRun run;
  run.rendered_by.assign(std::size_t(dag.brick_count()), kNoAgent);
  // (done at, sequence, agent, brick): results in time order, ties in the order sent.
  std::priority_queue<std::tuple<double, int, AgentId, BrickId>, std::vector<std::tuple<double, int, AgentId, BrickId>>,
                      std::greater<>>
      results;
  int seq = 0;
  auto carry_out = [&](double t, std::vector<Decision> ds) {
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const Decision d = ds[i];
      if (d.kind == K::kSend) results.push({t + job_s[d.agent], seq++, d.agent, d.brick});
      if (d.kind == K::kComposite) s.handle(t, Event::composited(d.brick), ds);
    }
  };
  std::vector<Event> joins;
  for (AgentId a = 0; a < AgentId(groups.size()); ++a) joins.push_back(Event::joined(a, job_s[a], false, groups[a]));
  std::vector<Decision> ds;
  s.handle_all(0, joins, ds);
  carry_out(0, ds);
  while (!s.done() && !results.empty()) {
    const auto [t, n, a, b] = results.top();
    results.pop();
    if (s.state(b) == BrickState::kInFlight && run.rendered_by[b] == kNoAgent) {
      run.rendered_by[b] = groups[a];
      run.at_home += !home.empty() && home[b] == groups[a];
    }
    std::vector<Decision> ds;
    s.handle(t, Event::result(b, a), ds);
    carry_out(t, ds);
  }
  EXPECT_TRUE(s.done()) << policy;
  return run;
}

std::vector<std::int32_t> as_home(const std::vector<AgentId>& rendered_by) {
  return std::vector<std::int32_t>(rendered_by.begin(), rendered_by.end());
}

TEST(Affinity, OnAnEqualPoolTheSecondFrameSendsEveryBrickToItsPreviousAgent) {
  const GridShape grid{{4, 3, 2}};
  for (const char* policy : {"dynamic", "dynamic-eh", "combined"}) {
    const FrameRun first = run_frame(grid, policy, {0, 1, 2}, {});
    // The next frame's scenes are ready in another order: without affinity the bricks move.
    const FrameRun moved = run_frame(grid, policy, {2, 1, 0}, std::vector<std::int32_t>(grid.brick_count(), kNoGroup));
    EXPECT_NE(moved.rendered_by, first.rendered_by) << policy << ": the test needs a frame that moves bricks";
    const FrameRun second = run_frame(grid, policy, {2, 1, 0}, as_home(first.rendered_by));
    EXPECT_EQ(second.rendered_by, first.rendered_by) << policy;
    EXPECT_EQ(second.at_home, grid.brick_count()) << policy;
  }
}

TEST(Affinity, AFasterAgentKeepsItsBrickUnlessReadingItCostsMoreThanTheDifference) {
  // Agent 0 takes 1 s a brick, agent 1 takes 1.5 s; every brick's home is agent 1. With no fetch
  // cost the faster idle agent wins every tie-free choice; when reading a brick costs 1 s, the
  // holder finishes no later (1.5 <= 1 + 1) and gets it whenever it is idle.
  const GridShape grid{{3, 3, 1}};
  const std::vector<std::int32_t> home(grid.brick_count(), 1);
  const FrameRun strict = run_frame(grid, "dynamic", {0, 1}, home, 0.0, {1.0, 1.5});
  const FrameRun costly = run_frame(grid, "dynamic", {0, 1}, home, 1.0, {1.0, 1.5});
  EXPECT_GT(costly.at_home, strict.at_home);
  EXPECT_EQ(strict.rendered_by[0], 0) << "brick 0 goes first, both idle: the faster agent, reading being free";
  EXPECT_EQ(costly.rendered_by[0], 1) << "brick 0 goes home when reading it costs more than the speed difference";
}

TEST(Affinity, AHomeListOfTheWrongSizeIsRefused) {
  const VisibilityDag dag({{2, 2, 1}}, kCorner);
  SchedulerConfig cfg;
  cfg.home = {0, 1};
  EXPECT_THROW(Scheduler(dag, cfg), std::invalid_argument);
  cfg.home.assign(4, kNoGroup);
  cfg.fetch_s = -1;
  EXPECT_THROW(Scheduler(dag, cfg), std::invalid_argument);
}

}  // namespace
}  // namespace bc::sched
