// `brickcast render SCENE`: one frame, in this process (reference, CPU or Vulkan renderer) or,
// with --agents, by a manager and the agents it starts.
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agent/reference/reference_renderer.h"
#include "agent/renderers.h"
#include "host/cli/commands.h"
#include "host/cli/distributed_options.h"
#include "host/cli/frame_report.h"
#include "host/cli/frame_sequence.h"
#include "host/composite/cpu_compositor.h"
#include "host/error.h"
#include "host/frame/local_frame.h"
#include "host/scene/camera_path.h"
#include "host/scene/scene_parser.h"
#include "host/scene/volume_file_scene.h"
#include "host/study/quality_choice.h"
#include "host/volume/volume_pyramid.h"
#include "host/volume/volume_source.h"
#include "host/vulkan/vulkan_compositor.h"
#include "host/vulkan/vulkan_context.h"

namespace bc::cli {

namespace {

struct RenderOptions {
  std::string scene;
  OutputOptions output;
  std::string renderer = "vulkan";
  std::string compositor;  // default: vulkan with the Vulkan renderer, else cpu
  std::string device;
  std::vector<std::string> overrides;
  int threads = 0;
  int frames = 1;
  std::string quality;  // psnr=DB
  DistributedOptions distributed;
  int orbit = 0;  // contract §16: frames of an orbit (0: none)
  std::string axis = "up";
  std::optional<double> elevation;
  double fps = 24;  // of an encoded video
};

// contract §13: the pyramid and its levels' ranges when the frame asks for levels of detail
// (the CPU and Vulkan casters), else null. Built (or found in the cache) once, before the first frame.
struct LodLevels {
  std::unique_ptr<VolumePyramid> pyramid;
  FrameLevels levels;
};
using LodLevelsPtr = std::unique_ptr<LodLevels>;

LodLevelsPtr lod_levels(const std::string& renderer, const VolumeSpec& spec, const VolumeSource& volume,
                        const FrameSetup& frame, const BrickGrid& grid) {
  if (frame.render.lod_max_level == 0) return nullptr;
  if (renderer != "cpu" && renderer != "vulkan")
    throw Error(
        "render.lod_max_level: levels of detail (contract §13) are implemented by the cpu and vulkan "
        "casters; use --renderer cpu or vulkan, or set render.lod_max_level to 0");
  auto out = std::make_unique<LodLevels>();
  out->pyramid = std::make_unique<VolumePyramid>(spec, volume, frame.render.lod_max_level, frame.window);
  out->levels = frame_levels(*out->pyramid, grid, frame.render.skip_empty);
  return out;
}

// With more than one stripe, the last frame's stripes go to `striped` as they are rendered and
// the returned image is empty.
FrameOutput render_in_process(const RenderOptions& o, const VolumeSpec& spec, const FrameSetup& frame,
                              const VolumeSource& volume, const std::vector<Stripe>& stripes, StripedOutputs* striped,
                              std::vector<double>& frame_seconds) {
  if (o.renderer == "reference") {
    if (stripes.size() > 1)
      throw Error("--renderer reference renders the whole image at once: " + std::to_string(frame.image.width) + "x" +
                  std::to_string(frame.image.height) + " does not fit --image-budget " +
                  std::to_string(o.output.image_budget_mib) + " MiB; use cpu or vulkan, or raise the budget");
    const auto t0 = std::chrono::steady_clock::now();
    ReferenceResult ref = render_reference(frame, volume);
    FrameOutput out;
    out.image = std::move(ref.image);
    FrameStats& st = out.stats;
    st.wall_seconds = st.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.samples = ref.samples;
    st.bricks_total = st.bricks_rendered = 1;
    st.renderer = "reference";
    st.device = "cpu (double precision)";
    st.compositor = "none";
    frame_seconds.push_back(st.wall_seconds);
    return out;
  }
  std::shared_ptr<VulkanContext> vk;
  auto vulkan = [&] {
    if (!vk) vk = VulkanContext::create(o.device);
    return vk;
  };
  std::unique_ptr<BrickRenderer> renderer = make_brick_renderer(o.renderer, o.threads, vk, o.device);
  std::unique_ptr<Compositor> compositor;
  const std::string comp = o.compositor.empty() ? (o.renderer == "vulkan" ? "vulkan" : "cpu") : o.compositor;
  if (comp == "vulkan")
    compositor = make_vulkan_compositor(vulkan());
  else
    compositor = std::make_unique<CpuCompositor>();
  BrickCache cache(std::uint64_t(4) << 30);  // later frames reuse the bricks
  const BrickGrid grid(frame.volume.dims, frame.render.brick_size);
  const std::vector<BrickValueRange> ranges =
      frame.render.skip_empty ? brick_ranges(spec, volume, grid) : std::vector<BrickValueRange>{};
  const LodLevelsPtr levels = lod_levels(o.renderer, spec, volume, frame, grid);
  FrameOutput out;
  for (int i = 0; i < o.frames; ++i) {
    if (stripes.size() == 1) {
      out = render_local_frame(frame, volume, *renderer, *compositor, &cache, ranges, std::nullopt,
                               levels ? &levels->levels : nullptr);
    } else {
      out = FrameOutput{};
      for (const Stripe& s : stripes) {
        const FrameOutput part = render_local_frame(frame, volume, *renderer, *compositor, &cache, ranges, s,
                                                    levels ? &levels->levels : nullptr);
        add_stripe_stats(out.stats, part.stats);
        if (i + 1 == o.frames) striped->add(s, part.image);
      }
    }
    frame_seconds.push_back(out.stats.wall_seconds);
  }
  return out;
}

nlohmann::json quality_json(const QualityChoice& q) {
  return {{"target_psnr", q.target_psnr},
          {"predicted_psnr", q.predicted_psnr},
          {"met", q.met},
          {"margin_db", q.margin_db},
          {"preview", {q.preview_width, q.preview_height}},
          {"candidates", q.candidates},
          {"chosen",
           {{"step", q.render.step},
            {"tau", q.render.tau},
            {"tile_format", to_string(q.render.tile_format)},
            {"preintegrated", q.render.preintegrated}}}};
}

// contract §16: an orbit or the scene's animation, one frame per scene, outputs numbered.
void run_sequence(const RenderOptions& o, Scene scene) {
  if (!o.quality.empty()) throw Error("--quality picks settings for one frame: leave it out of an animation");
  if (o.frames != 1) throw Error("--frames repeats one frame for timing: leave it out of an animation");
  const bool distributed = !o.distributed.agents.empty();
  std::shared_ptr<const VolumeSource> volume;
  if (!distributed) {
    volume = open_volume(scene.volume);
    resolve_histogram_tf(scene, *volume);  // contract §2.1, before the frames copy the scene
  }
  const OrbitAxis axis = o.axis == "x"   ? OrbitAxis::X
                         : o.axis == "y" ? OrbitAxis::Y
                         : o.axis == "z" ? OrbitAxis::Z
                                         : OrbitAxis::Up;
  const std::vector<Scene> scenes =
      o.orbit > 0 ? orbit_scenes(scene, o.orbit, axis, o.elevation) : animation_scenes(scene);
  FrameSequence seq(o.output, int(scenes.size()), o.fps);
  const VolumeInfo info = volume ? volume->info() : read_volume_info(scene.volume);
  const std::string described = volume ? volume->describe() : describe_volume(scene.volume, info);
  if (distributed) {
    render_distributed_frames(scenes, o.distributed, o.output, o.compositor.empty() ? "cpu" : o.compositor, o.device,
                              [&](int i, const ManagedFrame& f, const Scene& rendered) {
                                nlohmann::json extra = agents_json(f);
                                seq.frame_done(i, f.output, rendered, info, described, extra);
                              });
  } else {
    if (output_stripes(o.output, scene).size() > 1)
      throw Error("an animation's frames are rendered whole: raise --image-budget");
    std::shared_ptr<VulkanContext> vk;
    auto vulkan = [&] {
      if (!vk) vk = VulkanContext::create(o.device);
      return vk;
    };
    if (o.renderer == "reference")
      throw Error("--renderer reference renders single frames: use cpu or vulkan for an animation");
    const std::string& renderer_name = o.renderer;
    std::unique_ptr<BrickRenderer> renderer = make_brick_renderer(renderer_name, o.threads, vk, o.device);
    std::unique_ptr<Compositor> compositor;
    const std::string comp = o.compositor.empty() ? (renderer_name == "vulkan" ? "vulkan" : "cpu") : o.compositor;
    if (comp == "vulkan")
      compositor = make_vulkan_compositor(vulkan());
    else
      compositor = std::make_unique<CpuCompositor>();
    BrickCache cache(std::uint64_t(4) << 30);  // bricks kept from frame to frame
    const ValueRange default_w = volume->default_window();
    const BrickGrid grid(info.dims, scene.render.brick_size);
    const std::vector<BrickValueRange> ranges =
        scene.render.skip_empty ? brick_ranges(scene.volume, *volume, grid) : std::vector<BrickValueRange>{};
    // contract §13: one pyramid for the sequence, filtered with the first frame's window (it
    // matters only for float32 volumes holding infinities).
    const LodLevelsPtr levels =
        lod_levels(renderer_name, scene.volume, *volume, FrameSetup(scenes.front(), info, default_w), grid);
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      const FrameSetup frame(scenes[i], info, default_w);
      const FrameOutput out = render_local_frame(frame, *volume, *renderer, *compositor, &cache, ranges, std::nullopt,
                                                 levels ? &levels->levels : nullptr);
      seq.frame_done(int(i), out, scenes[i], info, described, nlohmann::json::object());
    }
  }
  seq.finish();
}

void run_render(const RenderOptions& o) {
  Scene scene = load_scene_or_volume(o.scene, o.overrides);
  if (o.orbit > 0 || scene.animation) return run_sequence(o, std::move(scene));
  const bool distributed = !o.distributed.agents.empty();
  // With agents in Shared mode this process reads no voxel (the manager's rule) unless
  // --quality renders its preview here.
  std::shared_ptr<const VolumeSource> volume;
  if (!distributed || !o.quality.empty()) volume = open_volume(scene.volume);
  // contract §2.1: a scene without a transfer function gets it from the histogram here when this
  // process reads the volume, else from the agents' survey (the manager resolves it).
  if (volume) resolve_histogram_tf(scene, *volume);
  nlohmann::json extra = nlohmann::json::object();
  if (!o.quality.empty()) {
    const QualityChoice q =
        choose_settings(scene, *volume, parse_quality(o.quality), o.renderer == "vulkan" ? "vulkan" : "cpu", o.device);
    scene.render = q.render;
    extra["quality"] = quality_json(q);
    std::printf("brickcast: --quality %s: step %g%s, tau %g, %s (preview PSNR %.1f dB%s)\n", o.quality.c_str(),
                q.render.step, q.render.preintegrated ? " pre-integrated" : "", q.render.tau,
                to_string(q.render.tile_format), q.predicted_psnr,
                q.met ? "" : ", the budget was not met: the most accurate setting");
  }
  if (distributed) {
    render_distributed_and_report(scene, o.distributed, o.output, o.compositor.empty() ? "cpu" : o.compositor, o.device,
                                  o.frames, std::move(extra));
    return;
  }
  std::vector<double> frame_seconds;
  const std::vector<Stripe> stripes = output_stripes(o.output, scene);
  // Opened before rendering: an EXR that cannot fit is refused before any work is done.
  std::optional<StripedOutputs> striped;
  if (stripes.size() > 1) striped.emplace(o.output, scene);
  add_stripe_entries(extra, stripes);
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  const FrameOutput out =
      render_in_process(o, scene.volume, frame, *volume, stripes, striped ? &*striped : nullptr, frame_seconds);
  if (striped) striped->finish();
  extra["frame_seconds"] = frame_seconds;
  write_outputs(o.output, out, scene, volume->info(), volume->describe(), extra);
}

}  // namespace

