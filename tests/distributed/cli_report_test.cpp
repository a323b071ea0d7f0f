// `render --agents` and `manager` share one run-and-report path: their stats name the same
// figures (they had drifted: the manager's lacked frame_seconds and stripe_rows).
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/distributed/distributed_fixture.h"
#include "tests/frame/child_process.h"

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

}  // namespace
}  // namespace bc
