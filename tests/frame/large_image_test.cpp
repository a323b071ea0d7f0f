// Issue #5: an 8192 x 8192 image with memory bounded by the image budget. `brickcast render`
// renders it in stripes and writes the PNG row by row; its peak RSS stays near the budget while
// the whole RGBA32F image alone would be 1 GiB, and its PNG equals the whole frame's.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "agent/cpu/cpu_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/image_io/image_writers.h"
#include "host/scene/scene_parser.h"
#include "host/volume/volume_source.h"
#include "tests/frame/child_process.h"
#include "tests/frame/png_decode.h"

namespace bc {
namespace {

// A small volume, one brick, large steps: the cost is the image, not the rendering.
constexpr const char* kScene = R"({
  "volume": {"procedural": "marschner-lobb", "dims": [33, 33, 33], "type": "uint8"},
  "transfer_function": {"points": [[0, 0, 0, 0.3, 0.02], [0.5, 1, 0.9, 0.2, 0.5], [1, 1, 1, 1, 0.3]]},
  "camera": {"projection": "orthographic", "eye": [60, 40, 90], "target": [16, 16, 16], "up": [0, 0, 1], "height": 400},
  "image": {"width": 8192, "height": 8192, "background": [0.1, 0.2, 0.3]},
  "render": {"step": 4, "tau": 1, "brick_size": 32}
})";

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(LargeImage, An8192SquareRendersInStripesWithinTheBudgetAndEqualsTheWholeFrame) {
  const auto dir = std::filesystem::temp_directory_path() / "brickcast_large_image_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto scene_file = dir / "scene.json";
  std::ofstream(scene_file) << kScene;
  const auto striped_png = dir / "striped.png";
  const std::uint64_t budget_mib = 64;
  const std::string budget = std::to_string(budget_mib);
  std::vector<std::string> args{BRICKCAST_EXE,        "render",  scene_file.string(),      "--renderer", "cpu",
                                "--threads",          "2",       "--image-budget",         budget,       "-o",
                                striped_png.string(), "--stats", (dir / "s.json").string()};
  const double peak_mib = double(test::wait_child_peak(test::start_child(args), "brickcast render")) / (1 << 20);
  const double whole_image_mib = 8192.0 * 8192.0 * 16 / (1 << 20);
  std::printf("8192^2 in stripes: peak RSS %.1f MiB (budget %llu MiB; the whole RGBA32F image is %.0f MiB)\n", peak_mib,
              (unsigned long long)budget_mib, whole_image_mib);
  // The budget plus the process's own (~20 MiB: libraries, the brick, the PNG encoder).
  EXPECT_LT(peak_mib, double(budget_mib) + 64);

  // The whole frame in this process, written by the same PNG encoder: byte-equal files.
  const Scene scene = parse_scene(nlohmann::json::parse(kScene), "large image scene", "/");
  const auto volume = open_volume(scene.volume);
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  const auto whole_png = dir / "whole.png";
  {
    const FrameOutput whole = render_local_frame(frame, *volume, renderer, compositor);
    write_png(whole_png, whole.image, scene.image.background);
  }
  // Equal bytes prove nothing if both files are empty or broken: each must be an 8192² PNG.
  for (const auto& png : {striped_png, whole_png}) {
    const auto decoded = test::decode_png(png);
    ASSERT_TRUE(decoded.has_value()) << png << " is missing, empty or not a PNG";
    EXPECT_EQ(decoded->width, 8192u) << png;
    EXPECT_EQ(decoded->height, 8192u) << png;
  }
  EXPECT_TRUE(slurp(striped_png) == slurp(whole_png)) << "the striped PNG differs from the whole frame's";
  const auto stats = nlohmann::json::parse(slurp(dir / "s.json"));
  EXPECT_GT(stats.at("stripes").get<int>(), 8);
  std::filesystem::remove_all(dir);
}

TEST(LargeImage, AnExrOverTheBudgetIsRefusedBeforeRenderingNamingTheMemory) {
  const auto dir = std::filesystem::temp_directory_path() / "brickcast_large_exr_test";
  std::filesystem::create_directories(dir);
  const auto scene_file = dir / "scene.json";
  std::ofstream(scene_file) << kScene;
  const auto out = dir / "out.txt";
  const std::string cmd = std::string(BRICKCAST_EXE) + " render " + scene_file.string() +
                          " --renderer cpu --image-budget 64 -o " + (dir / "x.png").string() + " --exr " +
                          (dir / "x.exr").string() + " > " + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_NE(status, 0);
  const std::string said = slurp(out);
  EXPECT_NE(said.find("tinyexr writes only whole images; 8192x8192 needs 2048 MiB"), std::string::npos) << said;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.exr"));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bc
