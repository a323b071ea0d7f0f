#include "host/cli/frame_report.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "host/error.h"
#include "host/image_io/image_writers.h"

namespace bc::cli {

void add_output_options(CLI::App* cmd, OutputOptions& o) {
  cmd->add_option("-o,--output", o.png, "PNG output (final image over the background); '' for none");
  cmd->add_option("--exr", o.exr, "EXR output: premultiplied RGBA32F before the background");
  cmd->add_option("--stats", o.stats, "Write frame statistics as JSON");
  cmd->add_flag("--srgb", o.srgb, "Encode the PNG as sRGB instead of linear");
}

void write_outputs(const OutputOptions& o, const FrameOutput& frame, const Scene& scene, const std::string& volume,
                   const nlohmann::json& extra) {
  const FrameStats& st = frame.stats;
  if (!o.png.empty()) write_png(o.png, frame.image, scene.image.background, o.srgb);
  if (!o.exr.empty()) write_exr(o.exr, frame.image);
  if (!o.stats.empty()) {
    nlohmann::json j = {{"wall_seconds", st.wall_seconds},
                        {"render_seconds", st.render_seconds},
                        {"composite_seconds", st.composite_seconds},
                        {"load_seconds", st.load_seconds},
                        {"samples", st.samples},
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
    j.update(extra);
    const std::string tmp = o.stats + ".partial";
    {
      std::ofstream out(tmp);
      out << j.dump(2) << "\n";
      if (!out) throw Error(o.stats + ": cannot write stats");
    }
    std::filesystem::rename(tmp, o.stats);
  }
  std::printf("brickcast: %s, %dx%d, %s on %s, compositor %s\n", volume.c_str(), scene.image.width, scene.image.height,
              st.renderer.c_str(), st.device.c_str(), st.compositor.c_str());
  std::printf("  %.3f s wall (%.3f s rendering), %.2f M samples, bricks %lld rendered / %lld total "
              "(skipped: %lld empty, %lld opaque, %lld off-screen)\n",
              st.wall_seconds, st.render_seconds, double(st.samples) * 1e-6, (long long)st.bricks_rendered,
              (long long)st.bricks_total, (long long)st.bricks_skipped_empty, (long long)st.bricks_skipped_opaque,
              (long long)st.bricks_offscreen);
  if (!o.png.empty()) std::printf("  wrote %s\n", o.png.c_str());
  if (!o.exr.empty()) std::printf("  wrote %s\n", o.exr.c_str());
  if (!o.stats.empty()) std::printf("  wrote %s\n", o.stats.c_str());
}

}  // namespace bc::cli
