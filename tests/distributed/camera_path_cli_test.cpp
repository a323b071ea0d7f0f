// Camera paths and the default transfer function through the binary, as a user runs them:
// `render --orbit` with a pool of local agents equals the single renders of its frames; the
// default transfer function (contract §2.1) is the same in-process and distributed; bad input
// names the key and writes nothing; a video without ffmpeg leaves the PNG frames.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/image_io/image_writers.h"
#include "host/io/private_dir.h"
#include "tests/run_command.h"

namespace bc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using CliRun = test::CommandRun;

CliRun run(const fs::path& dir, const std::string& args, const std::string& env = "") {
  return test::run_command("cd '" + dir.string() + "' && XDG_CACHE_HOME='" + (dir / "cache").string() + "' " + env +
                           " " BRICKCAST_EXE " " + args);
}

json read_json(const fs::path& p) { return json::parse(std::ifstream(p)); }

// 24^3 uint8: a ball of 200 in a shell of 90, in 0 outside (most of the box, as in a scan).
class CameraPathCli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::vector<unsigned char> v(24 * 24 * 24);
    for (int z = 0; z < 24; ++z)
      for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 24; ++x) {
          const double r = std::hypot(x - 11.5, y - 11.5, z - 11.5);
          v[std::size_t((z * 24 + y) * 24 + x)] = r < 5 ? 200 : r < 10 ? 90 : 0;
        }
    std::ofstream(dir_ / "ball.raw", std::ios::binary)
        .write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size()));
    std::ofstream(dir_ / "scene.json") << R"({
      "volume": {"raw": "ball.raw", "dims": [24, 24, 24], "type": "uint8"},
      "camera": {"fit": "sphere"},
      "image": {"width": 48, "height": 40},
      "render": {"step": 1, "brick_size": 8}
    })";
  }
  void write_scene(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  std::set<std::string> files() const {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_.path())) out.insert(e.path().filename().string());
    return out;
  }

  PrivateDir dir_{"brickcast-camera-path"};
};

TEST_F(CameraPathCli, TheDefaultTransferFunctionIsTheSameInProcessAndDistributed) {
  const CliRun local =
      run(dir_.path(), "render scene.json --renderer cpu --composite cpu -o '' --exr a.exr --stats a.json");
  ASSERT_EQ(local.status, 0) << local.out;
  // The agents compute the histogram themselves: no cache left from the run above.
  fs::remove(dir_ / "ball.raw.brickcast-ranges-b8.json");
  const CliRun dist = run(dir_.path(), "render scene.json --agents local:2:cpu -o '' --exr b.exr --stats b.json");
  ASSERT_EQ(dist.status, 0) << dist.out;
  const json a = read_json(dir_ / "a.json"), b = read_json(dir_ / "b.json");
  EXPECT_EQ(a.at("transfer_function"), b.at("transfer_function"));
  // 13824 points: 0 for the most, so the median is 0 and the ramp starts just above it.
  const auto& points = a.at("transfer_function").at("points");
  ASSERT_GE(points.size(), 3u);
  EXPECT_EQ(points[1][4].get<double>(), 0.0) << points.dump();
  EXPECT_LT(points[1][0].get<double>(), 0.01) << "the ramp starts at the median (0): " << points.dump();
  EXPECT_LE(max_abs_difference(read_exr(dir_ / "a.exr"), read_exr(dir_ / "b.exr")), 1e-6);
}

TEST_F(CameraPathCli, AnOrbitOf8FramesWithTwoAgentsEqualsEightSingleRenders) {
  const CliRun orbit =
      run(dir_.path(), "render scene.json --orbit 8 --agents local:2:cpu -o '' --exr o.exr --stats o.json");
  ASSERT_EQ(orbit.status, 0) << orbit.out;
  EXPECT_NE(orbit.out.find("frame 8/8"), std::string::npos) << orbit.out;
  EXPECT_NE(orbit.out.find("ETA"), std::string::npos) << orbit.out;
  std::set<std::string> agents_first, agents_last;
  for (int i = 0; i < 8; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "o-%04d", i);
    const json st = read_json(dir_ / (std::string(name) + ".json"));
    EXPECT_EQ(st.at("frame"), i);
    std::set<std::string>& agents = i == 0 ? agents_first : agents_last;
    if (i == 0 || i == 7)
      for (const auto& a : st.at("agents")) agents.insert(a.at("name").get<std::string>());
    const json& c = st.at("camera");
    const std::string single =
        "render scene.json --renderer cpu --composite cpu -o '' --exr single.exr --set 'camera.eye=" +
        c.at("eye").dump() + "' --set 'camera.target=" + c.at("target").dump() +
        "' --set 'camera.up=" + c.at("up").dump() + "'";
    const CliRun one = run(dir_.path(), single);
    ASSERT_EQ(one.status, 0) << one.out;
    EXPECT_LE(max_abs_difference(read_exr(dir_ / (std::string(name) + ".exr")), read_exr(dir_ / "single.exr")), 1e-6)
        << "frame " << i;
  }
  EXPECT_GT(max_abs_difference(read_exr(dir_ / "o-0000.exr"), read_exr(dir_ / "o-0002.exr")), 1e-3)
      << "the frames show the volume from different sides";
  EXPECT_EQ(agents_first.size(), 2u);
  EXPECT_EQ(agents_first, agents_last) << "the same two agents render every frame";
}

