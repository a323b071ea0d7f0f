// The distributed image equals the in-process image (rgba32f, 1e-6) for every policy, and a
// frame survives agents that are killed or paused.
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "host/render/brick_lod.h"
#include "host/render/tile_footprint.h"
#include "tests/distributed/distributed_fixture.h"
#include "tests/scheduler/trace_checker.h"

namespace bc {
namespace {

class EveryPolicy : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryPolicy, DistributedEqualsInProcess) {
  const test::Reference ref(test::distributed_scene());
  Manager manager(ref.scene, test::quick_manager(GetParam()));
  const auto agents = test::start_agents(manager, 2);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
  EXPECT_EQ(f.malformed, 0);
  int jobs = 0;
  for (const auto& a : f.agents) jobs += a.jobs;
  EXPECT_EQ(jobs, f.output.stats.bricks_rendered);
}

INSTANTIATE_TEST_SUITE_P(Policies, EveryPolicy, ::testing::Values("sequential", "dynamic", "dynamic-eh", "combined"));

TEST(DistributedRender, EarlyTerminationWithAlphaPassingEqualsInProcess) {
  const test::Reference ref(test::distributed_scene(0.95));
  Manager manager(ref.scene, test::quick_manager("dynamic"));
  const auto agents = test::start_agents(manager, 2);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
}

TEST(DistributedRender, TilesCroppedToTheirVisiblePixelsGiveTheSameImage) {
  // contract §5: the manager takes any non-empty part of a footprint; the dropped border is zeros.
  const test::Reference ref(test::distributed_scene());
  Manager manager(ref.scene, test::quick_manager("combined"));
  const auto agents = test::start_agents(manager, 2, {"--crop-tiles"});
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  EXPECT_EQ(f.malformed, 0);
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
}

TEST(DistributedRender, InlineBrickDataEqualsInProcessWithTheVoxelsShippedAndNoneRead) {
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("dynamic");
  o.data = BrickDataMode::Inline;
  Manager manager(ref.scene, o);
  const auto agents = test::start_agents(manager, 1);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
  // The agent's costs (issue #12): it read no voxel, and every rendered brick's 8^3 cells came
  // in its job.
  ASSERT_EQ(f.agents.size(), 1u);
  EXPECT_EQ(f.agents[0].read_bytes, 0u);
  EXPECT_GE(f.shipped_bytes, std::uint64_t(f.output.stats.bricks_rendered) * 8 * 8 * 8);
}

TEST(DistributedRender, LevelsOfDetailEqualInProcessAndAgentsReadTheCoarserLevels) {
  // contract §13: each agent works out every brick's level by the manager's rule and reads it
  // from its own pyramid. At 3 pixels a voxel the bricks go to levels 1 and 2.
  Scene scene = test::distributed_scene();
  scene.render.lod_max_level = 2;
  scene.render.lod_pixel_ratio = 3;
  const test::Reference ref(scene);
  Manager manager(ref.scene, test::quick_manager("dynamic"));
  const auto agents = test::start_agents(manager, 1);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
  const std::vector<std::int64_t>& at = f.output.stats.bricks_at_level;
  ASSERT_EQ(at.size(), 3u);
  EXPECT_GT(at[1], 0);
  EXPECT_GT(at[2], 0);
  // One agent reads each brick once, at its level: fewer bytes than at full resolution.
  const FrameSetup frame(ref.scene, ref.volume->info(), ref.volume->default_window());
  const BrickGrid grid(ref.volume->info().dims, ref.scene.render.brick_size);
  std::uint64_t at_level = 0, full = 0;
  for (std::int64_t id = 0; id < grid.brick_count(); ++id) {
    const Index3 b = grid.index(id);
    at_level += std::uint64_t(grid.points(b, frame.ghost, brick_lod_level(frame, grid, b)).count());
    full += std::uint64_t(grid.points(b, frame.ghost).count());
  }
  ASSERT_EQ(f.agents.size(), 1u);
  EXPECT_GT(f.agents[0].read_bytes, 0u);
  EXPECT_LE(f.agents[0].read_bytes, at_level);
  EXPECT_LT(at_level * 2, full);
}

TEST(DistributedRender, WithLevelsTheManagerSkipsTheBricksEmptyAtTheirLevelAsAFrameInProcessDoes) {
  // contract §13, §7.1: the survey gives each level's ranges (the manager reads no voxel).
  Scene scene = test::distributed_scene();
  scene.volume.procedural = "shepp-logan";  // air around the head: empty bricks at every level
  scene.transfer_function =
      TransferFunction({{0, 0, 0, 0, 0}, {0.15, 0, 0, 0, 0}, {0.3, 1, 0.6, 0.3, 0.4}, {1, 1, 1, 1, 0.6}});
  scene.render.lod_max_level = 2;
  scene.render.lod_pixel_ratio = 3;
  const auto volume = open_volume(scene.volume);
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  const BrickGrid grid(volume->info().dims, scene.render.brick_size);
  const VolumePyramid pyramid(scene.volume, *volume, 2, frame.window);
  const FrameLevels levels = frame_levels(pyramid, grid, true);
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  const std::vector<BrickValueRange> ranges = compute_brick_ranges(*volume, grid);
  const FrameOutput local =
      render_local_frame(frame, *volume, renderer, compositor, nullptr, ranges, std::nullopt, &levels);
  Manager manager(scene, test::quick_manager("dynamic"));
  const auto agents = test::start_agents(manager, 2);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(f.output.image, local.image), 1e-6);
  EXPECT_GT(local.stats.bricks_skipped_empty, 0);
  EXPECT_EQ(f.output.stats.bricks_skipped_empty, local.stats.bricks_skipped_empty);
  EXPECT_EQ(f.output.stats.bricks_at_level, local.stats.bricks_at_level);
}

