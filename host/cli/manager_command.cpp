// `brickcast manager SCENE --bind ENDPOINT`: a manager for agents started elsewhere (by hand,
// by Slurm with tools/slurm/, or with --agents).
#include <memory>
#include <optional>

#include "host/cli/commands.h"
#include "host/cli/distributed_options.h"
#include "host/cli/frame_report.h"
#include "host/scene/scene_parser.h"
#include "host/scene/volume_file_scene.h"
#include "host/volume/volume_source.h"

namespace bc::cli {

namespace {
struct ManagerCommandOptions {
  std::string scene;
  OutputOptions output;
  std::string compositor = "cpu";
  std::string device;
  std::vector<std::string> overrides;
  DistributedOptions distributed;
};
}  // namespace

void register_manager_command(CLI::App& app) {
  auto o = std::make_shared<ManagerCommandOptions>();
  CLI::App* cmd = app.add_subcommand("manager", "Render one frame with the agents that connect (ZeroMQ ROUTER)");
  cmd->add_option("scene", o->scene, kSceneInputHelp)->required()->check(scene_input_check());
  add_output_options(cmd, o->output);
  cmd->add_option("--composite", o->compositor, "cpu | vulkan")->check(CLI::IsMember({"cpu", "vulkan"}));
  cmd->add_option("--device", o->device, "Vulkan device for the compositor");
  cmd->add_option("--set", o->overrides, "Override a scene key: path.to.key=JSON (repeatable)");
  cmd->add_option("--agents", o->distributed.agents, "Also start agents: local:N[:DEVICE] or slurm:N[:DEVICE]");
  add_distributed_options(cmd, o->distributed, true);
  cmd->callback([o] {
    const Scene scene = load_scene_or_volume(o->scene, o->overrides);
    render_distributed_and_report(scene, o->distributed, o->output, o->compositor, o->device, 1,
                                  nlohmann::json::object());
  });
}

}  // namespace bc::cli
