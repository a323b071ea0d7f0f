// A hostile or wrong manager, seen from a real `brickcast agent` process: jobs whose fields do
// not match the frame are refused before anything is rendered or copied, volume paths outside
// the agent's --data-root folders are never opened, and what goes wrong with a file stays in
// the agent's log.
#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include <zlib.h>

#include <zmq.hpp>

#include "host/frame/stripes.h"
#include "host/protocol/zmq_transport.h"
#include "host/render/frame_setup.h"
#include "host/render/tile_footprint.h"
#include "tests/distributed/distributed_fixture.h"

extern char** environ;

namespace bc {
namespace {

namespace proto = protocol;
using nlohmann::json;

// A ROUTER playing the manager, with one real agent connected to it.
class FakeManager {
 public:
  FakeManager() : router_(ctx_, zmq::socket_type::router) {
    router_.set(zmq::sockopt::linger, 0);
    router_.bind("tcp://127.0.0.1:*");
    endpoint_ = router_.get(zmq::sockopt::last_endpoint);
  }
  const std::string& endpoint() const { return endpoint_; }
  int heartbeats = 0;  // heard from the agent so far

  // The next message from the agent other than a heartbeat (or nothing within `seconds`).
  std::optional<proto::Envelope> next(double seconds = 10) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      // A manager heartbeats its agents; an agent with a short --heartbeat would otherwise reconnect.
      if (!agent_.empty()) send(proto::Heartbeat{});
      zmq::pollitem_t item{router_.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, std::chrono::milliseconds(50));
      if (!(item.revents & ZMQ_POLLIN)) continue;
      proto::Received r = proto::receive(router_, true);
      if (r.envelope && std::holds_alternative<proto::Heartbeat>(r.envelope->message)) ++heartbeats;
      if (!r.envelope || std::holds_alternative<proto::Heartbeat>(r.envelope->message)) continue;
      agent_ = r.routing_id;
      return std::move(r.envelope);
    }
    return std::nullopt;
  }
  void send(const proto::Message& m, std::vector<zmq::message_t> payload = {}) {
    proto::send(router_, m, std::move(payload), agent_);
  }

 private:
  zmq::context_t ctx_;
  zmq::socket_t router_;
  std::string endpoint_, agent_;
};

std::vector<zmq::message_t> frames_of(std::initializer_list<std::string> parts) {
  std::vector<zmq::message_t> v;
  for (const auto& p : parts) v.emplace_back(p.data(), p.size());
  return v;
}

json procedural_scene() {
  return json::parse(R"({
    "volume": {"procedural": "marschner-lobb", "dims": [17, 17, 17], "type": "uint8"},
    "transfer_function": {"points": [[0, 0, 0, 0, 0], [1, 1, 1, 1, 0.5]]},
    "camera": {"projection": "orthographic", "eye": [40, 30, 20], "target": [8, 8, 8], "up": [0, 0, 1], "height": 30},
    "image": {"width": 32, "height": 32},
    "render": {"brick_size": 8}
  })");
}

json terms_for(const json& scene) {
  const json& d = scene["volume"]["dims"];
  return {{"data", "shared"},
          {"window", {0, 255}},
          {"volume", {{"dims", d}, {"spacing", {1, 1, 1}}, {"origin", {0, 0, 0}}, {"type", scene["volume"]["type"]}}}};
}

struct AgentUnderTest {
  FakeManager manager;
  std::unique_ptr<AgentLauncher> agent;
  explicit AgentUnderTest(std::vector<std::string> extra = {}) {
    extra.insert(extra.end(), {"--threads", "1"});
    agent = launch_agents(test::cpu_agents(1), manager.endpoint(), extra, BRICKCAST_EXE);
    const auto hello = manager.next();
    EXPECT_TRUE(hello && std::holds_alternative<proto::Hello>(hello->message));
  }
  ~AgentUnderTest() { manager.send(proto::Bye{}); }

  // Sends the scene as frame `frame`; returns the agent's answer.
  std::optional<proto::Envelope> load(const json& scene, std::uint32_t frame = 1) {
    manager.send(proto::Scene{frame}, frames_of({scene.dump(), terms_for(scene).dump()}));
    return manager.next();
  }
};

std::string failure_text(const std::optional<proto::Envelope>& e) {
  if (!e) return "(no answer)";
  if (!std::holds_alternative<proto::Failed>(e->message))
    return std::string("(a ") + proto::type_name(e->message) + ")";
  return e->payload[0].to_string();
}

