// `brickcast study SCENE [--out DIR]`: the speed/accuracy trade of a scene, as CSV, JSON and a
// Pareto plot (tools/plot_study.py).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "host/cli/commands.h"
#include "host/error.h"
#include "host/io/atomic_file.h"
#include "host/io/data_files.h"
#include "host/scene/scene_parser.h"
#include "host/scene/volume_file_scene.h"
#include "host/study/accuracy_study.h"
#include "host/volume/volume_source.h"

namespace bc::cli {

namespace {
struct StudyCommandOptions {
  std::string scene;
  std::string out = "study";
  std::vector<std::string> overrides;
  StudyOptions study;
  bool plot = true;
};

void run_study_command(StudyCommandOptions& o) {
  check_study_axes(o.study.axes);
  Scene scene = load_scene_or_volume(o.scene, o.overrides);
  const auto volume = open_volume(scene.volume);
  resolve_histogram_tf(scene, *volume);  // contract §2.1: the default transfer function
  o.study.log = [](const std::string& s) { std::fprintf(stderr, "study: %s\n", s.c_str()); };
  const std::vector<StudyPoint> points = run_study(scene, *volume, o.study);
  std::filesystem::create_directories(o.out);
  const std::string name = std::filesystem::path(o.scene).stem().string();
  const auto csv_path = std::filesystem::path(o.out) / (name + "-study.csv");
  const auto json_path = std::filesystem::path(o.out) / (name + "-study.json");
  std::ostringstream csv;
  csv << "axis,label,renderer,step,tau,tile_format,interpolation,brick_size,lod_max_level,lod_pixel_ratio,median_ms,"
         "samples,voxels_read,tile_bytes,max_abs,rmse,psnr,pareto\n";
  nlohmann::json j = nlohmann::json::array();
  for (const StudyPoint& p : points) {
    const RenderSettings& r = p.setting.render;
    csv << p.setting.axis << ",\"" << p.setting.label << "\"," << p.setting.renderer << "," << r.step << "," << r.tau
        << "," << to_string(r.tile_format) << "," << to_string(r.interpolation) << "," << r.brick_size << ","
        << r.lod_max_level << "," << r.lod_pixel_ratio << "," << p.median_ms << "," << p.samples << "," << p.voxels_read
        << "," << p.tile_bytes << "," << p.max_abs << "," << p.rmse << "," << p.psnr << "," << (p.pareto ? 1 : 0)
        << "\n";
    j.push_back({{"axis", p.setting.axis},
                 {"label", p.setting.label},
                 {"renderer", p.setting.renderer},
                 {"step", r.step},
                 {"tau", r.tau},
                 {"tile_format", to_string(r.tile_format)},
                 {"interpolation", to_string(r.interpolation)},
                 {"brick_size", r.brick_size},
                 {"lod_max_level", r.lod_max_level},
                 {"lod_pixel_ratio", r.lod_pixel_ratio},
                 {"voxels_read", p.voxels_read},
                 {"median_ms", p.median_ms},
                 {"ms", p.ms},
                 {"samples", p.samples},
                 {"tile_bytes", p.tile_bytes},
                 {"max_abs", p.max_abs},
                 {"rmse", p.rmse},
                 {"psnr", std::isfinite(p.psnr) ? nlohmann::json(p.psnr) : nlohmann::json(nullptr)},
                 {"pareto", p.pareto}});
  }
  write_file_atomically(csv_path, csv.str());
  write_file_atomically(json_path, j.dump(2) + "\n");
  std::printf("%-42s %-7s %10s %12s %10s %9s\n", "setting", "render", "median ms", "samples", "max abs", "PSNR dB");
  for (const StudyPoint& p : points)
    std::printf("%-42s %-7s %10.1f %12llu %10.2e %9.2f%s\n", p.setting.label.c_str(), p.setting.renderer.c_str(),
                p.median_ms, (unsigned long long)p.samples, p.max_abs, p.psnr, p.pareto ? "  *" : "");
  std::printf("wrote %s and %s (* = on the Pareto front)\n", csv_path.c_str(), json_path.c_str());
  if (o.plot) {
    const auto png = std::filesystem::path(o.out) / (name + "-pareto.png");
    const std::string cmd = "/usr/bin/python3 '" + data_file("plot_study.py").string() + "' '" + json_path.string() +
                            "' '" + png.string() + "' '" + name + "'";
    if (std::system(cmd.c_str()) != 0) throw Error("plot failed: " + cmd);
    std::printf("wrote %s\n", png.c_str());
  }
}
}  // namespace

void register_study_command(CLI::App& app) {
  auto o = std::make_shared<StudyCommandOptions>();
  CLI::App* cmd = app.add_subcommand("study", "Measure the speed/accuracy trade of a scene's settings");
  cmd->add_option("scene", o->scene, kSceneInputHelp)->required()->check(scene_input_check());
  cmd->add_option("--out", o->out, "Folder for the CSV, JSON and plot");
  cmd->add_option("--set", o->overrides, "Override a scene key: path.to.key=JSON (repeatable)");
  cmd->add_option("--runs", o->study.runs, "Timed frames per setting (median)")->check(CLI::Range(1, 100));
  cmd->add_option("--renderers", o->study.renderers, "cpu, vulkan");
  cmd->add_option("--device", o->study.device, "Vulkan device name");
  std::string axes;
  for (const auto& a : kStudyAxes) axes += (axes.empty() ? "" : ", ") + a;
  cmd->add_option("--axes", o->study.axes, "Only these axes (space- or comma-separated): " + axes)->delimiter(',');
  cmd->add_flag("!--no-plot", o->plot, "Skip the PNG plot");
  cmd->callback([o] { run_study_command(*o); });
}

}  // namespace bc::cli
