// The trace checker fed broken traces: each breaks one rule of a clean trace, and the checker
// must name it. A checker that accepts everything would pass every simulator test.
#include <gtest/gtest.h>

#include <functional>

#include <nlohmann/json.hpp>

#include "scheduler/policy.h"
#include "scheduler/simulator/simulator.h"
#include "tests/scheduler/trace_checker.h"

namespace bc::test {
namespace {

using nlohmann::json;

class Recorder : public sched::sim::TraceSink {
 public:
  void record(const json& line) override { lines.push_back(line); }
  std::vector<json> lines;
};

// 3x1x1 from a corner: bricks 0 -> 1 -> 2, two agents, a budget of one 100-byte tile.
std::vector<json> clean_trace(const std::string& policy) {
  const json doc = {{"grid", {3, 1, 1}},
                    {"eye", {-1, 0.5, 0.5}},
                    {"agents", {{{"count", 2}, {"seconds_per_cost", 1}}}},
                    {"transfer", {{"tile_bytes", 100}}},
                    {"held_tile_budget_bytes", 100}};
  Recorder r;
  sched::sim::simulate(sched::sim::parse_scenario(doc, "clean"), sched::parse_policy(policy), &r);
  return r.lines;
}

std::size_t find(const std::vector<json>& t, const std::function<bool(const json&)>& f) {
  for (std::size_t i = 0; i < t.size(); ++i)
    if (f(t[i])) return i;
  return t.size();
}

bool names(const std::vector<std::string>& errors, const std::string& what) {
  for (const auto& e : errors)
    if (e.find(what) != std::string::npos) return true;
  return false;
}

TEST(TraceChecker, AcceptsTheCleanTrace) {
  for (const char* p : {"dynamic", "combined"}) EXPECT_TRUE(check_trace(clean_trace(p)).empty()) << p;
}

TEST(TraceChecker, RejectsACompositeBeforeTheFrontNeighbour) {
  auto t = clean_trace("dynamic");
  // Brick 1 composited as soon as its result is in, before brick 0: move its composite up.
  const std::size_t c0 = find(t, [](const json& l) { return l["event"] == "composite" && l["brick"] == 0; });
  ASSERT_LT(c0, t.size());
  json fake = t[c0];
  fake["brick"] = 2;
  t.insert(t.begin() + static_cast<std::ptrdiff_t>(c0), fake);
  const auto errors = check_trace(t);
  EXPECT_TRUE(names(errors, "composited while not combinable") || names(errors, "composited before its result"))
      << errors.size();
}

TEST(TraceChecker, RejectsASecondJobOnAnAgentBeyondItsInflightLimit) {
  auto t = clean_trace("dynamic");
  const std::size_t s0 = find(t, [](const json& l) { return l["event"] == "send"; });
  ASSERT_LT(s0, t.size());
  json again = t[s0];
  again["brick"] = 2;  // the same agent, still holding brick 0
  t.insert(t.begin() + static_cast<std::ptrdiff_t>(s0) + 1, again);
  EXPECT_TRUE(names(check_trace(t), "that holds 1 of its 1 jobs"));
  // Allowed once the agent's first agent event says it may hold two, as a real manager writes
  // it (--inflight 2), or once the start line does (the simulator's place):
  auto real = t;
  real.insert(real.begin() + static_cast<std::ptrdiff_t>(s0),
              json{{"t", 0.0}, {"event", "agent"}, {"agent", again["agent"]}, {"state", "ready"}, {"inflight", 2}});
  EXPECT_FALSE(names(check_trace(real), "of its"));
  t.front()["agents"][again["agent"].get<int>()]["inflight"] = 2;
  EXPECT_FALSE(names(check_trace(t), "of its"));
}

TEST(TraceChecker, RejectsASendToAnAgentTakenForSilentUntilItIsHeardAgain) {
  // Real runs: the manager writes state "silent" when an agent stops answering, and must send
  // it nothing until it is heard again (ready or busy).
  auto t = clean_trace("dynamic");
  const std::size_t s1 = find(t, [](const json& l) { return l["event"] == "send" && l["brick"] == 1; });
  ASSERT_LT(s1, t.size());
  const json agent = t[s1]["agent"];
  const json silent{{"t", t[s1]["t"]}, {"event", "agent"}, {"agent", agent}, {"state", "silent"}};
  t.insert(t.begin() + static_cast<std::ptrdiff_t>(s1), silent);
  EXPECT_TRUE(names(check_trace(t), "sent brick 1 to agent " + agent.dump() + " while it is silent"));
  json heard = silent;
  heard["state"] = "ready";
  t.insert(t.begin() + static_cast<std::ptrdiff_t>(s1) + 1, heard);
  EXPECT_TRUE(check_trace(t).empty());
}

TEST(TraceChecker, AFailedJobFreesItsCopyAndAFailureWithoutOneIsRejected) {
  // Real runs: an agent reports a job failed ("failed"); the brick may go again, to it too.
  auto t = clean_trace("dynamic");
  const std::size_t s0 = find(t, [](const json& l) { return l["event"] == "send" && l["brick"] == 0; });
  ASSERT_LT(s0, t.size());
  json failed{{"t", t[s0]["t"]}, {"event", "failed"}, {"brick", 0}, {"agent", t[s0]["agent"]}, {"error", "x"}};
  t.insert(t.begin() + static_cast<std::ptrdiff_t>(s0) + 1, {failed, t[s0]});
  EXPECT_TRUE(check_trace(t).empty());
  failed["brick"] = 2;
  t.insert(t.begin() + static_cast<std::ptrdiff_t>(s0) + 1, failed);
  EXPECT_TRUE(names(check_trace(t), "failure of brick 2 on agent"));
}

TEST(TraceChecker, RejectsMoreLiveCopiesThanMaxCopies) {
  auto t = clean_trace("dynamic");
  t.front()["max_copies"] = 1;
  t.front()["agents"][0]["inflight"] = 4;
  t.front()["agents"][1]["inflight"] = 4;
  const std::size_t s0 = find(t, [](const json& l) { return l["event"] == "send" && l["brick"] == 0; });
  ASSERT_LT(s0, t.size());
  json copy = t[s0];
  copy["agent"] = 1 - copy["agent"].get<int>();
  copy["kind"] = "backup";
  t.insert(t.begin() + static_cast<std::ptrdiff_t>(s0) + 1, copy);
  EXPECT_TRUE(names(check_trace(t), "beyond max_copies 1"));
}

TEST(TraceChecker, RejectsHeldTilesOverTheBudget) {
  auto t = clean_trace("dynamic-eh");
  t.front()["held_tile_budget_bytes"] = 50;  // half a tile: any held tile breaks it
  const bool held = names(check_trace(t), "held tile bytes exceed the budget");
  // dynamic-eh holds brick 1 or 2 while brick 0 renders, with two agents and a chain of three.
  EXPECT_TRUE(held);
}

TEST(TraceChecker, RejectsADropOfATileThatDidNotComeBackAndAMissingEnd) {
  auto t = clean_trace("dynamic");
  t.insert(t.end() - 1, json{{"t", t.back()["t"]}, {"event", "drop"}, {"brick", 1}, {"reason", "budget"}});
  EXPECT_TRUE(names(check_trace(t), "drop of brick 1 that did not just come back"));
  t = clean_trace("dynamic");
  t.pop_back();
  EXPECT_TRUE(names(check_trace(t), "no end line"));
}

TEST(TraceChecker, RejectsAFlagSetSendUnderDynamicAndABrickNeverComposited) {
  auto t = clean_trace("dynamic");
  const std::size_t c2 = find(t, [](const json& l) { return l["event"] == "composite" && l["brick"] == 2; });
  ASSERT_LT(c2, t.size());
  t.erase(t.begin() + static_cast<std::ptrdiff_t>(c2));
  EXPECT_TRUE(names(check_trace(t), "brick 2 never composited"));
  t = clean_trace("dynamic");
  const std::size_t s1 = find(t, [](const json& l) { return l["event"] == "send" && l["brick"] == 1; });
  const std::size_t s0 = find(t, [](const json& l) { return l["event"] == "send" && l["brick"] == 0; });
  ASSERT_LT(s1, t.size());
  json early = t[s1];
  early["t"] = t[s0]["t"];
  early["agent"] = 1 - t[s0]["agent"].get<int>();
  t.erase(t.begin() + static_cast<std::ptrdiff_t>(s1));
  t.insert(t.begin() + static_cast<std::ptrdiff_t>(s0) + 1, early);
  EXPECT_TRUE(names(check_trace(t), "sent brick 1 with obstacle flag set"));
}

}  // namespace
}  // namespace bc::test