TEST(HostileManager, JobsWhoseFieldsDoNotMatchTheFrameAreRefusedAndAGoodOneStillRenders) {
  AgentUnderTest t;
  const json scene = procedural_scene();
  const auto ready = t.load(scene);
  ASSERT_TRUE(ready && std::holds_alternative<proto::SceneReady>(ready->message));

  const Scene s = parse_scene(scene, "test", "/");
  VolumeInfo info;
  info.dims = {17, 17, 17};
  const FrameSetup frame(s, info, ValueRange{0, 255});
  const BrickGrid grid(info.dims, 8);
  const TileRect rect = tile_footprint(frame, grid, grid.index(3));
  auto job = [&](TileRect r, std::uint32_t brick = 3) {
    proto::Job j;
    j.frame = 1;
    j.brick = brick;
    j.attempt = 1;
    j.rect = r;
    return j;
  };
  const std::vector<std::pair<proto::Job, std::vector<zmq::message_t>>> bad = [&] {
    std::vector<std::pair<proto::Job, std::vector<zmq::message_t>>> v;
    v.emplace_back(job({rect.x + 20000, rect.y, rect.width, rect.height}), frames_of({}));  // outside the image
    v.emplace_back(job({rect.x, rect.y, rect.width + 1, rect.height}), frames_of({}));      // not the footprint
    v.emplace_back(job(rect, 8), frames_of({}));                                            // brick past the last
    proto::Job with_alpha = job(rect);
    with_alpha.has_alpha = true;
    v.emplace_back(with_alpha, frames_of({std::string(4, '\0')}));  // alpha of the wrong size
    std::vector<float> nan_alpha(std::size_t(rect.pixel_count()), std::nanf(""));
    std::vector<zmq::message_t> nan_frame;
    nan_frame.emplace_back(nan_alpha.data(), nan_alpha.size() * 4);
    v.emplace_back(with_alpha, std::move(nan_frame));  // NaN alpha
    proto::Job voxels = job(rect);
    voxels.inline_voxels = true;
    v.emplace_back(voxels, frames_of({"xx"}));  // voxels in a shared-mode frame
    proto::Job run = job(rect);  // contract §5.2: a run of 2 from brick (1, 1, 0) leaves the 2 x 2 x 2 grid
    run.run_length = 2;
    v.emplace_back(run, frames_of({}));
    proto::Job pair = job(rect, 2);  // a run that fits, with the rect of one brick only
    pair.run_length = 2;
    v.emplace_back(pair, frames_of({}));
    return v;
  }();
  for (const auto& [j, payload] : bad) {
    std::vector<zmq::message_t> copy;
    for (const auto& m : payload) copy.emplace_back(m.data(), m.size());
    t.manager.send(j, std::move(copy));
    const std::string why = failure_text(t.manager.next());
    EXPECT_EQ(why.rfind("job refused: ", 0), 0u) << why;
    if (j.run_length == 2 && j.brick == 3) {
      EXPECT_NE(why.find("run of 2 bricks from brick 3 leaves the grid on axis 0"), std::string::npos) << why;
    }
  }
  t.manager.send(job(rect));
  const auto tile = t.manager.next();
  ASSERT_TRUE(tile && std::holds_alternative<proto::TileResult>(tile->message)) << failure_text(tile);
  EXPECT_TRUE(
      rect_within(std::get<proto::TileResult>(tile->message).rect, rect));  // cropped to its visible part (contract §5)
}

TEST(HostileManager, AVolumePathOutsideTheDataRootsIsNeverOpenedNorItsSizeEchoed) {
  const auto root = std::filesystem::temp_directory_path() / "brickcast_data_root_test";
  std::filesystem::create_directories(root);
  AgentUnderTest t({"--data-root", root.string()});
  // /etc/hostname exists and is readable, and its size is not 17^3: a size mismatch would echo it.
  json scene = procedural_scene();
  scene["volume"] = {{"raw", "/etc/hostname"}, {"dims", {17, 17, 17}}, {"type", "uint8"}};
  const std::string why = failure_text(t.load(scene));
  EXPECT_NE(why.find("outside this agent's --data-root"), std::string::npos) << why;
  const auto size = std::to_string(std::filesystem::file_size("/etc/hostname"));
  EXPECT_EQ(why.find(" " + size + " "), std::string::npos) << why;
  // A link inside the root that leads outside it is outside.
  const auto link = root / "escape.raw";
  std::filesystem::remove(link);
  std::filesystem::create_symlink("/etc/hostname", link);
  scene["volume"]["raw"] = link.string();
  const std::string via_link = failure_text(t.load(scene, 2));
  EXPECT_NE(via_link.find("outside this agent's --data-root"), std::string::npos) << via_link;
  // Inside the root, a wrong file is refused without its size.
  const auto inside = root / "short.raw";
  std::ofstream(inside) << "12345";
  scene["volume"]["raw"] = inside.string();
  const std::string short_file = failure_text(t.load(scene, 3));
  EXPECT_NE(short_file.find("cannot be read on this agent"), std::string::npos) << short_file;
  EXPECT_EQ(short_file.find("5 bytes"), std::string::npos) << short_file;
}

