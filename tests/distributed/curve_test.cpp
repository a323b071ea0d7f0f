// CURVE: only agents whose public key is in the allow-list connect; a secured run renders.
#include <fstream>

#include <zmq.hpp>

#include "host/error.h"
#include "host/manager/zap_authenticator.h"
#include "host/protocol/curve_keys.h"
#include "host/protocol/zmq_transport.h"
#include "tests/distributed/distributed_fixture.h"

namespace bc {
namespace {

TEST(Curve, OnlyAllowedAgentsGetJobsAndTheSecuredRunRenders) {
  const test::Reference ref(test::distributed_scene());
  const CurveKeys server = generate_key_pair(), allowed = generate_key_pair(), stranger = generate_key_pair();
  write_key_files(test::temp_path("server"), server, true);
  write_key_files(test::temp_path("allowed"), allowed, true);
  write_key_files(test::temp_path("stranger"), stranger, true);
  ManagerOptions o = test::quick_manager("dynamic");
  o.curve = server;
  o.allowed_keys = {allowed.public_key};
  Manager manager(ref.scene, o);
  const auto strangers = test::start_agents(
      manager, 1, {"--key", test::temp_path("stranger.key"), "--server-key", test::temp_path("server.pub")});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the stranger knocks first
  const auto friends = test::start_agents(
      manager, 1, {"--key", test::temp_path("allowed.key"), "--server-key", test::temp_path("server.pub")});
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  ASSERT_EQ(f.agents.size(), 1u) << "only the allowed agent may join";
  EXPECT_GE(manager.refused_handshakes(), 1)
      << "the stranger's handshake must have reached the manager and been refused";
  EXPECT_EQ(f.agents[0].jobs, f.output.stats.bricks_rendered);
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
}

TEST(Curve, AllowListsReadEveryKeygenKeyIncludingThoseWithAHash) {
  const std::string file = test::temp_path("allow-many.txt");
  std::vector<std::string> keys;
  int with_hash = 0;
  {
    std::ofstream out(file);
    out << "# agents of the lab\n\n";
    for (int i = 0; i < 300; ++i) {
      keys.push_back(generate_key_pair().public_key);
      with_hash += keys.back().find('#') != std::string::npos ? 1 : 0;
      out << keys.back() << (i % 3 == 0 ? "   # host " + std::to_string(i) : "") << "\n";
    }
  }
  ASSERT_GT(with_hash, 0) << "300 keys and none holds '#': the case this test is for did not occur";
  EXPECT_EQ(read_allowed_keys(file), keys);
  std::ofstream(file, std::ios::app) << "not-a-key\n";
  EXPECT_THROW(read_allowed_keys(file), Error);
}

TEST(Curve, AnAgentWithTheWrongServerKeyNeverJoins) {
  const test::Reference ref(test::distributed_scene());
  const CurveKeys server = generate_key_pair(), impostor = generate_key_pair(), agent = generate_key_pair();
  write_key_files(test::temp_path("wk-server"), server, true);
  write_key_files(test::temp_path("wk-impostor"), impostor, true);
  write_key_files(test::temp_path("wk-agent"), agent, true);
  ManagerOptions o = test::quick_manager("dynamic");
  o.curve = server;
  o.allowed_keys = {agent.public_key};
  Manager manager(ref.scene, o);
  // Allowed key, but it expects another manager: its handshake cannot complete.
  const auto misled = test::start_agents(
      manager, 1, {"--key", test::temp_path("wk-agent.key"), "--server-key", test::temp_path("wk-impostor.pub")});
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto right = test::start_agents(
      manager, 1, {"--key", test::temp_path("wk-agent.key"), "--server-key", test::temp_path("wk-server.pub")});
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  ASSERT_EQ(f.agents.size(), 1u);
  EXPECT_EQ(f.agents[0].pid, std::uint32_t(right->pids().front()));
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
}

TEST(Curve, AMisbehavingAgentIsBannedByItsKeyAcrossReconnects) {
  const test::Reference ref(test::distributed_scene());
  const CurveKeys server = generate_key_pair(), rogue = generate_key_pair(), good = generate_key_pair();
  write_key_files(test::temp_path("ban-server"), server, true);
  write_key_files(test::temp_path("ban-good"), good, true);
  ManagerOptions o = test::quick_manager("dynamic");
  o.curve = server;
  o.allowed_keys = {rogue.public_key, good.public_key};
  Manager manager(ref.scene, o);
  std::optional<ManagedFrame> result;
  std::thread run([&] { result = manager.render_frame(); });
  zmq::context_t ctx;
  auto curve_peer = [&] {
    zmq::socket_t s(ctx, zmq::socket_type::dealer);
    s.set(zmq::sockopt::linger, 0);
    s.set(zmq::sockopt::curve_serverkey, server.public_key);
    s.set(zmq::sockopt::curve_publickey, rogue.public_key);
    s.set(zmq::sockopt::curve_secretkey, rogue.secret_key);
    s.connect(manager.endpoints().front());
    return s;
  };
  {
    zmq::socket_t first = curve_peer();
    protocol::send(first, protocol::Hello{});
    // The manager answers a hello with a survey: the handshake went through.
    zmq::pollitem_t item{first.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(5000));
    ASSERT_TRUE(item.revents & ZMQ_POLLIN) << "the rogue's first connection was never answered";
    first.send(zmq::str_buffer("garbage, not a header"));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  const int refused_before = manager.refused_handshakes();
  zmq::socket_t again = curve_peer();  // a new routing id, the same key
  protocol::send(again, protocol::Hello{});
  zmq::pollitem_t item{again.handle(), 0, ZMQ_POLLIN, 0};
  zmq::poll(&item, 1, std::chrono::milliseconds(1500));
  EXPECT_FALSE(item.revents & ZMQ_POLLIN) << "the banned key was let in again";
  EXPECT_GT(manager.refused_handshakes(), refused_before);
  const auto agents = test::start_agents(
      manager, 1, {"--key", test::temp_path("ban-good.key"), "--server-key", test::temp_path("ban-server.pub")});
  run.join();
  manager.dismiss_agents();
  ASSERT_TRUE(result);
  EXPECT_GE(result->malformed, 1);
  EXPECT_LE(max_abs_difference(result->output.image, ref.expected), 1e-6);
}

TEST(Keygen, AnExistingKeyIsNeverOverwrittenUnlessForcedAndTheSecretIs0600) {
  const std::string stem = test::temp_path("keygen-once");
  std::filesystem::remove(stem + ".key");
  std::filesystem::remove(stem + ".pub");
  const CurveKeys a = generate_key_pair();
  write_key_files(stem, a);
  EXPECT_THROW(write_key_files(stem, generate_key_pair()), Error);
  EXPECT_EQ(read_key_pair(stem + ".key").secret_key, a.secret_key);
  EXPECT_EQ(std::filesystem::status(stem + ".key").permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  const CurveKeys b = generate_key_pair();
  write_key_files(stem, b, true);
  EXPECT_EQ(read_key_pair(stem + ".key").secret_key, b.secret_key);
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
