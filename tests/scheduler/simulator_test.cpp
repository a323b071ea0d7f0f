// The simulator on random scenarios under every policy, each trace checked by the
// independent checker; determinism; the paper's Table 2 ordering; lower bounds that hold.
#include <gtest/gtest.h>

#include <random>

#include <nlohmann/json.hpp>

#include "scheduler/error.h"
#include "scheduler/simulator/clairvoyant.h"
#include "scheduler/simulator/lower_bound.h"
#include "scheduler/simulator/random_pool.h"
#include "scheduler/simulator/report.h"
#include "scheduler/simulator/simulator.h"
#include "tests/scheduler/trace_checker.h"

namespace bc::sched::sim {
namespace {

using nlohmann::json;

class Recorder : public TraceSink {
 public:
  void record(const json& line) override { lines.push_back(line); }
  std::vector<json> lines;
};

// A random scenario: grid, eye inside or outside (or an orthographic direction), an agent
// mix with owners' schedules, losses, rate limits, compositing time, budgets and skips.
json random_scenario(std::mt19937& rng) {
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto pick = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  json s;
  const int g[3] = {pick(1, 5), pick(1, 5), pick(1, 4)};
  const int n = g[0] * g[1] * g[2];
  s["grid"] = {g[0], g[1], g[2]};
  if (pick(0, 3) == 0) {
    s["direction"] = {pick(-1, 1), pick(-1, 1), pick(0, 1) ? 1 : -1};
  } else {
    const bool inside = pick(0, 1);
    s["eye"] = json::array();
    for (int a = 0; a < 3; ++a) s["eye"].push_back(inside ? uni(0, g[a]) : uni(-2, g[a] + 2));
  }
  json costs = json::array();
  for (int b = 0; b < n; ++b) costs.push_back(uni(0.5, 2));
  s["brick_cost"] = costs;
  json agents = json::array();
  const int groups = pick(1, 4);
  for (int i = 0; i < groups; ++i) {
    json a{{"count", pick(1, 5)}, {"seconds_per_cost", uni(1, 8)}};
    const int avail = pick(0, 3);
    if (avail == 1)
      a["availability"] = {
          {"periodic", {{"period", uni(5, 30)}, {"unavailable", uni(1, 4)}, {"offset_step", uni(0, 3)}}}};
    if (avail == 2)
      a["availability"] = {{"random", {{"mean_available", uni(5, 20)}, {"mean_unavailable", uni(1, 10)}}}};
    if (avail == 3) a["availability"] = {{"unavailable", {{uni(0, 5), uni(5, 20)}}}};
    if (i > 0 && pick(0, 3) == 0) a["lost_at"] = uni(0, 20);  // group 0 is never lost
    if (i > 0 && pick(0, 3) == 0) a["join_at"] = uni(0, 10);
    agents.push_back(a);
  }
  s["agents"] = agents;
  s["transfer"] = {{"latency_s", pick(0, 1) * uni(0, 0.5)},
                   {"tile_bytes", pick(1, 4) * 1000},
                   {"brick_bytes", 1000},
                   {"bandwidth_bytes_per_s", 1e4}};
  if (pick(0, 1)) s["submissions_per_s"] = uni(0.5, 4);
  if (pick(0, 1)) s["composite_s"] = uni(0, 0.3);
  if (pick(0, 1)) s["held_tile_budget_bytes"] = pick(0, 6) * 1000;
  s["manager_knows_owner"] = pick(0, 1) == 1;
  s["loss_detection_s"] = uni(0, 3);
  if (pick(0, 2) == 0) s["pause_on_jobs"] = {{"jobs", {pick(1, 5), pick(6, 12)}}, {"seconds", uni(1, 30)}};
  if (pick(0, 2) == 0 && n > 2) s["skip"] = {pick(0, n - 1)};
  s["seed"] = pick(0, 1000);
  return s;
}

TEST(Simulator, EveryPolicyObeysEveryInvariantOnRandomScenarios) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 200; ++trial) {
    const json doc = random_scenario(rng);
    const Scenario s = parse_scenario(doc, "random-" + std::to_string(trial));
    for (const std::string& name : policy_names()) {
      Recorder trace;
      PolicyResult r;
      try {
        r = simulate(s, parse_policy(name), &trace);
      } catch (const bc::sched::Error& e) {
        FAIL() << e.what() << "\n" << doc.dump();
      }
      const auto errors = bc::test::check_trace(trace.lines);
      ASSERT_TRUE(errors.empty()) << doc.dump() << "\n" << errors.front() << " (" << errors.size() << " in all)";
      EXPECT_LE(r.peak_held_bytes, s.held_budget_bytes);
      const LowerBounds lb = lower_bounds(s);
      if (s.pause_on_jobs.empty()) {  // job-number pauses are outside the bounds' knowledge: they only add time
        EXPECT_GE(r.makespan, lb.all_policies - 1e-6)
            << name << " beat the bound valid for every policy: " << doc.dump();
        const PolicyConfig p = parse_policy(name);
        if (!p.exception_handling && !p.speculation) {
          EXPECT_GE(r.makespan, lb.critical_path - 1e-6)
              << name << " holds no tiles yet beat the critical path: " << doc.dump();
        }
      }
    }
  }
}

