// What each agent reports of its own costs (issue #12): its per-frame fixed cost and the voxel
// bytes it read; across frames bricks stay with the agent that holds them, and the image stays
// the in-process one.
#include <numeric>

#include "tests/distributed/distributed_fixture.h"

namespace bc {
namespace {

std::uint64_t read_bytes(const ManagedFrame& f) {
  return std::accumulate(f.agents.begin(), f.agents.end(), std::uint64_t(0),
                         [](std::uint64_t s, const AgentReport& a) { return s + a.read_bytes; });
}

std::uint64_t copies_sent(const ManagedFrame& f) {
  return std::accumulate(f.agents.begin(), f.agents.end(), std::uint64_t(0),
                         [](std::uint64_t s, const AgentReport& a) { return s + std::uint64_t(a.copies); });
}

TEST(AgentCosts, EachAgentReportsItsPerFrameFixedCostAndTheBytesItRead) {
  const test::Reference ref(test::distributed_scene());
  Manager manager(ref.scene, test::quick_manager("combined"));
  const auto agents = test::start_agents(manager, 2);
  const ManagedFrame first = manager.render_frame();
  const ManagedFrame second = manager.render_frame();
  manager.dismiss_agents();
  for (const ManagedFrame* f : {&first, &second}) {
    EXPECT_LE(max_abs_difference(f->output.image, ref.expected), 1e-6);
    ASSERT_EQ(f->agents.size(), 2u);
    for (const AgentReport& a : f->agents) {
      if (a.copies == 0) continue;  // an agent sent nothing this frame set up nothing
      EXPECT_GT(a.setup_seconds, 0) << a.name;
      EXPECT_LT(a.setup_seconds, f->output.stats.wall_seconds) << a.name;
      EXPECT_LE(a.bricks_read, a.copies) << a.name;
    }
  }
  // Frame 1: every rendered brick was read by the agent that rendered it (49^3 uint8 in 8-cell
  // bricks with one ghost layer: at most 10^3 bytes each).
  EXPECT_GE(read_bytes(first), std::uint64_t(first.output.stats.bricks_rendered) * 8 * 8 * 8);
  EXPECT_LE(read_bytes(first), std::uint64_t(copies_sent(first)) * 11 * 11 * 11);
  // Frame 2: the agents hold what they read, and most bricks went back to where they were.
  EXPECT_LT(read_bytes(second), read_bytes(first));
  EXPECT_GT(second.bricks_at_home, 0);
  EXPECT_EQ(first.bricks_at_home, 0) << "nobody holds a brick before the first frame";
}

}  // namespace
}  // namespace bc
