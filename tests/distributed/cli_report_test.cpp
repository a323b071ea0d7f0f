// `render --agents` and `manager` share one run-and-report path: their stats name the same
// figures (they had drifted: the manager's lacked frame_seconds and stripe_rows).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "host/image_io/image_writers.h"
#include "tests/distributed/distributed_fixture.h"
#include "tests/frame/child_process.h"
#include "tests/run_command.h"

namespace bc {
namespace {

class CliReport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::temp_path("cli_report");
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    // 512 x 256 rgba32f is 2 MiB: a 1 MiB --image-budget makes stripes.
    std::ofstream(scene()) << R"({
      "volume": {"procedural": "marschner-lobb", "dims": [32, 32, 32], "type": "uint8"},
      "transfer_function": {"points": [[0, 0, 0, 0, 0], [1, 1, 1, 1, 0.5]]},
      "camera": {"projection": "orthographic", "eye": [80, 80, 80], "target": [15.5, 15.5, 15.5], "up": [0, 0, 1], "height": 60},
      "image": {"width": 512, "height": 256},
      "render": {"step": 2, "tau": 1, "brick_size": 16}
    })";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path scene() const { return dir_ / "scene.json"; }

  static nlohmann::json read_json(const std::filesystem::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
  }
  static std::set<std::string> keys(const nlohmann::json& j) {
    std::set<std::string> k;
    for (const auto& [key, value] : j.items()) k.insert(key);
    return k;
  }

  // `command` run by bash with a file-size limit of `kib` KiB; its exit status and what it printed.
  static std::pair<int, std::string> run_limited(int kib, const std::string& command) {
    auto r = test::run_command("bash -c 'ulimit -f " + std::to_string(kib) + " && exec " + command + "'");
    return {r.status, std::move(r.out)};
  }
  std::vector<std::string> files_in_dir_except_scene() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir_))
      if (e.path() != scene()) names.push_back(e.path().filename().string());
    return names;
  }

  std::filesystem::path dir_;
};

TEST_F(CliReport, RenderWithAgentsAndManagerWriteTheSameStatsKeys) {
  const auto render_stats = dir_ / "render.json", manager_stats = dir_ / "manager.json";
  test::wait_child_peak(test::start_child({BRICKCAST_EXE, "render", scene().string(), "--agents", "local:1", "-o", "",
                                           "--image-budget", "1", "--stats", render_stats.string()}),
                        "render --agents");
  const std::string endpoint = "ipc://" + (dir_ / "manager.sock").string();
  test::wait_child_peak(
      test::start_child({BRICKCAST_EXE, "manager", scene().string(), "--bind", endpoint, "--agents", "local:1", "-o",
                         "", "--image-budget", "1", "--stats", manager_stats.string()}),
      "manager");
  const nlohmann::json r = read_json(render_stats), m = read_json(manager_stats);
  EXPECT_EQ(keys(r), keys(m));
  EXPECT_EQ(r.at("stripe_rows"), m.at("stripe_rows"));
  for (const nlohmann::json* j : {&r, &m}) {
    EXPECT_GT(j->at("stripes").get<int>(), 1) << j->dump();
    EXPECT_GE(j->at("stripes").get<int>() * j->at("stripe_rows").get<int>(), 256) << j->dump();
    EXPECT_EQ(j->at("frame_seconds").size(), 1u) << j->dump();
    EXPECT_EQ(j->at("agents").size(), 1u) << j->dump();
  }
}

TEST_F(CliReport, AVolumeFileRendersWithNoScene) {
  // A 24^3 uint8 NRRD holding a bright ball: `render FILE` needs no scene (issue #13).
  const auto volume = dir_ / "ball.nrrd";
  {
    std::ofstream f(volume, std::ios::binary);
    f << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 24 24 24\nencoding: raw\n\n";
    for (int k = 0; k < 24; ++k)
      for (int j = 0; j < 24; ++j)
        for (int i = 0; i < 24; ++i) {
          const double r2 = (i - 11.5) * (i - 11.5) + (j - 11.5) * (j - 11.5) + (k - 11.5) * (k - 11.5);
          f.put(static_cast<char>(r2 < 64 ? 250 : 10));
        }
  }
  const auto exr = dir_ / "ball.exr", stats = dir_ / "ball.json";
  test::wait_child_peak(test::start_child({BRICKCAST_EXE, "render", volume.string(), "-o", (dir_ / "ball.png").string(),
                                           "--exr", exr.string(), "--set", "image.width=64", "--set", "image.height=64",
                                           "--stats", stats.string()}),
                        "render FILE");
  ASSERT_TRUE(std::filesystem::exists(dir_ / "ball.png"));
  const Image image = read_exr(exr);
  const float centre = image.pixel(32, 32)[3], corner = image.pixel(0, 0)[3];
  EXPECT_GT(centre, 0.5f) << "the ball is in the middle of the default view";
  EXPECT_LT(corner, centre) << "and the view has room around it";
  EXPECT_EQ(read_json(stats).at("width"), 64);
}

TEST_F(CliReport, AFullDiskFailsEachOutputByNameAndLeavesNoPartialFile) {
  // A file-size limit is a full disk that the test can make: every write past it fails (EFBIG;
  // brickcast ignores SIGXFSZ so that it is an error, not a kill). 8 KiB is less than any of
  // this image's outputs.
  const std::string bin = BRICKCAST_EXE, sc = scene().string(), d = dir_.string();
  for (const auto& [outputs, name] : {std::pair{"-o ", "out.png"}, {"-o \"\" --exr ", "out.exr"}}) {
    const auto [rc, out] = run_limited(8, bin + " render " + sc + " " + outputs + d + "/" + name);
    EXPECT_EQ(rc, 1) << out;
    EXPECT_NE(out.find(name), std::string::npos) << "the error names the file: " << out;
    EXPECT_NE(out.find("File too large"), std::string::npos) << "the error says why: " << out;
    EXPECT_TRUE(files_in_dir_except_scene().empty()) << name << ": " << out;
  }
  // The manager's scheduling trace, a line per event, is written the same way.
  const auto [rc, out] = run_limited(1, bin + " manager " + sc + " --bind ipc://" + d + "/m.sock --agents local:1" +
                                            " -o \"\" --trace " + d + "/t.jsonl");
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("t.jsonl"), std::string::npos) << out;
  for (const std::string& name : files_in_dir_except_scene())
    EXPECT_EQ(name.find("t.jsonl"), std::string::npos) << "left behind: " << name << "\n" << out;
}

}  // namespace
}  // namespace bc