TEST(Simulator, SameSeedGivesTheSameTraceAndAnotherSeedAnotherSchedule) {
  std::mt19937 rng(5);
  json doc = random_scenario(rng);
  doc["agents"] = json::array({{{"count", 4},
                                {"seconds_per_cost", 2},
                                {"availability", {{"random", {{"mean_available", 10}, {"mean_unavailable", 5}}}}}}});
  const std::uint64_t one = 1, two = 2;
  auto run = [&](const std::uint64_t* seed) {
    Recorder t;
    simulate(parse_scenario(doc, "seeded", seed), parse_policy("combined"), &t);
    return json(t.lines).dump();
  };
  EXPECT_EQ(run(&one), run(&one));
  EXPECT_NE(run(&one), run(&two));
}

TEST(Simulator, PaperTable2DynamicBeatsSequential) {
  for (const char* file : {"/table2-5x5x4.json", "/table2-10x10x1.json"}) {
    const Scenario s = load_scenario(std::string(BRICKCAST_SCENARIO_DIR) + file);
    const double seq = simulate(s, parse_policy("sequential")).makespan;
    const double dyn = simulate(s, parse_policy("dynamic")).makespan;
    EXPECT_LT(dyn, seq) << file;
  }
}

// Issue #17: on the paper's scenarios `combined` is no worse than before it (Table 2: 7875 s
// on 5x5x4 and 8250 s on 10x10x1; at the all-policy bound on section 5.3, within the 5 s
// it needs with section 5.4's pauses). The owners of the Table 2 reconstruction switch on a
// 125 s lattice, so a straggler rule that moves one backup moves these by 250-500 s.
TEST(Simulator, CombinedIsNoWorseThanBeforeIssue17OnThePapersScenarios) {
  struct Pin {
    const char* file;
    double at_most_over_bound;  // makespan - all-policy bound, seconds
    double at_most;             // makespan, seconds
  };
  const Pin pins[] = {{"/table2-5x5x4.json", 1e9, 7875},     {"/table2-10x10x1.json", 1e9, 8250},
                      {"/section5.3-60s.json", 0, 1e9},      {"/section5.3-120s.json", 0, 1e9},
                      {"/section5.3-180s.json", 0, 1e9},     {"/section5.4-pause0.json", 0, 1e9},
                      {"/section5.4-pause120.json", 5, 1e9}, {"/section5.4-pause480.json", 5, 1e9}};
  for (const Pin& pin : pins) {
    const Scenario s = load_scenario(std::string(BRICKCAST_SCENARIO_DIR) + pin.file);
    const double bound = lower_bounds(s).all_policies;
    const double makespan = simulate(s, parse_policy("combined")).makespan;
    EXPECT_LE(makespan, pin.at_most + 1e-6) << pin.file;
    EXPECT_LE(makespan, bound + pin.at_most_over_bound + 1e-6) << pin.file << " (bound " << bound << " s)";
  }
}

TEST(Simulator, EveryShippedScenarioRunsAndTheBestPolicyHoldsWithinTheBudget) {
  for (const char* file :
       {"/table2-5x5x4.json", "/table2-10x10x1.json", "/section5.3-60s.json", "/section5.3-120s.json",
        "/section5.3-180s.json", "/section5.4-pause0.json", "/section5.4-pause120.json", "/section5.4-pause480.json"}) {
    const Scenario s = load_scenario(std::string(BRICKCAST_SCENARIO_DIR) + file);
    Recorder trace;
    const Report r = run_policies(s, {"sequential", "dynamic", "combined"}, &trace);
    const auto runs = bc::test::split_runs(trace.lines);
    ASSERT_EQ(runs.size(), 3u) << file << ": one trace per policy run";
    for (const auto& run : runs) {
      const auto errors = bc::test::check_trace(run);
      EXPECT_TRUE(errors.empty()) << file << ": " << (errors.empty() ? "" : errors.front());
    }
    for (const PolicyResult& p : r.results)
      EXPECT_GE(p.makespan, r.bounds.all_policies - 1e-6) << file << " " << p.policy;
  }
}

