#pragma once
// Real processes on real sockets: a Manager in this process, `brickcast agent` processes
// started by the AgentLauncher (or fake clients written in the test), on loopback.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "agent/cpu/cpu_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/frame/stripes.h"
#include "host/manager/agent_launcher.h"
#include "host/manager/manager.h"
#include "host/scene/scene_parser.h"
#include "host/volume/volume_pyramid.h"
#include "host/volume/volume_source.h"

namespace bc::test {

// Marschner–Lobb at a size whose frame lasts long enough to interfere with (about a second).
inline Scene distributed_scene(double tau = 1.0, int brick = 8) {
  const auto doc = nlohmann::json::parse(R"({
    "volume": {"procedural": "marschner-lobb", "dims": [49, 49, 49], "type": "uint8"},
    "transfer_function": {"points": [[0, 0, 0, 0.2, 0.02], [0.5, 1, 0.9, 0.2, 0.5], [0.55, 0.9, 0.4, 0.1, 0.02],
                                     [1, 1, 1, 1, 0.2]]},
    "camera": {"projection": "perspective", "eye": [120, -70, 90], "target": [24, 24, 24], "up": [0, 0, 1], "fov_y": 35},
    "image": {"width": 96, "height": 80},
    "render": {"step": 0.25}
  })");
  Scene s = parse_scene(doc, "distributed test scene", "/");
  s.render.tau = tau;
  s.render.brick_size = brick;
  return s;
}

inline Image in_process_image(const Scene& scene, const VolumeSource& volume) {
  const FrameSetup frame(scene, volume.info(), volume.default_window());
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  if (scene.render.lod_max_level == 0) return render_local_frame(frame, volume, renderer, compositor).image;
  // contract §13: the CPU caster in process, from a pyramid of its own.
  const VolumePyramid pyramid(scene.volume, volume, scene.render.lod_max_level, frame.window);
  const BrickGrid grid(volume.info().dims, scene.render.brick_size);
  const FrameLevels levels = frame_levels(pyramid, grid, false);  // no empty skip: the image is the same
  return render_local_frame(frame, volume, renderer, compositor, nullptr, {}, std::nullopt, &levels).image;
}

// The scene, its volume and the in-process image every distributed frame must reproduce.
struct Reference {
  Scene scene;
  std::shared_ptr<const VolumeSource> volume;
  Image expected;

  explicit Reference(Scene s)
      : scene(std::move(s)), volume(open_volume(scene.volume)), expected(in_process_image(scene, *volume)) {}
};

// The frame in horizontal stripes of about 9 rows (stripes.h), each a frame of its own on
// `manager`, stacked into the whole image; every stripe's frame must be clean.
inline Image render_in_stripes(Manager& manager, const Scene& scene) {
  const int w = scene.image.width, h = scene.image.height;
  const auto stripes = plan_stripes(w, h, std::uint64_t(w) * kStripeBytesPerPixel * 9);
  EXPECT_GT(stripes.size(), 5u);
  Image stacked(w, h);
  for (const Stripe& s : stripes) {
    const ManagedFrame f = manager.render_frame(s);
    EXPECT_EQ(f.output.image.height, s.rows);
    EXPECT_EQ(f.malformed, 0);
    if (f.output.image.height != s.rows) continue;
    std::copy(f.output.image.rgba.begin(), f.output.image.rgba.end(), stacked.pixel(0, s.y0));
  }
  return stacked;
}

inline std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "brickcast_distributed_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

inline std::vector<nlohmann::json> read_trace(const std::string& file) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

inline ManagerOptions quick_manager(const std::string& policy) {
  ManagerOptions o;
  o.policy = policy;
  o.log_progress = false;
  o.no_agents_timeout_s = 20;
  return o;
}

inline AgentPool cpu_agents(int n) {
  AgentPool p;
  p.count = n;
  p.device = "cpu";
  return p;
}

inline std::unique_ptr<AgentLauncher> start_agents(const Manager& m, int n, std::vector<std::string> extra = {}) {
  extra.insert(extra.end(),
               {"--threads", "1", "--inflight", "2", "--data-root", std::filesystem::temp_directory_path().string()});
  return launch_agents(cpu_agents(n), m.endpoints().front(), extra, BRICKCAST_EXE);
}

// One agent on the Vulkan device (lavapipe here), two jobs in flight.
inline std::unique_ptr<AgentLauncher> start_vulkan_agent(const Manager& m) {
  AgentPool vulkan = cpu_agents(1);
  vulkan.device = "vulkan";
  return launch_agents(vulkan, m.endpoints().front(), {"--inflight", "2"}, BRICKCAST_EXE);
}

}  // namespace bc::test
