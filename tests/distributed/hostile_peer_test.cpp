// Hostile peers in every phase of the manager: every message type of the protocol, with field
// values chosen to hit each check (frame 0 before any frame, bricks past the last, the survey
// and scene failure markers, attempts never sent, wrong payload counts and sizes, junk frames),
// sent by peers that said hello and by peers that did not, before the survey, while it is
// outstanding, during frames, between frames, during striped frames and after the last one.
// The manager must neither crash nor hang, and every image must equal the in-process one.
#include <atomic>
#include <cmath>
#include <functional>
#include <thread>

#include <zmq.hpp>

#include "host/error.h"
#include "host/protocol/zmq_transport.h"
#include "tests/distributed/distributed_fixture.h"

namespace bc {
namespace {

namespace proto = protocol;

std::vector<zmq::message_t> frames_of(std::initializer_list<std::string> parts) {
  std::vector<zmq::message_t> v;
  for (const auto& p : parts) v.emplace_back(p.data(), p.size());
  return v;
}

// One hostile message (after an optional hello) per entry.
std::vector<std::function<void(zmq::socket_t&)>> hostile_messages(std::uint32_t bricks) {
  std::vector<std::function<void(zmq::socket_t&)>> out;
  const std::uint32_t frames[] = {0, 1, 2, 3, 0xffffffffu};
  const std::uint32_t brick_ids[] = {0, bricks - 1, bricks, proto::Failed::kSurveyFailure,
                                     proto::Failed::kSceneFailure};
  for (std::uint32_t f : frames)
    for (std::uint32_t b : brick_ids) {
      out.push_back([=](zmq::socket_t& s) {
        proto::send(s, proto::Failed{f, b, 1}, frames_of({"\x1b[31mred\x1b[0m"}));
      });
      out.push_back([=](zmq::socket_t& s) { proto::send(s, proto::Failed{f, b, 0}, frames_of({""})); });
      out.push_back([=](zmq::socket_t& s) {
        proto::TileResult t;
        t.frame = f;
        t.brick = b;
        t.attempt = 1;
        t.rect = {0, 0, 2, 2};
        proto::send(s, t, frames_of({std::string(64, '\0')}));
      });
    }
  for (std::uint32_t f : frames) {
    out.push_back([=](zmq::socket_t& s) { proto::send(s, proto::SceneReady{f}); });
    out.push_back([=](zmq::socket_t& s) { proto::send(s, proto::Cancel{f, 0, 1}); });
    out.push_back([=](zmq::socket_t& s) { proto::send(s, proto::Scene{f}, frames_of({"{}", "{}"})); });
    out.push_back([=](zmq::socket_t& s) {
      proto::SurveyResult r;
      r.id = f;
      r.has_window = true;
      r.lo = std::nan("");
      r.hi = 1;
      proto::send(s, r, frames_of({"", "", ""}));
    });
    out.push_back([=](zmq::socket_t& s) {
      proto::SurveyResult r;
      r.id = f;
      r.has_ranges = true;
      r.bricks = 0xffffffffu;
      proto::send(s, r, frames_of({std::string(17, '\0'), "", ""}));
    });
    out.push_back([=](zmq::socket_t& s) {
      // A histogram counting more values than any volume of the scene's has points.
      proto::SurveyResult r;
      r.id = f;
      r.has_histogram = true;
      bc::ValueHistogram h;
      h.hi = 1;
      h.counts.fill(~std::uint64_t{0} / 2);
      const auto bytes = proto::encode_histogram(h);
      proto::send(s, r, frames_of({"", std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()), ""}));
    });
    out.push_back([=](zmq::socket_t& s) {
      proto::Job j;
      j.frame = f;
      j.rect = {0, 0, 1, 1};
      proto::send(s, j);
    });
  }
  out.push_back([](zmq::socket_t& s) { proto::send(s, proto::Heartbeat{}); });
  out.push_back([](zmq::socket_t& s) { proto::send(s, proto::Bye{}); });
  out.push_back([](zmq::socket_t& s) { proto::send(s, proto::Survey{7, true, true}, frames_of({"{}"})); });
  out.push_back([](zmq::socket_t& s) { proto::send(s, proto::Hello{}); });  // hello twice
  out.push_back([](zmq::socket_t& s) { s.send(zmq::message_t(), zmq::send_flags::none); });
  out.push_back([](zmq::socket_t& s) {
    for (int i = 0; i < 50; ++i) s.send(zmq::str_buffer("frame"), zmq::send_flags::sndmore);
    s.send(zmq::str_buffer("last"));
  });
  out.push_back([](zmq::socket_t& s) { proto::send(s, proto::Heartbeat{}, frames_of({"x", "y", "z", "w", "v"})); });
  return out;
}

// Sends every hostile message, each from a fresh peer, half of them after a hello.
class HostileRound {
 public:
  HostileRound(zmq::context_t& ctx, const std::string& endpoint, std::uint32_t bricks) {
    const auto messages = hostile_messages(bricks);
    for (std::size_t i = 0; i < messages.size(); ++i)
      for (bool hello : {false, true}) {
        peers_.emplace_back(ctx, zmq::socket_type::dealer);
        zmq::socket_t& s = peers_.back();
        s.set(zmq::sockopt::linger, 0);
        s.connect(endpoint);
        if (hello) {
          proto::Hello h;
          h.device = "hostile\x1b]0;title\x07";
          proto::send(s, h);
        }
        messages[i](s);
      }
  }