TEST(Simulator, OwnersScheduleDelaysAJobByExactlyTheInterruption) {
  const json doc = {{"grid", {1, 1, 1}},
                    {"eye", {-1, -1, -1}},
                    {"brick_cost", 10},
                    {"agents", {{{"seconds_per_cost", 1}, {"availability", {{"unavailable", {{2, 7}}}}}}}}};
  const PolicyResult r = simulate(parse_scenario(doc, "pause"), parse_policy("dynamic"));
  EXPECT_DOUBLE_EQ(r.makespan, 15);
  EXPECT_NEAR(r.utilisation, 10.0 / 10.0, 1e-12) << "computing 10 s of the 10 s available";
}

TEST(Simulator, ScenarioErrorsNameTheFileTheKeyAndTheValue) {
  const json good = {{"grid", {2, 2, 2}}, {"eye", {-1, -1, -1}}, {"agents", {{{"seconds_per_cost", 1}}}}};
  EXPECT_NO_THROW(parse_scenario(good, "s.json"));
  auto message = [](const json& doc) {
    try {
      parse_scenario(doc, "s.json");
    } catch (const bc::sched::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  json bad = good;
  bad["agents"][0]["seconds_per_cost"] = -3;
  EXPECT_NE(message(bad).find("s.json"), std::string::npos);
  EXPECT_NE(message(bad).find("agents[0].seconds_per_cost"), std::string::npos) << message(bad);
  EXPECT_NE(message(bad).find("-3"), std::string::npos);
  bad = good;
  bad["grdi"] = 1;
  EXPECT_NE(message(bad).find("'grdi' is not a known key"), std::string::npos) << message(bad);
  bad = good;
  bad["brick_cost"] = {1, 2};
  EXPECT_NE(message(bad).find("2 entries for 8 bricks"), std::string::npos) << message(bad);
  bad = good;
  bad["direction"] = {0, 0, 1};
  EXPECT_NE(message(bad).find("exactly one of"), std::string::npos) << message(bad);
}

TEST(Simulator, InformedManagerSendsNoJobToAnAgentPausedWhenItJoins) {
  // Agent 0 (the fastest) is taken by its owner from t = 0 to 100; the manager knows. It must
  // not get a job before it is back, under any policy.
  const json doc = {{"grid", {2, 2, 1}},
                    {"eye", {-1, -1, -1}},
                    {"agents",
                     {{{"name", "fast"}, {"seconds_per_cost", 1}, {"availability", {{"unavailable", {{0, 100}}}}}},
                      {{"name", "slow"}, {"count", 2}, {"seconds_per_cost", 5}}}},
                    {"manager_knows_owner", true}};
  const Scenario s = parse_scenario(doc, "paused-at-start");
  for (const std::string& name : policy_names()) {
    Recorder trace;
    simulate(s, parse_policy(name), &trace);
    for (const json& l : trace.lines)
      if (l["event"] == "send" && l["agent"] == 0) {
        EXPECT_GE(l["t"].get<double>(), 100.0) << name << ": " << l.dump();
      }
    EXPECT_TRUE(bc::test::check_trace(trace.lines).empty()) << name;
  }
}

TEST(Simulator, WithOracleJobTimesABlindManagerSeesWhichAgentItsOwnerHas) {
  // Two independent bricks; the fast agent is taken by its owner from t = 0 to 100 and the
  // manager is not told: it looks idle and fastest, so it gets the second brick. The what-if
  // key tells the manager each agent's real time for a job sent now (101 s there), so the
  // brick waits for the slow agent instead (done at 10 s) and the taken one gets nothing.
  json doc = {{"grid", {2, 1, 1}},
              {"direction", {0, 0, 1}},
              {"agents",
               {{{"name", "slow"}, {"seconds_per_cost", 5}},
                {{"name", "fast"}, {"seconds_per_cost", 1}, {"availability", {{"unavailable", {{0, 100}}}}}}}},
              {"manager_knows_owner", false}};
  for (const bool oracle : {false, true}) {
    doc["oracle_job_times"] = oracle;
    Recorder trace;
    simulate(parse_scenario(doc, "oracle"), parse_policy("combined:measured_speed=false"), &trace);
    int to_taken = 0;
    for (const json& l : trace.lines) to_taken += l["event"] == "send" && l["agent"] == 1;
    EXPECT_EQ(to_taken > 0, !oracle) << (oracle ? "with" : "without") << " the oracle";
    EXPECT_TRUE(bc::test::check_trace(trace.lines).empty());
  }
}

TEST(Simulator, TraceStartSaysTheCopiesAndJobsPerAgentACheckerMayAllow) {
  const json doc = {{"grid", {2, 1, 1}}, {"eye", {-1, -1, -1}}, {"agents", {{{"count", 2}, {"seconds_per_cost", 1}}}}};
  Recorder trace;
  simulate(parse_scenario(doc, "start"), parse_policy("combined"), &trace);
  const json& start = trace.lines.front();
  EXPECT_EQ(start["max_copies"], 5);
  ASSERT_EQ(start["agents"].size(), 2u);
  for (const json& a : start["agents"]) EXPECT_EQ(a["inflight"], 1);
}

TEST(RandomPool, TheBoundNeverExceedsAClairvoyantScheduleThatKeepsTheBudget) {
  // A clairvoyant list schedule is a feasible schedule (when it keeps the held-tile budget), so
  // the bound valid for every policy may not exceed it; and on the random pools it comes within
  // 2 x of the bound (docs/scheduling.md: the tail is not a loose bound).
  int kept = 0;
  for (std::uint64_t seed : {1, 2})
    for (int i = 0; i < 200; ++i) {
      const json doc = random_pool(seed, i);
      const Scenario s = parse_scenario(doc, doc["name"].get<std::string>());
      const ClairvoyantSchedule c = clairvoyant_schedule(s);
      if (c.makespan == kNever) continue;
      ++kept;
      const double bound = lower_bounds(s).all_policies;
      EXPECT_LE(bound, c.makespan * (1 + 1e-9)) << s.name;
      EXPECT_LT(c.makespan, 2 * bound) << s.name;
    }
  EXPECT_GE(kept, 390);
  // By hand: 3 bricks in a row, one agent at 2 s a cost, nothing else: 6 s, nothing held.
  const Scenario row = parse_scenario(json::parse(R"({"grid": [3, 1, 1], "eye": [-1, 0.5, 0.5],
      "agents": [{"count": 1, "seconds_per_cost": 2}], "brick_cost": 1})"),
                                      "row");
  EXPECT_DOUBLE_EQ(clairvoyant_schedule(row).makespan, 6);
  EXPECT_EQ(clairvoyant_schedule(row).peak_held_tiles, 0);
}

TEST(RandomPool, SameSeedAndIndexGiveTheSameScenarioAndTheSetCoversTheIssuesSpace) {
  EXPECT_EQ(random_pool(3, 17).dump(), random_pool(3, 17).dump());
  EXPECT_NE(random_pool(3, 17).dump(), random_pool(3, 18).dump());
  EXPECT_NE(random_pool(3, 17).dump(), random_pool(4, 17).dump());
  // The same run, pool by pool, from a scenario parsed twice.
  const Scenario a = parse_scenario(random_pool(3, 17), "a"), b = parse_scenario(random_pool(3, 17), "b");
  EXPECT_EQ(simulate(a, parse_policy("combined")).makespan, simulate(b, parse_policy("combined")).makespan);

  int flat = 0, blind = 0, informed = 0, interrupted = 0, classes[4] = {0, 0, 0, 0};
  int min_agents = 1000, max_agents = 0, min_budget = 1000, max_budget = 0, max_bricks = 0;
  for (int i = 0; i < 200; ++i) {
    const json doc = random_pool(1, i);
    const Scenario s = parse_scenario(doc, "pool");  // every pool is a valid scenario
    flat += s.grid.counts[2] == 1;
    (s.manager_knows_owner ? informed : blind) += 1;
    ++classes[doc["agents"].size()];
    interrupted += std::any_of(s.agents.begin(), s.agents.end(),
                               [](const AgentSpec& x) { return !x.availability.unavailable().empty(); });
    min_agents = std::min<int>(min_agents, static_cast<int>(s.agents.size()));
    max_agents = std::max<int>(max_agents, static_cast<int>(s.agents.size()));
    const int budget = static_cast<int>(s.held_budget_bytes / s.tile_bytes[0]);
    min_budget = std::min(min_budget, budget);
    max_budget = std::max(max_budget, budget);
    max_bricks = std::max(max_bricks, s.grid.brick_count());
  }
  EXPECT_GT(flat, 20);
  EXPECT_GT(blind, 50);
  EXPECT_GT(informed, 50);
  EXPECT_GT(interrupted, 100);
  for (int c = 1; c <= 3; ++c) EXPECT_GT(classes[c], 20) << c << " speed classes";
  EXPECT_LE(min_agents, 4);
  EXPECT_GE(max_agents, 30);
  EXPECT_LE(min_budget, 5);
  EXPECT_GE(max_budget, 50);
  EXPECT_GE(max_bricks, 200);
}

}  // namespace
}  // namespace bc::sched::sim
