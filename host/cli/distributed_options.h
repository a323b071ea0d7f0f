#pragma once
// Options shared by `brickcast render --agents ...` and `brickcast manager`: how the manager
// binds, schedules, secures itself and which agents it starts.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "host/cli/frame_report.h"
#include "host/io/private_dir.h"
#include "host/manager/agent_launcher.h"
#include "host/manager/manager.h"

namespace bc::cli {

struct DistributedOptions {
  std::vector<std::string> bind;
  std::string policy = "combined";
  std::string data = "shared";
  std::string key_file;    // the manager's key pair (brickcast keygen): CURVE on
  std::string allow_file;  // agents' public keys
  bool insecure = false;
  std::string trace;
  int inflight = 2;  // for agents the manager starts
  int max_attempts = 3;
  bool no_affinity = false;  // --no-affinity: bricks do not stay with the agent that holds them
  int run_length = 1;        // --run-length: bricks an agent composites into one tile (contract §5.2)
  double no_agents_timeout_s = 60;
  int min_agents = 0;  // 0: the number of agents the manager starts, else 1
  std::string agents;  // local:N[:DEVICE] | slurm:N[:DEVICE]
};

// `bind_flag`: the option naming the manager's endpoints (`serve` calls it --agent-bind: its
// --bind is the web page's address).
void add_distributed_options(CLI::App* cmd, DistributedOptions& o, bool bind_required,
                             const char* bind_flag = "--bind");

// Agents the manager starts on this machine talk over a Unix socket in a PrivateDir unless --bind
// names an endpoint: faster than loopback TCP (README "Benchmarks"), and no other user of the
// machine can connect. Returns the folder to keep while the manager lives (null: not used).
std::unique_ptr<PrivateDir> bind_local_agents_over_ipc(const DistributedOptions& o, ManagerOptions& m);

// Starts the agents o.agents asks for (nothing when it is empty), connected to the manager.
std::unique_ptr<AgentLauncher> start_agents(const Scene& scene, const DistributedOptions& o, const Manager& manager);
// o.min_agents, or the agents o.agents starts, else 1.
int min_agents(const DistributedOptions& o);
ManagerOptions manager_options(const DistributedOptions& o, const std::string& compositor, const std::string& device);

// The distributed run and its report, one copy for `render --agents` and `manager`: stripes
// opened before any work (an EXR that cannot fit is refused first), `frames` frames, the outputs
// and the stats (`extra`, then stripes, stripe_rows, frame_seconds, frame_agent_read_bytes and agents_json), and the
// agents' summary printed.
// contract §16: each scene a frame, by one manager and one pool of agents (bricks kept warm);
// `done(i, frame, scene)` is called as frame i completes, with the scene the manager rendered
// (its default transfer function resolved, §2.1). Every frame must fit --image-budget whole.
void render_distributed_frames(const std::vector<Scene>& scenes, const DistributedOptions& o,
                               const OutputOptions& output, const std::string& compositor, const std::string& device,
                               const std::function<void(int, const ManagedFrame&, const Scene&)>& done);
nlohmann::json agents_json(const ManagedFrame& f);
// Voxel bytes every agent read from the volume for the frame (bricks they did not hold).
std::uint64_t agent_read_bytes(const ManagedFrame& f);

void render_distributed_and_report(const Scene& scene, const DistributedOptions& o, const OutputOptions& output,
                                   const std::string& compositor, const std::string& device, int frames,
                                   nlohmann::json extra);

// The stats entries of a striped output (nothing for one stripe).
void add_stripe_entries(nlohmann::json& extra, const std::vector<Stripe>& stripes);

}  // namespace bc::cli