 private:
  std::vector<zmq::socket_t> peers_;
};

TEST(HostilePeers, EveryMessageInEveryManagerPhaseLeavesTheManagerUpAndTheImagesExact) {
  const test::Reference ref(test::distributed_scene());
  Manager manager(ref.scene, test::quick_manager("combined"));
  const std::string endpoint = manager.endpoints().front();
  const auto bricks = std::uint32_t(BrickGrid(ref.volume->info().dims, ref.scene.render.brick_size).brick_count());
  const Stripe top{0, ref.scene.image.height / 2};
  std::vector<ManagedFrame> frames;
  std::string error;
  std::atomic<bool> over{false};
  std::thread run([&] {
    try {
      frames.push_back(manager.render_frame());
      frames.push_back(manager.render_frame(top));
      frames.push_back(manager.render_frame());
    } catch (const std::exception& e) {
      error = e.what();
    }
    over = true;
  });
  zmq::context_t ctx;
  {
    // Before any agent: the survey is not yet asked, then asked of hostile peers.
    HostileRound before(ctx, endpoint, bricks);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    HostileRound surveying(ctx, endpoint, bricks);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  const auto agents = test::start_agents(manager, 2);
  // During the frames, between them and during the striped one: a round every 200 ms.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  while (!over && std::chrono::steady_clock::now() < deadline) {
    HostileRound during(ctx, endpoint, bricks);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_TRUE(over.load()) << "the frames did not finish";
  run.join();
  ASSERT_EQ(error, "");
  { HostileRound after(ctx, endpoint, bricks); }
  manager.dismiss_agents();
  ASSERT_EQ(frames.size(), 3u);
  int malformed = 0;
  for (const auto& f : frames) malformed += f.malformed;
  EXPECT_GT(malformed, 0) << "hostile messages were never counted";
  EXPECT_LE(max_abs_difference(frames[0].output.image, ref.expected), 1e-6);
  EXPECT_LE(max_abs_difference(frames[2].output.image, ref.expected), 1e-6);
  Image expected_top(ref.scene.image.width, top.rows);
  std::copy(ref.expected.rgba.begin(), ref.expected.rgba.begin() + std::ptrdiff_t(expected_top.rgba.size()),
            expected_top.rgba.begin());
  EXPECT_LE(max_abs_difference(frames[1].output.image, expected_top), 1e-6);
}

TEST(HostilePeers, AFailedMessageForFrameZeroWhileTheSurveyIsOutstandingIsIgnored) {
  // The crash of issue #10: on_failed indexed per-brick state that start_frame had not sized.
  const test::Reference ref(test::distributed_scene());
  Manager manager(ref.scene, test::quick_manager("dynamic"));
  std::optional<ManagedFrame> result;
  std::thread run([&] { result = manager.render_frame(); });
  zmq::context_t ctx;
  zmq::socket_t peer(ctx, zmq::socket_type::dealer);
  peer.set(zmq::sockopt::linger, 0);
  peer.connect(manager.endpoints().front());
  proto::send(peer, proto::Hello{});  // the first peer: it is asked to survey, and never answers
  for (std::uint16_t attempt : {0, 1})
    for (std::uint32_t brick : {0u, 1u, 5u}) proto::send(peer, proto::Failed{0, brick, attempt}, frames_of({"boom"}));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto agents = test::start_agents(manager, 2);
  run.join();
  manager.dismiss_agents();
  ASSERT_TRUE(result);
  EXPECT_LE(max_abs_difference(result->output.image, ref.expected), 1e-6);
}

// A peer that says hello and then sends heartbeats: every `period`, or (period 0) in bursts of a
// thousand with a millisecond between, which on two cores leaves the agents some CPU.
class HeartbeatingPeer {
 public:
  HeartbeatingPeer(const std::string& endpoint, std::chrono::milliseconds period)
      : thread_([this, endpoint, period] {
          zmq::context_t ctx;
          zmq::socket_t peer(ctx, zmq::socket_type::dealer);
          peer.set(zmq::sockopt::linger, 0);
          // Between frames the manager does not read: a blocking send would never see over_.
          peer.set(zmq::sockopt::sndtimeo, 50);
          peer.connect(endpoint);
          proto::send(peer, proto::Hello{});
          while (!over_) {
            proto::send(peer, proto::Heartbeat{});
            ++sent_;
            if (period.count() > 0)
              std::this_thread::sleep_for(period);
            else if (sent_ % 1000 == 0)
              std::this_thread::sleep_for(std::chrono::milliseconds(1));
          }
        }) {}
  ~HeartbeatingPeer() {
    over_ = true;
    thread_.join();
  }
  long sent() const { return sent_; }

 private:
  std::atomic<bool> over_{false};
  std::atomic<long> sent_{0};
  std::thread thread_;
};

TEST(HostilePeers, APeerThatHeartbeatsButNeverAnswersTheSurveyHoldsNothingUp) {
  // The first peer to connect is asked for the survey; it stays alive and never answers. After
  // --survey-hedge seconds the next agent is asked too, and the frame goes on.
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("combined");
  o.survey_hedge_s = 0.5;
  Manager manager(ref.scene, o);
  const HeartbeatingPeer mute(manager.endpoints().front(), std::chrono::milliseconds(100));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto agents = test::start_agents(manager, 2);
  const ManagedFrame f = manager.render_frame();
  manager.dismiss_agents();
  EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
}

TEST(HostilePeers, AFloodOfHeartbeatsFromOnePeerStarvesNeitherTheOtherAgentsNorTheFrame) {
  // One greeted peer floods the manager with heartbeats for the whole run. The manager must still
  // heartbeat the real agents (they reconnect after 3 missed ones, 0.75 s here), hear theirs,
  // and finish frames.
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("combined");
  o.heartbeat_s = 0.25;
  Manager manager(ref.scene, o);
  const auto agents = test::start_agents(manager, 2, {"--heartbeat", "0.25"});
  // A first frame before the flood: the real agents are agent-0 and agent-1, and surveyed.
  manager.render_frame();
  std::vector<ManagedFrame> frames;
  std::string error;
  long flooded = 0;
  {
    const HeartbeatingPeer flood(manager.endpoints().front(), std::chrono::milliseconds(0));
    try {
      for (int i = 0; i < 4; ++i) frames.push_back(manager.render_frame());
    } catch (const std::exception& e) {
      error = e.what();
    }
    flooded = flood.sent();
  }
  manager.dismiss_agents();
  ASSERT_EQ(error, "");
  EXPECT_GT(flooded, 10000) << "the peer did not flood";
  for (const auto& f : frames) {
    EXPECT_EQ(f.agents_lost, 0);
    EXPECT_LE(max_abs_difference(f.output.image, ref.expected), 1e-6);
  }
  // An agent that took the manager for gone would have said hello again, as agent-3 or later.
  for (const auto& f : frames)
    for (const AgentReport& a : f.agents)
      EXPECT_LT(std::stoi(a.name.substr(a.name.find('-') + 1)), 3) << a.name << ": the manager's heartbeats starved";
}

TEST(ManagerOptions, AnUnknownPolicyIsRefusedBeforeAnyWork) {
  const test::Reference ref(test::distributed_scene());
  try {
    Manager m(ref.scene, test::quick_manager("combind"));
    FAIL() << "a manager was made with policy 'combind'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--policy combind: unknown policy"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bc
