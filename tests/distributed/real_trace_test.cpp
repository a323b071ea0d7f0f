// Real managers' --trace through the independent trace checker (tests/scheduler/trace_checker.cpp,
// issue #17): a trace written by real agents on real sockets obeys every rule a simulator trace
// does, so the checker needs nothing of the policy's or the manager's code.
#include <signal.h>

#include <map>
#include <set>

#include "host/render/tile_footprint.h"
#include "tests/distributed/distributed_fixture.h"
#include "tests/scheduler/trace_checker.h"

namespace bc {
namespace {

using nlohmann::json;

// A held-tile budget of one tile: the smallest there is.
std::uint64_t largest_tile(const test::Reference& ref) {
  const FrameSetup frame(ref.scene, ref.volume->info(), ref.volume->default_window());
  const BrickGrid grid(ref.volume->info().dims, ref.scene.render.brick_size);
  std::uint64_t largest = 0;
  for (std::int64_t id = 0; id < grid.brick_count(); ++id)
    largest = std::max(largest, std::uint64_t(tile_footprint(frame, grid, grid.index(id)).pixel_count()) * 16);
  return largest;
}

std::string listed(const std::vector<std::string>& errors) {
  std::string s;
  for (std::size_t i = 0; i < errors.size() && i < 12; ++i) s += "\n  " + errors[i];
  if (errors.size() > 12) s += "\n  ... " + std::to_string(errors.size() - 12) + " more";
  return s;
}

// The frame's trace, checked; the checker's verdict and what the trace says of the agents.
struct CheckedTrace {
  std::vector<json> lines;
  std::vector<std::string> errors;
  int drops = 0;
};

CheckedTrace checked(const std::string& path) {
  CheckedTrace c;
  c.lines = test::read_trace(path);
  const auto runs = test::split_runs(c.lines);
  if (runs.size() != 1) {
    c.errors.push_back("the file holds " + std::to_string(runs.size()) + " runs, not one");
    return c;
  }
  c.errors = test::check_trace(runs.front());
  for (const json& e : c.lines) c.drops += e.value("event", "") == "drop";
  return c;
}

TEST(RealTrace, UnderAOneTileBudgetEachPolicysTraceIsAcceptedByTheChecker) {
  const test::Reference ref(test::distributed_scene());
  const std::uint64_t budget = largest_tile(ref);
  int drops = 0;
  for (const char* policy : {"combined", "dynamic-eh", "speculative", "dynamic"}) {
    SCOPED_TRACE(policy);
    ManagerOptions o = test::quick_manager(policy);
    o.held_budget_bytes = budget;
    o.min_agents = 3;  // every frame's trace has all three
    o.trace_path = test::temp_path(std::string("real_trace_") + policy + ".jsonl");
    Manager manager(ref.scene, o);
    const auto agents = test::start_agents(manager, 3);
    // Later frames place bricks by where they were (affinity): their traces too.
    for (int frame = 0; frame < 3; ++frame) {
      const ManagedFrame f = manager.render_frame();
      EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
      const CheckedTrace t = checked(o.trace_path);
      EXPECT_TRUE(t.errors.empty()) << "frame " << frame << ":" << listed(t.errors);
      EXPECT_EQ(t.drops, f.drops);
      drops += t.drops;
      // What the checker needs and reads: copies at most on the start line, and each agent's
      // jobs at most on its first agent event (2 here: start_agents' --inflight).
      ASSERT_FALSE(t.lines.empty());
      EXPECT_EQ(t.lines.front().value("max_copies", 0), 5);
      std::set<int> seen;
      for (const json& e : t.lines)
        if (e.value("event", "") == "agent" && seen.insert(e["agent"].get<int>()).second) {
          EXPECT_EQ(e.value("inflight", 0), 2) << e.dump();
        }
      EXPECT_EQ(seen.size(), 3u);
    }
    manager.dismiss_agents();
  }
  std::printf("drops in the speculating policies' traces: %d\n", drops);
}

TEST(RealTrace, AnAgentTakenForSilentGetsNoNewJobAndTheFrameIsStillExact) {
  // Issue #17: an agent that stops answering (SIGSTOP at its tenth job) is declared silent
  // (the trace's state "silent"); from then on it gets no job (the checker's rule, on the real
  // trace) while its jobs are rescued elsewhere. Backups and speculation are off, so the frame
  // can only end through those rescues, after the silence is declared; the rescues' results
  // cancel the stopped agent's copies, freeing its job slots, and the bricks behind the rescued
  // ones are still to be sent then. Its liveness outlasts the frame: it is never lost.
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("combined:speculation=false,backups=false");
  o.heartbeat_s = 0.1;
  o.silent_after = 2;
  o.liveness = 300;
  o.trace_path = test::temp_path("real_trace_silent.jsonl");
  std::map<int, pid_t> pids;
  std::map<int, int> sends;
  int victim = -1;
  o.on_event = [&](const json& e) {
    if (e["event"] == "agent" && e.contains("pid")) pids[e["agent"].get<int>()] = e["pid"].get<pid_t>();
    if (e["event"] == "send" && victim < 0 && ++sends[e["agent"].get<int>()] == 10) {
      victim = e["agent"].get<int>();
      ::kill(pids.at(victim), SIGSTOP);
    }
  };
  Manager manager(ref.scene, o);
  const auto agents = test::start_agents(manager, 3, {"--heartbeat", "0.1"});
  const ManagedFrame f = manager.render_frame();
  ASSERT_GE(victim, 0) << "no agent got ten jobs";
  ::kill(pids.at(victim), SIGKILL);  // not needed again: woken, it would take seconds to leave
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
  EXPECT_EQ(f.agents_lost, 0);
  const CheckedTrace t = checked(o.trace_path);
  EXPECT_TRUE(t.errors.empty()) << listed(t.errors);
  // The checker's rule had something to judge: while the stopped agent was silent with a job
  // slot free (a copy it held cancelled: a rescue won), bricks were sent to the others.
  bool silent = false;
  std::set<int> holds;
  int sent_past_a_free_slot = 0;
  for (const json& e : t.lines) {
    const std::string ev = e.value("event", "");
    if (ev == "agent" && e["agent"] == victim) silent = e["state"] == "silent";
    if (!e.contains("brick") || !e.contains("agent")) continue;
    if (e["agent"] == victim) {
      if (ev == "send") holds.insert(e["brick"].get<int>());
      if (ev == "result" || ev == "cancel" || ev == "failed") holds.erase(e["brick"].get<int>());
    } else if (ev == "send" && silent && holds.size() < 2) {
      ++sent_past_a_free_slot;
    }
  }
  EXPECT_GE(f.agents_silent, 1);
  EXPECT_GE(sent_past_a_free_slot, 1) << "no brick was sent while the silent agent had a free slot";
}

}  // namespace
}  // namespace bc
