// CURVE: only agents whose public key is in the allow-list connect; a secured run renders.
#include "host/error.h"
#include "host/protocol/curve_keys.h"
#include "tests/distributed/distributed_fixture.h"

namespace bc {
namespace {

TEST(Curve, OnlyAllowedAgentsGetJobsAndTheSecuredRunRenders) {
  const test::Reference ref(test::distributed_scene());
  const CurveKeys server = generate_key_pair(), allowed = generate_key_pair(), stranger = generate_key_pair();
  write_key_files(test::temp_path("server"), server);
  write_key_files(test::temp_path("allowed"), allowed);
  write_key_files(test::temp_path("stranger"), stranger);
  ManagerOptions o = test::quick_manager("dynamic");
  o.curve = server;
  o.allowed_keys = {allowed.public_key};
  Manager manager(ref.scene, o);
  const auto strangers = test::start_agents(manager, 1, {"--key", test::temp_path("stranger.key"), "--server-key",
                                                         test::temp_path("server.pub")});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the stranger knocks first
  const auto friends = test::start_agents(manager, 1, {"--key", test::temp_path("allowed.key"), "--server-key",
                                                       test::temp_path("server.pub")});
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  ASSERT_EQ(f.agents.size(), 1u) << "only the allowed agent may join";
  EXPECT_EQ(f.agents[0].jobs, f.output.stats.bricks_rendered);
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
}

TEST(Curve, BindingBeyondLoopbackWithoutCurveIsRefused) {
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("dynamic");
  o.bind = {"tcp://0.0.0.0:*"};
  try {
    Manager m(ref.scene, o);
    FAIL() << "bound 0.0.0.0 without CURVE";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("without CURVE"), std::string::npos);
  }
  o.insecure = true;
  EXPECT_NO_THROW(Manager(ref.scene, o));
}

}  // namespace
}  // namespace bc
