// `brickcast render SCENE`: one frame in this process, with the reference, CPU or Vulkan
// renderer, written as PNG and/or EXR, with a summary and optional stats JSON.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/reference/reference_renderer.h"
#include "agent/vulkan/vulkan_brick_renderer.h"
#include "host/cli/commands.h"
#include "host/composite/cpu_compositor.h"
#include "host/error.h"
#include "host/frame/local_frame.h"
#include "host/image_io/image_writers.h"
#include "host/scene/scene_parser.h"
#include "host/volume/volume_source.h"
#include "host/vulkan/vulkan_compositor.h"
#include "host/vulkan/vulkan_context.h"

namespace bc::cli {

namespace {

struct RenderOptions {
  std::string scene;
  std::string png = "brickcast.png";
  std::string exr;
  std::string stats;
  std::string renderer = "vulkan";
  std::string compositor;  // default: the renderer's kind (reference and cpu: cpu)
  std::string device;
  std::vector<std::string> overrides;
  int threads = 0;
  bool srgb = false;
};

void write_stats(const std::string& file, const FrameStats& st, const Scene& scene) {
  nlohmann::json j = {{"wall_seconds", st.wall_seconds},
                      {"render_seconds", st.render_seconds},
                      {"composite_seconds", st.composite_seconds},
                      {"load_seconds", st.load_seconds},
                      {"samples", st.samples},
                      {"bricks_total", st.bricks_total},
                      {"bricks_rendered", st.bricks_rendered},
                      {"bricks_offscreen", st.bricks_offscreen},
                      {"renderer", st.renderer},
                      {"device", st.device},
                      {"compositor", st.compositor},
                      {"width", scene.image.width},
                      {"height", scene.image.height},
                      {"brick_size", scene.render.brick_size},
                      {"step", scene.render.step},
                      {"tau", scene.render.tau},
                      {"interpolation", to_string(scene.render.interpolation)},
                      {"tile_format", to_string(scene.render.tile_format)}};
  const std::string tmp = file + ".partial";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) throw Error(file + ": cannot write stats");
  }
  std::filesystem::rename(tmp, file);
}

void run_render(const RenderOptions& o) {
  const Scene scene = load_scene(o.scene, o.overrides);
  const auto volume = open_volume(scene.volume);
  const FrameSetup frame(scene, volume->info(), volume->default_window());

  FrameOutput out;
  if (o.renderer == "reference") {
    const auto t0 = std::chrono::steady_clock::now();
    ReferenceResult ref = render_reference(frame, *volume);
    out.image = std::move(ref.image);
    FrameStats& st = out.stats;
    st.wall_seconds = st.render_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.samples = ref.samples;
    st.bricks_total = st.bricks_rendered = 1;
    st.renderer = "reference";
    st.device = "cpu (double precision)";
    st.compositor = "none";
  } else {
    std::shared_ptr<VulkanContext> vk;
    auto vulkan = [&] {
      if (!vk) vk = VulkanContext::create(o.device);
      return vk;
    };
    std::unique_ptr<BrickRenderer> renderer;
    if (o.renderer == "cpu")
      renderer = std::make_unique<CpuBrickRenderer>(o.threads);
    else
      renderer = make_vulkan_brick_renderer(vulkan());
    const std::string comp = o.compositor.empty() ? (o.renderer == "vulkan" ? "vulkan" : "cpu") : o.compositor;
    std::unique_ptr<Compositor> compositor;
    if (comp == "vulkan")
      compositor = make_vulkan_compositor(vulkan());
    else
      compositor = std::make_unique<CpuCompositor>();
    out = render_local_frame(frame, *volume, *renderer, *compositor);
  }

  if (!o.png.empty()) write_png(o.png, out.image, scene.image.background, o.srgb);
  if (!o.exr.empty()) write_exr(o.exr, out.image);
  if (!o.stats.empty()) write_stats(o.stats, out.stats, scene);
  const FrameStats& st = out.stats;
  std::printf("brickcast render: %s, %dx%d, %s on %s, compositor %s\n", volume->describe().c_str(), scene.image.width,
              scene.image.height, st.renderer.c_str(), st.device.c_str(), st.compositor.c_str());
  std::printf("  %.3f s wall (%.3f s rendering), %.2f M samples, bricks %lld rendered / %lld total (%lld off-screen)\n",
              st.wall_seconds, st.render_seconds, double(st.samples) * 1e-6, (long long)st.bricks_rendered,
              (long long)st.bricks_total, (long long)st.bricks_offscreen);
  if (!o.png.empty()) std::printf("  wrote %s\n", o.png.c_str());
  if (!o.exr.empty()) std::printf("  wrote %s\n", o.exr.c_str());
}

}  // namespace

void register_render_command(CLI::App& app) {
  auto opts = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render one frame of a scene in this process");
  cmd->add_option("scene", opts->scene, "Scene JSON file")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", opts->png, "PNG output (final image over the background); '' for none");
  cmd->add_option("--exr", opts->exr, "EXR output: premultiplied RGBA32F before the background");
  cmd->add_option("--stats", opts->stats, "Write frame statistics as JSON");
  cmd->add_option("--renderer", opts->renderer, "reference | cpu | vulkan")
      ->check(CLI::IsMember({"reference", "cpu", "vulkan"}));
  cmd->add_option("--composite", opts->compositor, "cpu | vulkan (default: the renderer's)")
      ->check(CLI::IsMember({"cpu", "vulkan"}));
  cmd->add_option("--device", opts->device, "Vulkan device name (substring); default: a discrete GPU, else lavapipe");
  cmd->add_option("--set", opts->overrides, "Override a scene key: path.to.key=JSON (repeatable)");
  cmd->add_option("--threads", opts->threads, "CPU renderer threads (0: all)");
  cmd->add_flag("--srgb", opts->srgb, "Encode the PNG as sRGB instead of linear");
  cmd->callback([opts] { run_render(*opts); });
}

}  // namespace bc::cli
