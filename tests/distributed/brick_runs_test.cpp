// contract §5.2: agents (real processes) render runs of bricks and send one tile a run; the
// image equals the in-process one (1e-6), on a grid whose brick count is not a multiple of the
// run length, orthographic and with the eye inside the volume, and runs of 1 are a tile a brick.
#include <algorithm>

#include "tests/distributed/distributed_fixture.h"

namespace bc {
namespace {

// distributed_scene's 49^3 volume in bricks of 8: 6 bricks an axis, runs of 4 then 2.
Scene orthographic_scene() {
  Scene s = test::distributed_scene();
  s.camera.projection = Camera::Projection::Orthographic;
  s.camera.height = 75;
  return s;
}

// The eye inside the volume, inside brick (2, 3, 3)'s slab on every axis, with early
// termination: rays start inside a run and go both ways along its axis, and alpha is carried
// between the run's bricks.
Scene eye_inside_scene() {
  Scene s = test::distributed_scene(0.95);
  s.camera.eye = {20, 27, 30};
  s.camera.target = {44, 10, 18};
  s.camera.fov_y = 80;
  return s;
}

ManagedFrame render_with_runs(const test::Reference& ref, int run_length, const std::string& policy = "combined",
                              BrickDataMode data = BrickDataMode::Shared, int agents = 2) {
  ManagerOptions o = test::quick_manager(policy);
  o.run_length = run_length;
  o.data = data;
  Manager manager(ref.scene, o);
  const auto pool = test::start_agents(manager, agents);
  ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  return f;
}

TEST(BrickRuns, OrthographicRunsOfFourEqualInProcessWithAQuarterOfTheTiles) {
  const test::Reference ref(orthographic_scene());
  const ManagedFrame f = render_with_runs(ref, 4);
  EXPECT_EQ(f.malformed, 0);
  EXPECT_EQ(f.run_length, 4);
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
  // 6 x 6 x 2 runs at most: one tile a run composited, against a tile a brick.
  EXPECT_LE(f.tiles_composited, 72);
  EXPECT_LT(f.tiles_composited, f.output.stats.bricks_rendered);
}

TEST(BrickRuns, WithTheEyeInsideTheVolumeRunsEqualInProcess) {
  const test::Reference ref(eye_inside_scene());
  const ManagedFrame f = render_with_runs(ref, 4, "dynamic");
  EXPECT_EQ(f.malformed, 0);
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
  EXPECT_LT(f.tiles_composited, f.output.stats.bricks_rendered);
}

TEST(BrickRuns, InlineVoxelsOfARunEqualInProcess) {
  const test::Reference ref(test::distributed_scene());
  const ManagedFrame f = render_with_runs(ref, 3, "dynamic", BrickDataMode::Inline, 1);
  EXPECT_EQ(f.malformed, 0);
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
}

TEST(BrickRuns, AFrameInStripesOfRunsEqualsTheWholeFrame) {
  // Each stripe clips the runs' footprints to its rows: bricks outside it are masked by the
  // manager and clipped alike by the agent (contract §5, §5.2).
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("combined");
  o.run_length = 4;
  Manager manager(ref.scene, o);
  const auto agents = test::start_agents(manager, 2);
  const Image stacked = test::render_in_stripes(manager, ref.scene);
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(stacked, ref.expected), 1e-6);
}

TEST(BrickRuns, AVulkanAgentRendersRunsToo) {
  // The run is composited on the agent's CPU whatever its caster: only BrickRenderer is used.
  const test::Reference ref(orthographic_scene());
  ManagerOptions o = test::quick_manager("dynamic");
  o.run_length = 4;
  Manager manager(ref.scene, o);
  const auto agent = test::start_vulkan_agent(manager);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  ASSERT_EQ(f.agents.size(), 1u);
  EXPECT_EQ(f.agents[0].kind, "vulkan");
  EXPECT_EQ(f.malformed, 0);
  EXPECT_LT(f.tiles_composited, f.output.stats.bricks_rendered);
  // The CPU and Vulkan casters take the same samples; they differ by float rounding only.
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-4);
}

TEST(BrickRuns, RunsOfOneAreATileABrick) {
  const test::Reference ref(test::distributed_scene());
  const ManagedFrame f = render_with_runs(ref, 1, "dynamic");
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
  EXPECT_EQ(f.tiles_composited, f.output.stats.bricks_rendered);
  EXPECT_EQ(f.jobs_sent, f.output.stats.bricks_rendered);
}

}  // namespace
}  // namespace bc
