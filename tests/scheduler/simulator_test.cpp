// The simulator on random scenarios under every policy, each trace checked by the
// independent checker; determinism; the paper's Table 2 ordering; lower bounds that hold.
#include <gtest/gtest.h>

#include <random>

#include <nlohmann/json.hpp>

#include "scheduler/error.h"
#include "scheduler/simulator/lower_bound.h"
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
    if (avail == 1) a["availability"] = {{"periodic", {{"period", uni(5, 30)}, {"unavailable", uni(1, 4)}, {"offset_step", uni(0, 3)}}}};
    if (avail == 2) a["availability"] = {{"random", {{"mean_available", uni(5, 20)}, {"mean_unavailable", uni(1, 10)}}}};
    if (avail == 3) a["availability"] = {{"unavailable", {{uni(0, 5), uni(5, 20)}}}};
    if (i > 0 && pick(0, 3) == 0) a["lost_at"] = uni(0, 20);  // group 0 is never lost
    if (i > 0 && pick(0, 3) == 0) a["join_at"] = uni(0, 10);
    agents.push_back(a);
  }
  s["agents"] = agents;
  s["transfer"] = {{"latency_s", pick(0, 1) * uni(0, 0.5)}, {"tile_bytes", pick(1, 4) * 1000}, {"brick_bytes", 1000},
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
        EXPECT_GE(r.makespan, lb.all_policies - 1e-6) << name << " beat the bound valid for every policy: " << doc.dump();
        const PolicyConfig p = parse_policy(name);
        if (!p.exception_handling && !p.speculation) {
          EXPECT_GE(r.makespan, lb.critical_path - 1e-6) << name << " holds no tiles yet beat the critical path: " << doc.dump();
        }
      }
    }
  }
}

TEST(Simulator, SameSeedGivesTheSameTraceAndAnotherSeedAnotherSchedule) {
  std::mt19937 rng(5);
  json doc = random_scenario(rng);
  doc["agents"] = json::array({{{"count", 4}, {"seconds_per_cost", 2},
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

TEST(Simulator, EveryShippedScenarioRunsAndTheBestPolicyHoldsWithinTheBudget) {
  for (const char* file : {"/table2-5x5x4.json", "/table2-10x10x1.json", "/section5.3-60s.json", "/section5.3-120s.json",
                           "/section5.3-180s.json", "/section5.4-pause0.json", "/section5.4-pause120.json",
                           "/section5.4-pause480.json"}) {
    const Scenario s = load_scenario(std::string(BRICKCAST_SCENARIO_DIR) + file);
    Recorder trace;
    const Report r = run_policies(s, {"sequential", "dynamic", "combined"}, &trace);
    for (const auto& run : bc::test::split_runs(trace.lines)) {
      const auto errors = bc::test::check_trace(run);
      EXPECT_TRUE(errors.empty()) << file << ": " << (errors.empty() ? "" : errors.front());
    }
    for (const PolicyResult& p : r.results) EXPECT_GE(p.makespan, r.bounds.all_policies - 1e-6) << file << " " << p.policy;
  }
}

TEST(Simulator, OwnersScheduleDelaysAJobByExactlyTheInterruption) {
  const json doc = {{"grid", {1, 1, 1}}, {"eye", {-1, -1, -1}}, {"brick_cost", 10},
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

}  // namespace
}  // namespace bc::sched::sim