TEST_F(CameraPathCli, BadPathsAreErrorsNamingTheKeyAndWriteNothing) {
  const auto before = files();
  const CliRun zero = run(dir_.path(), "render scene.json --orbit 0 -o out.png");
  EXPECT_NE(zero.status, 0);
  EXPECT_LT(zero.status, 128) << "refused, not killed";
  EXPECT_NE(zero.out.find("--orbit"), std::string::npos) << zero.out;
  write_scene(
      "order.json",
      R"({"volume": {"raw": "ball.raw", "dims": [24, 24, 24], "type": "uint8"}, "image": {"width": 8, "height": 8},
      "animation": {"keyframes": [{"time": 1}, {"time": 0}]}})");
  const CliRun order = run(dir_.path(), "render order.json -o out.png");
  EXPECT_EQ(order.status, 1);
  EXPECT_NE(order.out.find("animation.keyframes[1].time"), std::string::npos) << order.out;
  write_scene(
      "zoom.json",
      R"({"volume": {"raw": "ball.raw", "dims": [24, 24, 24], "type": "uint8"}, "image": {"width": 8, "height": 8},
      "animation": {"keyframes": [{"time": 0, "camera": {"zoom": -1}}, {"time": 1}]}})");
  const CliRun zoom = run(dir_.path(), "render zoom.json -o out.png");
  EXPECT_EQ(zoom.status, 1);
  EXPECT_NE(zoom.out.find("animation.keyframes[0].camera.zoom"), std::string::npos) << zoom.out;
  auto after = files();
  after.erase("order.json");
  after.erase("zoom.json");
  EXPECT_EQ(after, before) << "nothing written";
}

TEST_F(CameraPathCli, AVideoWithoutFfmpegSaysSoAndLeavesThePngFrames) {
  const fs::path empty = dir_ / "no-ffmpeg";
  fs::create_directories(empty);
  const CliRun r =
      run(dir_.path(), "render scene.json --orbit 3 --renderer cpu -o spin.mp4", "PATH='" + empty.string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("ffmpeg is not installed"), std::string::npos) << r.out;
  for (const char* f : {"spin-0000.png", "spin-0001.png", "spin-0002.png"}) EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  EXPECT_FALSE(fs::exists(dir_ / "spin.mp4"));
}

// Only where ffmpeg is installed (tools/setup.sh does not install it): skipped elsewhere.
TEST_F(CameraPathCli, AVideoHoldsExactlyThisRunsFramesAndNoPartialFileIsLeft) {
  if (test::run_command("command -v ffmpeg && command -v ffprobe").status != 0)
    GTEST_SKIP() << "ffmpeg or ffprobe is not installed";
  // A longer run first: its later frames stay beside the shorter run's and must not be encoded.
  const CliRun eight = run(dir_.path(), "render scene.json --orbit 8 --renderer cpu -o spin.webm");
  ASSERT_EQ(eight.status, 0) << eight.out;
  const CliRun four = run(dir_.path(), "render scene.json --orbit 4 --renderer cpu -o spin.webm");
  ASSERT_EQ(four.status, 0) << four.out;
  EXPECT_NE(four.out.find("encoding: ffmpeg"), std::string::npos) << four.out;
  const auto probe = test::run_command(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 '" +
      (dir_ / "spin.webm").string() + "'");
  ASSERT_EQ(probe.status, 0) << probe.out;
  EXPECT_EQ(std::atoi(probe.out.c_str()), 4) << probe.out;
  for (const auto& e : fs::directory_iterator(dir_.path()))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace bc
