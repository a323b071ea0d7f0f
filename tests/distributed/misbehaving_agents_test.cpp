// Agents that send malformed messages are logged, counted and dropped; their jobs go to the
// well-behaved agents and the image is unchanged.
#include <atomic>
#include <cmath>
#include <cstring>
#include <functional>
#include <thread>

#include <zmq.hpp>

#include "agent/frame_assets.h"
#include "host/error.h"
#include "host/protocol/zmq_transport.h"
#include "tests/distributed/distributed_fixture.h"

namespace bc {
namespace {

namespace proto = protocol;

// A client that speaks the protocol correctly until its first job (a survey it answers as a
// real agent does), then answers the job with whatever `reply` sends.
struct FakeAgent {
  zmq::socket_t socket;
  std::function<void(zmq::socket_t&, const proto::Job&)> reply;
  OpenedVolume opened;
  bool survey_answered = false;
  int survey_bricks_off_by = 0;  // nonzero: a malformed survey result (that many bricks too few)

  FakeAgent(zmq::context_t& ctx, const std::string& endpoint, std::function<void(zmq::socket_t&, const proto::Job&)> r)
      : socket(ctx, zmq::socket_type::dealer), reply(std::move(r)) {
    socket.set(zmq::sockopt::linger, 0);
    socket.connect(endpoint);
    proto::Hello h;
    h.device = "fake";
    h.inflight = 1;
    proto::send(socket, h);
  }

  // Returns true once it has answered a job.
  bool step() {
    zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(10));
    if (!(item.revents & ZMQ_POLLIN)) return false;
    proto::Received r = proto::receive(socket, false);
    if (!r.envelope) return false;
    if (const auto* s = std::get_if<proto::Scene>(&r.envelope->message))
      proto::send(socket, proto::SceneReady{s->frame});
    if (const auto* s = std::get_if<proto::Survey>(&r.envelope->message)) {
      const VolumeSurvey v = survey_volume(r.envelope->payload[0].to_string(), s->want_window, s->want_ranges,
                                           s->want_histogram, 0, opened, {});
      proto::SurveyResult a;
      a.id = s->id;
      a.has_window = bool(v.window);
      if (v.window) a.lo = v.window->lo, a.hi = v.window->hi;
      a.has_ranges = bool(v.ranges);
      std::vector<zmq::message_t> payload;
      if (v.ranges) {
        auto ranges = *v.ranges;
        ranges.resize(ranges.size() - std::size_t(survey_bricks_off_by));
        a.bricks = std::uint32_t(ranges.size());
        const auto bytes = proto::encode_ranges(ranges);
        payload.emplace_back(bytes.data(), bytes.size());
      } else {
        payload.emplace_back(0);
      }
      a.has_histogram = bool(v.histogram);
      if (v.histogram) {
        const auto bytes = proto::encode_histogram(*v.histogram);
        payload.emplace_back(bytes.data(), bytes.size());
      } else {
        payload.emplace_back(0);
      }
      payload.emplace_back(0);  // no level ranges
      proto::send(socket, a, std::move(payload));
      survey_answered = true;
    }
    if (const auto* j = std::get_if<proto::Job>(&r.envelope->message)) {
      reply(socket, *j);
      return true;
    }
    return false;
  }
};

proto::TileResult tile_for(const proto::Job& j) {
  proto::TileResult t;
  t.frame = j.frame;
  t.brick = j.brick;
  t.attempt = j.attempt;
  t.format = TileFormat::RGBA32F;
  t.rect = j.rect;
  return t;
}

std::vector<zmq::message_t> pixels(std::int64_t count, float value) {
  std::vector<float> px(static_cast<std::size_t>(count) * 4, value);
  std::vector<zmq::message_t> v;
  v.emplace_back(px.data(), px.size() * sizeof(float));
  return v;
}

TEST(MisbehavingAgents, MalformedMessagesDropTheirSenderAndLeaveTheImageIdentical) {
  const test::Reference ref(test::distributed_scene());
  Manager manager(ref.scene, test::quick_manager("dynamic"));
  std::optional<ManagedFrame> result;
  std::thread run([&] { result = manager.render_frame(); });

  using Reply = std::function<void(zmq::socket_t&, const proto::Job&)>;
  const std::vector<std::pair<const char*, Reply>> misbehaviours = {
      {"payload of the wrong size",
       [](zmq::socket_t& s, const proto::Job& j) {
         proto::send(s, tile_for(j), pixels(j.rect.pixel_count() - 1, 0.1f));
       }},
      {"unknown brick",
       [](zmq::socket_t& s, const proto::Job& j) {
         auto t = tile_for(j);
         t.brick = 999999;
         proto::send(s, t, pixels(j.rect.pixel_count(), 0.1f));
       }},
      {"rect outside the image",
       [](zmq::socket_t& s, const proto::Job& j) {
         auto t = tile_for(j);
         t.rect.x = 10000;
         proto::send(s, t, pixels(j.rect.pixel_count(), 0.1f));
       }},
      {"NaN pixels",
       [](zmq::socket_t& s, const proto::Job& j) {
         proto::send(s, tile_for(j), pixels(j.rect.pixel_count(), std::nanf("")));
       }},
      {"a huge length field",
       [](zmq::socket_t& s, const proto::Job& j) {
         auto t = tile_for(j);
         t.rect.width = t.rect.height = 1 << 30;
         proto::send(s, t, pixels(4, 0.1f));
       }},
      {"a truncated header",
       [](zmq::socket_t& s, const proto::Job& j) {
         const auto bytes = proto::encode(tile_for(j));
         s.send(zmq::buffer(bytes.data(), bytes.size() - 3), zmq::send_flags::sndmore);
         s.send(zmq::str_buffer("x"));
       }},
      {"bad magic", [](zmq::socket_t& s, const proto::Job&) { s.send(zmq::str_buffer("garbage, not a header")); }},
      {"extra payload frames",
       [](zmq::socket_t& s, const proto::Job& j) {
         auto px = pixels(j.rect.pixel_count(), 0.1f);
         px.emplace_back(8);
         proto::send(s, tile_for(j), std::move(px));
       }},
  };
  zmq::context_t ctx;
  std::vector<std::unique_ptr<FakeAgent>> fakes;
  for (const auto& m : misbehaviours)
    fakes.push_back(std::make_unique<FakeAgent>(ctx, manager.endpoints().front(), m.second));
  std::vector<bool> answered(fakes.size(), false);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::count(answered.begin(), answered.end(), true) < int(fakes.size()) &&
         std::chrono::steady_clock::now() < deadline)
    for (std::size_t i = 0; i < fakes.size(); ++i)
      if (!answered[i]) answered[i] = fakes[i]->step();
  for (std::size_t i = 0; i < fakes.size(); ++i)
    EXPECT_TRUE(answered[i]) << misbehaviours[i].first << ": never got a job";