TEST(DistributedRender, UnderAOneTileHeldBudgetTheImageIsExactTheBudgetHoldsAndEveryDropIsReported) {
  // Issue #17: speculation under the smallest budget there is. A copy expected back after its
  // front neighbours goes unreserved; when it comes back early to a full budget its tile is
  // dropped and rendered again: the manager reports each drop (the trace's drop events) and
  // the agent time it cost.
  const test::Reference ref(test::distributed_scene());
  const FrameSetup frame(ref.scene, ref.volume->info(), ref.volume->default_window());
  const BrickGrid grid(ref.volume->info().dims, ref.scene.render.brick_size);
  std::uint64_t largest = 0;
  for (std::int64_t id = 0; id < grid.brick_count(); ++id)
    largest = std::max(largest, std::uint64_t(tile_footprint(frame, grid, grid.index(id)).pixel_count()) * 16);
  ManagerOptions o = test::quick_manager("combined");
  o.held_budget_bytes = largest;
  o.trace_path = test::temp_path("one_tile_budget.jsonl");
  Manager manager(ref.scene, o);
  const auto agents = test::start_agents(manager, 2);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
  EXPECT_LE(f.peak_held_bytes, largest);
  int drop_events = 0;
  for (const nlohmann::json& e : test::read_trace(o.trace_path)) drop_events += e.value("event", "") == "drop";
  EXPECT_EQ(f.drops, drop_events);
  EXPECT_EQ(f.drops > 0, f.wasted_agent_seconds > 0) << f.drops << " drops, " << f.wasted_agent_seconds << " s";
}

TEST(DistributedRender, AFrameInStripesEqualsTheWholeFrame) {
  // Each stripe is a frame of its own (scene, jobs clipped to its rows, obstacle-flag order).
  const test::Reference ref(test::distributed_scene());
  Manager manager(ref.scene, test::quick_manager("combined"));
  const auto agents = test::start_agents(manager, 2);
  const Image stacked = test::render_in_stripes(manager, ref.scene);
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(stacked, ref.expected), 1e-6);
}