TEST(HostileManager, AnAgentKeepsItsHeartbeatsWhileAFrameDecodesItsVolume) {
  // A gzip NRRD (float32 256^3: 67 MB decoded) is decoded whole, on the agent's first frame,
  // into a raw copy in its cache. That takes a good part of a second; a manager that heard no
  // heartbeat for 3 intervals (0.15 s here) would take the agent for lost.
  const auto root = std::filesystem::temp_directory_path() / "brickcast_slow_open_test";
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root);
  // The agent's decoded copy goes there; the variable is put back for the tests after this one.
  const char* saved = std::getenv("XDG_CACHE_HOME");
  const std::optional<std::string> xdg = saved ? std::optional<std::string>(saved) : std::nullopt;
  ::setenv("XDG_CACHE_HOME", (root / "cache").c_str(), 1);
  constexpr int kN = 256;
  const auto file = root / "big.nrrd";
  std::ofstream(file, std::ios::binary) << "NRRD0004\ntype: float\ndimension: 3\nsizes: " << kN << " " << kN << " "
                                        << kN << "\nencoding: gzip\nendian: little\n\n";
  gzFile gz = gzopen(file.c_str(), "ab1");
  ASSERT_NE(gz, nullptr);
  std::vector<float> slice(std::size_t(kN) * kN);
  for (int k = 0; k < kN; ++k) {
    for (std::size_t i = 0; i < slice.size(); ++i) slice[i] = float(k + i % 7);
    ASSERT_EQ(gzwrite(gz, slice.data(), unsigned(slice.size() * sizeof(float))), int(slice.size() * sizeof(float)));
  }
  gzclose(gz);
  AgentUnderTest t({"--data-root", root.string(), "--heartbeat", "0.05"});
  if (xdg)
    ::setenv("XDG_CACHE_HOME", xdg->c_str(), 1);
  else
    ::unsetenv("XDG_CACHE_HOME");
  json scene = procedural_scene();
  scene["volume"] = {{"file", file.string()}};
  json terms = {
      {"data", "shared"},
      {"window", {0, 262}},
      {"volume", {{"dims", {kN, kN, kN}}, {"spacing", {1, 1, 1}}, {"origin", {0, 0, 0}}, {"type", "float32"}}}};
  const int before = t.manager.heartbeats;
  const auto t0 = std::chrono::steady_clock::now();
  t.manager.send(proto::Scene{1}, frames_of({scene.dump(), terms.dump()}));
  const auto answer = t.manager.next(60);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(answer && std::holds_alternative<proto::SceneReady>(answer->message)) << failure_text(answer);
  ASSERT_GT(seconds, 0.3) << "the volume opened too fast for this test to tell";
  EXPECT_GE(t.manager.heartbeats - before, int(seconds / 0.05 / 3))
      << "heartbeats stopped during the " << seconds << " s the volume took to open";
  std::filesystem::remove_all(root);
}

TEST(HostileManager, AnAgentWithoutAManagerGivesUpAfterItsTime) {
  FakeManager nobody;  // binds, never answers
  // Started by hand: the launcher gives its agents a --give-up of its own.
  std::vector<std::string> argv{BRICKCAST_EXE, "agent", "--connect",   nobody.endpoint(),
                                "--give-up",   "1",     "--heartbeat", "0.2"};
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ), 0);
  int status = 0;
  pid_t done = 0;
  for (int i = 0; i < 100 && done == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    done = ::waitpid(pid, &status, WNOHANG);
  }
  ASSERT_EQ(done, pid) << "the agent did not give up within 10 s";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << "status " << status;
}

}  // namespace
}  // namespace bc
