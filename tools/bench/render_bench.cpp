// Renderer benchmark: ms/frame and M samples/s for the CPU and Vulkan brick renderers on a
// scene (default scenes/ml256.json), median of N frames after one warm-up frame. Prints one
// line per renderer and, with --json, writes the figures. Not a test: figures, not verdicts.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "agent/renderers.h"
#include "host/composite/cpu_compositor.h"
#include "host/error.h"
#include "host/frame/local_frame.h"
#include "host/scene/scene_parser.h"
#include "host/volume/volume_source.h"
#include "host/vulkan/vulkan_compositor.h"
#include "host/vulkan/vulkan_context.h"

int main(int argc, char** argv) {
  CLI::App app{"brickcast renderer benchmark"};
  std::string scene_file = std::string(BRICKCAST_SOURCE_DIR) + "/scenes/ml256.json";
  std::vector<std::string> renderers{"cpu", "vulkan"}, overrides;
  std::string device, json_out;
  int frames = 5;
  app.add_option("scene", scene_file, "Scene JSON");
  app.add_option("--renderers", renderers, "cpu, vulkan");
  app.add_option("--frames", frames, "Timed frames per renderer (after one warm-up)");
  app.add_option("--device", device, "Vulkan device name");
  app.add_option("--set", overrides, "Scene override path=JSON");
  app.add_option("--json", json_out, "Write the figures as JSON");
  CLI11_PARSE(app, argc, argv);
  try {
    const bc::Scene scene = bc::load_scene(scene_file, overrides);
    const auto volume = bc::open_volume(scene.volume);
    const bc::FrameSetup frame(scene, volume->info(), volume->default_window());
    nlohmann::json out = nlohmann::json::object();
    for (const std::string& name : renderers) {
      std::shared_ptr<bc::VulkanContext> vk;
      std::unique_ptr<bc::BrickRenderer> renderer;
      std::unique_ptr<bc::Compositor> compositor;
      renderer = bc::make_brick_renderer(name, 0, vk, device);
      if (vk)
        compositor = bc::make_vulkan_compositor(vk);
      else
        compositor = std::make_unique<bc::CpuCompositor>();
      // Bricks are read once (the warm-up frame) and kept: the figure is rendering, not
      // procedural generation or file decoding.
      bc::BrickCache cache(std::uint64_t(4) << 30);
      bc::render_local_frame(frame, *volume, *renderer, *compositor, &cache);
      std::vector<double> ms;
      std::uint64_t samples = 0;
      for (int i = 0; i < frames; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const bc::FrameOutput f = bc::render_local_frame(frame, *volume, *renderer, *compositor, &cache);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        samples = f.stats.samples;
      }
      std::sort(ms.begin(), ms.end());
      const double median = ms[ms.size() / 2];
      std::printf("%-7s %-40s median %8.1f ms/frame  (min %.1f, max %.1f)  %7.1f M samples/s  %.2f M samples\n",
                  name.c_str(), renderer->device().c_str(), median, ms.front(), ms.back(),
                  double(samples) / (median * 1e3), double(samples) * 1e-6);
      out[name] = {{"device", renderer->device()}, {"median_ms", median}, {"ms", ms}, {"samples", samples}};
    }
    if (!json_out.empty()) std::ofstream(json_out) << out.dump(2) << "\n";
  } catch (const bc::Error& e) {
    std::fprintf(stderr, "render_bench: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