// Faults are injected at an agent's tenth job, so the agent surely has work in flight.
struct FaultAtTenthJob {
  std::map<int, pid_t> pids;
  std::map<int, int> sends;
  std::optional<pid_t> victim;

  // Sends `signal` to the agent at its tenth job.
  void arm(ManagerOptions& o, int signal) {
    o.on_event = [this, signal](const nlohmann::json& e) {
      if (const auto pid = on_event(e)) ::kill(*pid, signal);
    };
  }

  // Returns the pid to hit, once.
  std::optional<pid_t> on_event(const nlohmann::json& e) {
    if (e["event"] == "agent" && e.contains("pid")) pids[e["agent"].get<int>()] = e["pid"].get<pid_t>();
    if (e["event"] == "send" && !victim && ++sends[e["agent"].get<int>()] == 10) {
      victim = pids.at(e["agent"].get<int>());
      return victim;
    }
    return std::nullopt;
  }
};

TEST(Faults, AnAgentKilledMidFrameLeavesTheImageIdentical) {
  const test::Reference ref(test::distributed_scene());
  // `dynamic` sends no rescue copies: the frame can only finish once the loss is detected.
  ManagerOptions o = test::quick_manager("dynamic");
  o.trace_path = test::temp_path("killed.jsonl");
  FaultAtTenthJob fault;
  fault.arm(o, SIGKILL);
  Manager manager(ref.scene, o);
  const auto agents = test::start_agents(manager, 3);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  ASSERT_TRUE(fault.victim) << "no agent got ten jobs";
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
  EXPECT_EQ(f.agents_lost, 1);
  // The trace, with its lost agent, passes the independent checker (tests/scheduler).
  const auto errors = test::check_trace(test::read_trace(o.trace_path));
  EXPECT_TRUE(errors.empty()) << errors.size() << " violations, the first: " << (errors.empty() ? "" : errors[0]);
}

TEST(Faults, AnAgentPausedPastTheLivenessGetsABackupAndTheImageIsIdentical) {
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("combined");
  o.trace_path = test::temp_path("paused.jsonl");
  FaultAtTenthJob fault;
  fault.arm(o, SIGSTOP);
  Manager manager(ref.scene, o);
  const auto agents = test::start_agents(manager, 2);
  const ManagedFrame f = manager.render_frame();
  ASSERT_TRUE(fault.victim) << "no agent got ten jobs";
  const auto lines = test::read_trace(o.trace_path);  // the next frame's trace replaces it
  const auto errors = test::check_trace(lines);       // the independent checker (tests/scheduler)
  EXPECT_TRUE(errors.empty()) << errors.size() << " violations, the first: " << (errors.empty() ? "" : errors[0]);
  ::kill(*fault.victim, SIGCONT);
  // Woken, the agent answers again and works on a later frame, whose image is exact. (Its jobs of
  // the ended frame were cancelled; the cancel usually reaches it before the running one ends, so
  // a late tile from it is possible, not certain: ViewSession's supersede test pins late tiles.)
  bool victim_worked = false;
  for (int i = 0; i < 5 && !victim_worked; ++i) {
    const ManagedFrame next = manager.render_frame();
    EXPECT_LE(max_abs_difference(next.output.image, ref.expected), 1e-6);
    for (const auto& a : next.agents)
      victim_worked = victim_worked || (a.pid == std::uint32_t(*fault.victim) && a.jobs > 0);
  }
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
  EXPECT_TRUE(victim_worked) << "the agent woken after its pause never worked again";
  // A backup or rescue of a brick the paused agent held when it stopped, and that brick's
  // result from another agent: `combined` may send backups of any straggler in any frame, so
  // only a copy of the paused agent's own brick shows the pause was worked around.
  int victim = -1;
  for (const auto& line : lines)
    if (line["event"] == "agent" && line.contains("pid") && line["pid"] == std::uint32_t(*fault.victim))
      victim = line["agent"];
  ASSERT_GE(victim, 0) << "the paused agent is not in the trace";
  std::set<int> held;  // bricks sent to the victim and never answered by it
  for (const auto& line : lines) {
    if (line["event"] == "send" && line["agent"] == victim) held.insert(int(line["brick"]));
    if (line["event"] == "result" && line["agent"] == victim) held.erase(int(line["brick"]));
  }
  ASSERT_FALSE(held.empty()) << "the paused agent held no job when it stopped";
  int copies_of_held = 0, results_elsewhere = 0;
  for (const auto& line : lines) {
    const bool of_held = line.contains("brick") && held.count(int(line["brick"]));
    if (of_held && line["event"] == "send" && line["kind"] != "primary" && line["agent"] != victim) ++copies_of_held;
    if (of_held && line["event"] == "result" && line["agent"] != victim) ++results_elsewhere;
  }
  EXPECT_GE(copies_of_held, 1) << "no backup or rescue of a brick the paused agent held";
  EXPECT_GE(results_elsewhere, 1) << "no other agent returned a brick the paused agent held";
}