void register_render_command(CLI::App& app) {
  auto opts = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render one frame of a scene");
  cmd->add_option("scene", opts->scene, kSceneInputHelp)->required()->check(scene_input_check());
  add_output_options(cmd, opts->output);
  cmd->add_option("--renderer", opts->renderer, "reference | cpu | vulkan (in this process)")
      ->check(CLI::IsMember({"reference", "cpu", "vulkan"}));
  cmd->add_option("--composite", opts->compositor, "cpu | vulkan (default: vulkan with the Vulkan renderer, else cpu)")
      ->check(CLI::IsMember({"cpu", "vulkan"}));
  cmd->add_option("--device", opts->device, "Vulkan device name (substring); default: a discrete GPU, else lavapipe");
  cmd->add_option("--set", opts->overrides, "Override a scene key: path.to.key=JSON (repeatable)");
  cmd->add_option("--threads", opts->threads, "CPU renderer threads (0: all)");
  cmd->add_option("--frames", opts->frames, "Render the frame N times (bricks and agents kept): for timing")
      ->check(CLI::Range(1, 10000));
  cmd->add_option(
      "--quality", opts->quality,
      "psnr=DB: the fastest step, tau and tile format whose error meets the budget, calibrated on a preview");
  cmd->add_option("--agents", opts->distributed.agents,
                  "Render with a manager and agents it starts: local:N[:cpu|vulkan|DEVICE] or slurm:N[:...]");
  add_distributed_options(cmd, opts->distributed, false);
  cmd->add_option("--orbit", opts->orbit,
                  "Render N frames turning the eye once about the target (out.png -> out-0000.png ...; "
                  "out.mp4 or .webm through ffmpeg)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--axis", opts->axis, "The orbit's axis: up (the camera's) | x | y | z")
      ->check(CLI::IsMember({"up", "x", "y", "z"}));
  cmd->add_option("--elevation", opts->elevation, "Degrees above the plane normal to the orbit's axis")
      ->check(CLI::Range(-90.0, 90.0));
  cmd->add_option("--fps", opts->fps, "Frames a second of an encoded video (default 24)")
      ->check(CLI::Range(1.0, 240.0));
  cmd->callback([opts] { run_render(*opts); });
}

}  // namespace bc::cli