  const auto agents = test::start_agents(manager, 2);
  run.join();
  manager.dismiss_agents();
  ASSERT_TRUE(result);
  EXPECT_EQ(result->malformed, int(misbehaviours.size()));
  EXPECT_LE(max_abs_difference(result->output.image, ref.expected), 1e-6);
}

TEST(MisbehavingAgents, AMalformedSurveyResultDropsItsSenderAndTheNextAgentSurveys) {
  const test::Reference ref(test::distributed_scene());
  Manager manager(ref.scene, test::quick_manager("dynamic"));
  std::optional<ManagedFrame> result;
  std::thread run([&] { result = manager.render_frame(); });
  zmq::context_t ctx;
  FakeAgent fake(ctx, manager.endpoints().front(), [](zmq::socket_t&, const proto::Job&) {});
  fake.survey_bricks_off_by = 1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!fake.survey_answered && std::chrono::steady_clock::now() < deadline) fake.step();
  ASSERT_TRUE(fake.survey_answered) << "the first agent was never asked to survey";
  const auto agents = test::start_agents(manager, 2);
  run.join();
  manager.dismiss_agents();
  ASSERT_TRUE(result);
  EXPECT_EQ(result->malformed, 1);
  EXPECT_LE(max_abs_difference(result->output.image, ref.expected), 1e-6);
}

TEST(FailingBricks, ABrickThatFailsOnEveryAttemptFailsTheFrameNamingIt) {
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("dynamic");
  o.max_attempts = 2;
  Manager manager(ref.scene, o);
  std::string error;
  std::atomic<bool> over{false};
  std::thread run([&] {
    try {
      manager.render_frame();
    } catch (const Error& e) {
      error = e.what();
    }
    over = true;
  });
  zmq::context_t ctx;
  FakeAgent fake(ctx, manager.endpoints().front(), [](zmq::socket_t& s, const proto::Job& j) {
    std::vector<zmq::message_t> why;
    why.emplace_back(std::string("out of memory"));
    proto::send(s, proto::Failed{j.frame, j.brick, j.attempt}, std::move(why));
  });
  // Keep answering every job with a failure until the manager gives up.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!over && std::chrono::steady_clock::now() < deadline) fake.step();
  run.join();
  EXPECT_NE(error.find("failed on 2 attempts"), std::string::npos) << error;
  EXPECT_NE(error.find("brick "), std::string::npos) << error;
  EXPECT_NE(error.find("out of memory"), std::string::npos) << error;
}

TEST(NoAgents, TheManagerSaysSoAndGivesUpAfterItsTimeout) {
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("dynamic");
  o.no_agents_timeout_s = 0.5;
  Manager manager(ref.scene, o);
  try {
    manager.render_frame();
    FAIL() << "rendered with no agents";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no agents connected"), std::string::npos) << e.what();
  }
}

TEST(ManagerOptions, AnEndpointThatCannotBeBoundIsAnErrorNamingIt) {
  const test::Reference ref(test::distributed_scene());
  ManagerOptions o = test::quick_manager("dynamic");
  o.bind = {"ipc:///nonexistent-brickcast-folder/m.sock"};
  try {
    Manager manager(ref.scene, o);
    FAIL() << "bound " << o.bind[0];
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot bind ipc:///nonexistent-brickcast-folder/m.sock: No such file"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace bc