// Pauses an agent at its tenth job and wakes it as soon as another agent is sent a copy of a
// brick it holds, so the frame is still running when it works again.
struct WakeWhenCopied {
  FaultAtTenthJob pause;
  std::map<int, std::set<int>> outstanding;  // per agent: bricks sent and not yet answered by it
  int victim = -1;
  std::set<int> held;    // the victim's outstanding bricks when it was paused
  std::set<int> copied;  // those of them another agent was sent a copy of
  bool woken = false;
  int late_results = 0;  // the victim's own results for `copied` bricks after it was woken

  void arm(ManagerOptions& o) {
    o.on_event = [this](const nlohmann::json& e) { on_event(e); };
  }

  void on_event(const nlohmann::json& e) {
    const std::string kind = e["event"];
    if (kind != "send" && kind != "result" && kind != "agent") return;
    const int agent = e["agent"];
    const auto pid = pause.on_event(e);
    if (kind == "send") outstanding[agent].insert(int(e["brick"]));
    if (pid) {
      victim = agent;
      held = outstanding[agent];
      ::kill(*pid, SIGSTOP);
      return;
    }
    if (kind == "result") {
      if (woken && agent == victim && copied.count(int(e["brick"]))) ++late_results;
      outstanding[agent].erase(int(e["brick"]));
    }
    if (kind == "send" && victim >= 0 && agent != victim && held.count(int(e["brick"]))) {
      copied.insert(int(e["brick"]));
      if (!woken) ::kill(*pause.victim, SIGCONT);
      woken = true;
    }
  }

  // Ready for another try on the next frame: the same agents, a new victim.
  void reset() {
    pause.sends.clear();
    pause.victim.reset();
    outstanding.clear();
    victim = -1;
    held.clear();
    copied.clear();
    woken = false;
  }
};

TEST(Faults, AnAgentWokenWhileItsBrickIsCopiedDeliversItsLateResults) {
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("combined");
  WakeWhenCopied fault;
  fault.arm(o);
  Manager manager(ref.scene, o);
  const auto agents = test::start_agents(manager, 2);
  // The woken agent's running job may still lose to its copy and be cancelled: a few frames.
  for (int i = 0; i < 4 && fault.late_results == 0; ++i) {
    fault.reset();
    const ManagedFrame f = manager.render_frame();
    EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
    ASSERT_TRUE(fault.pause.victim) << "no agent got ten jobs";
    ASSERT_FALSE(fault.held.empty()) << "the paused agent held no job";
    ASSERT_TRUE(fault.woken) << "no copy of a brick the paused agent held was sent";
  }
  manager.dismiss_agents();
  EXPECT_GE(fault.late_results, 1) << "the woken agent never returned a brick it held while paused";
}

