// `--agents slurm:N`: agents submitted as an sbatch array connect back and render the frame.
// CI starts a one-node cluster (tools/slurm/local_cluster.sh) and sets
// BRICKCAST_REQUIRE_SLURM=1, so there a missing Slurm fails instead of skipping.
#include <cstdlib>
#include <string>

#include "tests/distributed/distributed_fixture.h"

namespace bc {
namespace {

bool slurm_available() { return std::system("sinfo -h >/dev/null 2>&1") == 0; }

TEST(Slurm, AnSbatchArrayOfAgentsRendersTheFrame) {
  if (!slurm_available()) {
    const char* required = std::getenv("BRICKCAST_REQUIRE_SLURM");
    if (required && std::string(required) == "1") FAIL() << "Slurm is required here but sinfo does not answer";
    GTEST_SKIP() << "no Slurm cluster (tools/slurm/local_cluster.sh start)";
  }
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("combined");
  o.no_agents_timeout_s = 60;
  o.min_agents = 2;  // both tasks join before the first job, so each has work to show
  Manager manager(ref.scene, o);
  AgentPool pool;
  pool.kind = AgentPool::Kind::Slurm;
  pool.count = 2;
  pool.device = "cpu";
  const auto agents = launch_agents(pool, manager.endpoints().front(), {"--threads", "1"}, BRICKCAST_EXE);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  // Both array tasks must have connected and rendered: one would also make the image.
  ASSERT_EQ(f.agents.size(), 2u);
  for (const AgentReport& a : f.agents) EXPECT_GT(a.jobs, 0) << a.name;
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
}

}  // namespace
}  // namespace bc
