// `brickcast manager SCENE --bind ENDPOINT`: a manager for agents started elsewhere (by hand,
// by Slurm with tools/slurm/, or with --agents).
#include <memory>
#include <optional>

#include "host/cli/commands.h"
#include "host/cli/distributed_options.h"
#include "host/cli/frame_report.h"
#include "host/scene/scene_parser.h"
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
  cmd->add_option("scene", o->scene, "Scene JSON file")->required()->check(CLI::ExistingFile);
  add_output_options(cmd, o->output);
  cmd->add_option("--composite", o->compositor, "cpu | vulkan")->check(CLI::IsMember({"cpu", "vulkan"}));
  cmd->add_option("--device", o->device, "Vulkan device for the compositor");
  cmd->add_option("--set", o->overrides, "Override a scene key: path.to.key=JSON (repeatable)");
  cmd->add_option("--agents", o->distributed.agents, "Also start agents: local:N[:DEVICE] or slurm:N[:DEVICE]");
  add_distributed_options(cmd, o->distributed, true);
  cmd->callback([o] {
    const Scene scene = load_scene(o->scene, o->overrides);
    std::vector<double> frame_seconds;
    const std::vector<Stripe> stripes = output_stripes(o->output, scene);
    std::optional<StripedOutputs> striped;
    if (stripes.size() > 1) striped.emplace(o->output, scene);
    const ManagedFrame f = run_distributed(scene, o->distributed, o->compositor, o->device, 1, frame_seconds, stripes,
                                           striped ? &*striped : nullptr);
    if (striped) striped->finish();
    nlohmann::json extra = agents_json(f);
    if (striped) extra["stripes"] = stripes.size();
    const VolumeInfo info = read_volume_info(scene.volume);
    write_outputs(o->output, f.output, scene, info, describe_volume(scene.volume, info), extra);
    print_agent_summary(f);
  });
}

}  // namespace bc::cli