TEST(Faults, AnAgentGivenUpOnReconnectsAndWorksOnTheNextFrame) {
  const test::Reference ref(test::distributed_scene());
  // `dynamic` sends no rescues: the first frame ends only once the paused agent is lost.
  ManagerOptions o = test::quick_manager("dynamic");
  FaultAtTenthJob fault;
  fault.arm(o, SIGSTOP);
  Manager manager(ref.scene, o);
  const auto agents = test::start_agents(manager, 2);
  const ManagedFrame first = manager.render_frame();
  ASSERT_TRUE(fault.victim);
  EXPECT_EQ(first.agents_lost, 1);
  // Woken, the agent hears nothing from the manager that gave it up, backs off and says hello
  // again: it joins a later frame.
  ::kill(*fault.victim, SIGCONT);
  std::set<pid_t> second_frame_pids;
  ManagedFrame second;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  do {
    second = manager.render_frame();
    for (const auto& a : second.agents)
      if (a.jobs > 0) second_frame_pids.insert(a.pid);
  } while (!second_frame_pids.count(*fault.victim) && std::chrono::steady_clock::now() < deadline);
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(first.output.image, ref.expected), 1e-6);
  EXPECT_LE(max_abs_difference(second.output.image, ref.expected), 1e-6);
  EXPECT_TRUE(second_frame_pids.count(*fault.victim)) << "the agent never came back";
}

TEST(AgentLauncher, AnAgentStartedWhileSigtermIsBlockedStillEndsOnSigterm) {
  // serve blocks SIGINT and SIGTERM for a signal thread of its own; its agents must not inherit that.
  sigset_t term, before;
  sigemptyset(&term);
  sigaddset(&term, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &term, &before);
  const auto agents = launch_agents(test::cpu_agents(1), "ipc://" + test::temp_path("nobody.ipc"), {}, BRICKCAST_EXE);
  pthread_sigmask(SIG_SETMASK, &before, nullptr);
  const pid_t pid = agents->pids().front();
  ::kill(pid, SIGTERM);
  int status = 0;
  pid_t done = 0;
  for (int i = 0; i < 250 && done == 0; ++i) {
    done = ::waitpid(pid, &status, WNOHANG);
    if (done == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(done, pid) << "the agent ignored SIGTERM for 5 s";
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
}

TEST(MixedPools, CpuAndVulkanAgentsShareAFrameWithTheSameImage) {
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("speed-aware");
  o.min_agents = 2;
  Manager manager(ref.scene, o);
  const auto cpu_agent = test::start_agents(manager, 1);
  const auto vulkan_agent = test::start_vulkan_agent(manager);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  ASSERT_EQ(f.agents.size(), 2u);
  std::set<std::string> kinds;
  for (const auto& a : f.agents) {
    kinds.insert(a.kind);
    EXPECT_GT(a.jobs, 0) << a.name << " got no work";
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"cpu", "vulkan"}));
  // The CPU and Vulkan casters take the same samples; they differ by float rounding only.
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-4);
}

TEST(MixedPools, AVulkanAgentRendersLevelsOfDetailAsTheCpuInProcess) {
  // contract §13 on a Vulkan agent: each brick at its level by the manager's rule, read from the
  // agent's own pyramid and sampled by the device as the CPU caster samples it.
  Scene scene = test::distributed_scene();
  scene.render.lod_max_level = 2;
  scene.render.lod_pixel_ratio = 3;
  const test::Reference ref(scene);
  Manager manager(ref.scene, test::quick_manager("dynamic"));
  const auto agent = test::start_vulkan_agent(manager);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  ASSERT_EQ(f.agents.size(), 1u);
  EXPECT_EQ(f.agents[0].kind, "vulkan");
  EXPECT_EQ(f.malformed, 0);
  const std::vector<std::int64_t>& at = f.output.stats.bricks_at_level;
  ASSERT_EQ(at.size(), 3u);
  EXPECT_GT(at[1], 0);
  EXPECT_GT(at[2], 0);
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-4);
}

}  // namespace
}  // namespace bc
