#include "host/cli/frame_report.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "host/error.h"
#include "host/image_io/image_writers.h"
#include "host/io/atomic_file.h"
#include "host/render/domain_samples.h"
#include "host/scene/camera_framing.h"

namespace bc::cli {

void add_output_options(CLI::App* cmd, OutputOptions& o) {
  cmd->add_option("-o,--output", o.png, "PNG output (final image over the background); '' for none");
  cmd->add_option("--exr", o.exr, "EXR output: premultiplied RGBA32F before the background");
  cmd->add_option("--stats", o.stats, "Write frame statistics as JSON");
  cmd->add_flag("--srgb", o.srgb, "Encode the PNG as sRGB instead of linear");
  cmd->add_option(
         "--image-budget", o.image_budget_mib,
         "MiB for the image being rendered: larger images go in horizontal stripes, the PNG written row by row")
      ->check(CLI::Range(1, 1 << 20));
}

std::vector<Stripe> output_stripes(const OutputOptions& o, const Scene& scene) {
  return plan_stripes(scene.image.width, scene.image.height, o.image_budget_bytes());
}

StripedOutputs::StripedOutputs(const OutputOptions& o, const Scene& scene) : o_(o) {
  const std::uint64_t pixels = std::uint64_t(scene.image.width) * std::uint64_t(scene.image.height);
  if (!o.exr.empty()) {
    // The assembled image and tinyexr's planar copy of it.
    const std::uint64_t need = pixels * 32;
    if (need > o.image_budget_bytes())
      throw Error("--exr " + o.exr + ": tinyexr writes only whole images; " + std::to_string(scene.image.width) + "x" +
                  std::to_string(scene.image.height) + " needs " + std::to_string((need + (1u << 20) - 1) >> 20) +
                  " MiB (the image and its planar copy), over --image-budget " + std::to_string(o.image_budget_mib) +
                  ": raise --image-budget or leave out --exr");
    exr_.emplace(scene.image.width, scene.image.height);
  }
  if (!o.png.empty())
    png_ =
        std::make_unique<PngStreamWriter>(o.png, scene.image.width, scene.image.height, scene.image.background, o.srgb);
}

void StripedOutputs::add(const Stripe& stripe, const Image& rows) {
  if (png_) png_->write_rows(rows);
  if (exr_)
    std::copy(rows.rgba.begin(), rows.rgba.end(), exr_->rgba.begin() + std::ptrdiff_t(stripe.y0) * exr_->width * 4);
}

void StripedOutputs::finish() {
  if (png_) png_->finish();
  if (exr_) write_exr(o_.exr, *exr_);
}

void add_stripe_stats(FrameStats& total, const FrameStats& s) {
  total.wall_seconds += s.wall_seconds;
  total.render_seconds += s.render_seconds;
  total.composite_seconds += s.composite_seconds;
  total.load_seconds += s.load_seconds;
  total.samples += s.samples;
  total.voxels_read += s.voxels_read;
  if (total.bricks_at_level.size() < s.bricks_at_level.size()) total.bricks_at_level.resize(s.bricks_at_level.size());
  for (std::size_t l = 0; l < s.bricks_at_level.size(); ++l) total.bricks_at_level[l] += s.bricks_at_level[l];
  total.tile_bytes += s.tile_bytes;
  total.bricks_total = s.bricks_total;
  total.bricks_rendered += s.bricks_rendered;
  total.bricks_offscreen += s.bricks_offscreen;
  total.bricks_skipped_empty += s.bricks_skipped_empty;
  total.bricks_skipped_opaque += s.bricks_skipped_opaque;
  total.renderer = s.renderer;
  total.device = s.device;
  total.compositor = s.compositor;
}

void write_outputs(const OutputOptions& o, const FrameOutput& frame, const Scene& scene, const VolumeInfo& info,
                   const std::string& volume, const nlohmann::json& extra) {
  const FrameStats& st = frame.stats;
  const bool whole = frame.image.width > 0;
  // The window does not change which samples lie in the volume, so any window serves here.
  const std::int64_t in_volume = samples_in_domain(FrameSetup(scene, info, ValueRange{0, 1}));
  const std::int64_t saved = std::max<std::int64_t>(0, in_volume - std::int64_t(st.samples));
  if (whole && !o.png.empty()) write_png(o.png, frame.image, scene.image.background, o.srgb);
  if (whole && !o.exr.empty()) write_exr(o.exr, frame.image);
  if (!o.stats.empty()) {
    nlohmann::json j = {{"wall_seconds", st.wall_seconds},
                        {"render_seconds", st.render_seconds},
                        {"composite_seconds", st.composite_seconds},
                        {"load_seconds", st.load_seconds},
                        {"samples", st.samples},
                        {"samples_in_volume", in_volume},
                        {"samples_saved", saved},
                        {"bricks_total", st.bricks_total},
                        {"bricks_rendered", st.bricks_rendered},
                        {"bricks_offscreen", st.bricks_offscreen},
                        {"bricks_skipped_empty", st.bricks_skipped_empty},
                        {"bricks_skipped_opaque", st.bricks_skipped_opaque},
                        {"renderer", st.renderer},
                        {"device", st.device},
                        {"compositor", st.compositor},
                        {"volume", volume},
                        {"width", scene.image.width},
                        {"height", scene.image.height},
                        {"brick_size", scene.render.brick_size},
                        {"step", scene.render.step},
                        {"tau", scene.render.tau},
                        {"interpolation", to_string(scene.render.interpolation)},
                        {"tile_format", to_string(scene.render.tile_format)}};
    // Grid points of the bricks rendered in process (a manager's agents read their own bricks and
    // report bytes read), and with contract §13 on, how many bricks each level rendered (given
    // to agents at each level, distributed).
    if (st.bricks_at_level.size() > 0 && st.renderer != "distributed") j["voxels_read"] = st.voxels_read;
    if (scene.render.lod_max_level > 0) {
      j["lod_max_level"] = scene.render.lod_max_level;
      j["lod_pixel_ratio"] = scene.render.lod_pixel_ratio;
      j["bricks_at_level"] = st.bricks_at_level;
    }
    // The camera as rendered, framed or not (contract §14): pin a view by pasting it into a scene.
    j["camera"] = camera_json(scene.camera);
    // The points as rendered (contract §2.1's default resolved): pin them by pasting them too.
    nlohmann::json points = nlohmann::json::array();
    for (const TfPoint& p : scene.transfer_function.points()) points.push_back({p.s, p.r, p.g, p.b, p.a});
    j["transfer_function"] = {{"points", points}};
    if (scene.framing) {
      const Framing& f = *scene.framing;
      j["framing"] = {{"view", f.view},
                      {"azimuth", f.azimuth},
                      {"elevation", f.elevation},
                      {"roll", f.roll},
                      {"zoom", f.zoom},
                      {"margin", f.margin},
                      {"fit", f.fit == Framing::Fit::Box ? "box" : "sphere"}};
    }
    j.update(extra);
    write_file_atomically(o.stats, j.dump(2) + "\n");
  }
  std::printf("brickcast: %s, %dx%d, %s on %s, compositor %s\n", volume.c_str(), scene.image.width, scene.image.height,
              st.renderer.c_str(), st.device.c_str(), st.compositor.c_str());
  std::printf(
      "  %.3f s wall (%.3f s rendering), %.2f M samples (%.2f M saved of %.2f M in the volume), bricks %lld rendered / "
      "%lld total "
      "(skipped: %lld empty, %lld opaque, %lld off-screen)\n",
      st.wall_seconds, st.render_seconds, double(st.samples) * 1e-6, double(saved) * 1e-6, double(in_volume) * 1e-6,
      (long long)st.bricks_rendered, (long long)st.bricks_total, (long long)st.bricks_skipped_empty,
      (long long)st.bricks_skipped_opaque, (long long)st.bricks_offscreen);
  if (!o.png.empty()) std::printf("  wrote %s\n", o.png.c_str());
  if (!o.exr.empty()) std::printf("  wrote %s\n", o.exr.c_str());
  if (!o.stats.empty()) std::printf("  wrote %s\n", o.stats.c_str());
}

}  // namespace bc::cli
