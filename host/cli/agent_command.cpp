// `brickcast agent --connect ENDPOINT`: renders bricks for a manager (ZeroMQ DEALER).
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "agent/agent_process.h"
#include "host/cli/commands.h"
#include "host/error.h"
#include "host/protocol/curve_keys.h"

namespace bc::cli {

namespace {
struct AgentCommandOptions {
  AgentOptions agent;
  std::string key_file, server_key_file;
  double give_up = 300;
  std::vector<std::string> data_roots;
  std::uint64_t brick_cache_mib = bc::kDefaultBrickCacheBytes >> 20;
};
}  // namespace

void register_agent_command(CLI::App& app) {
  auto o = std::make_shared<AgentCommandOptions>();
  CLI::App* cmd = app.add_subcommand("agent", "Render bricks for a manager");
  cmd->add_option("--connect", o->agent.endpoint, "The manager's endpoint, e.g. tcp://host:5555")->required();
  cmd->add_option("--device", o->agent.device, "cpu, vulkan (default Vulkan device) or a Vulkan device name");
  cmd->add_option("--inflight", o->agent.inflight, "Jobs the manager may queue on this agent")
      ->check(CLI::Range(1, 16));
  cmd->add_option("--threads", o->agent.threads, "CPU renderer threads (0: all)");
  cmd->add_option("--key", o->key_file, "This agent's CURVE key pair (brickcast keygen)");
  cmd->add_option("--server-key", o->server_key_file, "The manager's public key file (with --key)");
  cmd->add_option("--give-up", o->give_up, "Exit after the manager has been unreachable this many seconds (0: never)")
      ->capture_default_str();
  cmd->add_option("--data-root", o->data_roots,
                  "A folder whose volume files managers may ask for (repeatable; default: the current folder's tree "
                  "for a loopback manager, none for a remote one)");
  cmd->add_option("--heartbeat", o->agent.heartbeat_s, "Heartbeat interval in seconds");
  cmd->add_flag("--crop-tiles", o->agent.crop_tiles,
                "Send each tile cropped to its non-zero pixels (contract §5): fewer bytes for sparse footprints");
  cmd->add_option("--brick-cache", o->brick_cache_mib,
                  "MiB of bricks kept between jobs and frames (least recently used out; Shared mode)");
  cmd->callback([o] {
    if (!o->key_file.empty()) {
      if (o->server_key_file.empty()) throw Error("--key needs --server-key: the manager's public key");
      o->agent.curve = read_key_pair(o->key_file);
      o->agent.server_public_key = read_public_key(o->server_key_file);
    }
    o->agent.give_up_s = o->give_up > 0 ? std::optional<double>(o->give_up) : std::nullopt;
    for (const auto& r : o->data_roots) {
      if (!std::filesystem::is_directory(r)) throw Error("--data-root " + r + ": not a folder");
      o->agent.data_roots.emplace_back(r);
    }
    o->agent.cache_bytes = o->brick_cache_mib << 20;
    const int status = run_agent(o->agent);
    if (status != 0) std::exit(status);
  });
}

}  // namespace bc::cli
