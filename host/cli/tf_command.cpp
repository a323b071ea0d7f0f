// `brickcast tf export SCENE -o map.json`: the scene's transfer function as a ParaView colour-map
// JSON file (host/scene/tf_sources.h), its points in data values over the scene's window, so
// ParaView shows the same map on the same data; `tf presets` lists the built-in maps.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "host/cli/commands.h"
#include "host/error.h"
#include "host/io/atomic_file.h"
#include "host/scene/tf_sources.h"
#include "host/scene/volume_file_scene.h"
#include "host/volume/brick_ranges.h"
#include "host/volume/volume_source.h"

namespace bc::cli {

namespace {

struct TfExportOptions {
  std::string scene;
  std::string output;
  std::string name;
  std::vector<std::string> overrides;
};

void run_tf_export(const TfExportOptions& o) {
  Scene scene = load_scene_or_volume(o.scene, o.overrides);
  ValueRange window;
  if (scene.window && !scene.histogram_tf) {
    window = {(*scene.window)[0], (*scene.window)[1]};
  } else {
    // contract §1.1: the volume's own range (a scan, or its cached brick ranges' reuse); a scene
    // without a transfer function exports its default (§2.1), from the survey.
    const auto volume = open_volume(scene.volume);
    resolve_histogram_tf(scene, *volume);
    window = scene.window ? ValueRange{(*scene.window)[0], (*scene.window)[1]}
                          : default_window(scene.volume, *volume, nullptr);
  }
  if (!(window.hi > window.lo))
    throw Error(o.scene + ": window [" + std::to_string(window.lo) + ", " + std::to_string(window.hi) +
                "] has no width, so the points have no place in data values: give the scene a window");
  std::vector<TfPoint> data = scene.transfer_function.points();
  for (TfPoint& p : data) p.s = window.lo + p.s * (window.hi - window.lo);
  const std::string name = o.name.empty() ? std::filesystem::path(o.scene).stem().string() : o.name;
  write_file_atomically(o.output, paraview_map_json(data, name));
  std::printf("brickcast: wrote %s (map \"%s\", %zu points over [%g, %g])\n", o.output.c_str(), name.c_str(),
              data.size(), window.lo, window.hi);
}

}  // namespace

void register_tf_command(CLI::App& app) {
  CLI::App* tf = app.add_subcommand("tf", "Transfer functions: export a scene's as ParaView JSON, list the presets");
  tf->require_subcommand(1);

  auto o = std::make_shared<TfExportOptions>();
  CLI::App* ex = tf->add_subcommand("export", "Write the scene's transfer function as a ParaView colour-map JSON file");
  ex->add_option("scene", o->scene, "Scene JSON or volume file")->required();
  ex->add_option("-o,--output", o->output, "ParaView colour-map JSON to write")->required();
  ex->add_option("--name", o->name, "The map's Name (default: the scene file's stem)");
  ex->add_option("--set", o->overrides, "Override a scene key: path.to.key=JSON");
  ex->callback([o] { run_tf_export(*o); });

  CLI::App* list = tf->add_subcommand("presets", "List the built-in transfer-function presets");
  list->callback([] {
    for (const TfPreset& p : tf_presets()) std::printf("%-13s %s\n", p.name, p.about);
  });
}

}  // namespace bc::cli
