#include "host/cli/distributed_options.h"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "host/error.h"
#include "host/frame/brick_runs.h"
#include "host/manager/zap_authenticator.h"
#include "host/protocol/curve_keys.h"
#include "host/volume/volume_source.h"

namespace bc::cli {

void add_distributed_options(CLI::App* cmd, DistributedOptions& o, bool bind_required, const char* bind_flag) {
  auto* bind = cmd->add_option(bind_flag, o.bind, "ZeroMQ endpoint(s) the manager binds (ROUTER), e.g. tcp://*:5555");
  if (bind_required) bind->required();
  cmd->add_option("--policy", o.policy, "Scheduling policy (brickcast simulate --help lists them)");
  cmd->add_option("--data", o.data, "shared: agents read bricks from the volume path; inline: the manager ships voxels")
      ->check(CLI::IsMember({"shared", "inline"}));
  cmd->add_option("--key", o.key_file, "The manager's CURVE key pair (brickcast keygen): encrypt and authenticate");
  cmd->add_option("--allow", o.allow_file, "Allow-list of agents' public keys, one per line (with --key)");
  cmd->add_flag("--insecure", o.insecure, "Allow binding a non-loopback address without CURVE");
  cmd->add_option("--trace", o.trace, "Write the scheduling trace (JSON lines, the simulator's format)");
  cmd->add_option("--inflight", o.inflight, "Jobs in flight per agent the manager starts")->check(CLI::Range(1, 16));
  cmd->add_flag("--no-affinity", o.no_affinity,
                "Place every frame's bricks afresh, not preferring the agent that read a brick before (for A/B runs)");
  cmd->add_option("--run-length", o.run_length,
                  "Agents render runs of this many bricks along the view's main axis and send one tile a run "
                  "(contract §5.2; 1: a tile a brick)")
      ->check(CLI::Range(1, kMaxRunLength));
  cmd->add_option("--max-attempts", o.max_attempts, "Failed attempts of one brick before the frame fails")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--wait-agents", o.no_agents_timeout_s,
                  "Seconds to wait with no agent before giving up (0: forever)");
  cmd->add_option("--min-agents", o.min_agents,
                  "Send no job before this many agents are ready (default: those --agents starts, else 1)");
}

ManagerOptions manager_options(const DistributedOptions& o, const std::string& compositor, const std::string& device) {
  ManagerOptions m;
  if (!o.bind.empty()) m.bind = o.bind;
  m.policy = o.policy;
  m.data = o.data == "inline" ? BrickDataMode::Inline : BrickDataMode::Shared;
  m.compositor = compositor;
  m.device = device;
  m.max_attempts = o.max_attempts;
  m.affinity = !o.no_affinity;
  m.run_length = o.run_length;
  m.no_agents_timeout_s = o.no_agents_timeout_s;
  m.trace_path = o.trace;
  m.insecure = o.insecure;
  m.progress = ::isatty(STDERR_FILENO) != 0;
  m.log_progress = true;
  if (!o.key_file.empty()) {
    m.curve = read_key_pair(o.key_file);
    if (o.allow_file.empty()) throw Error("--key needs --allow FILE: the agents' public keys the manager accepts");
    m.allowed_keys = read_allowed_keys(o.allow_file);
  } else if (!o.allow_file.empty()) {
    throw Error("--allow needs --key: CURVE is off without the manager's key pair");
  }
  return m;
}

std::unique_ptr<PrivateDir> bind_local_agents_over_ipc(const DistributedOptions& o, ManagerOptions& m) {
  if (!o.bind.empty() || o.agents.empty() || parse_agent_pool(o.agents).kind != AgentPool::Kind::Local) return nullptr;
  auto dir = std::make_unique<PrivateDir>();
  m.bind = {"ipc://" + (dir->path() / "manager.ipc").string()};
  return dir;
}

int min_agents(const DistributedOptions& o) {
  return o.min_agents > 0 ? o.min_agents : (o.agents.empty() ? 1 : parse_agent_pool(o.agents).count);
}

std::unique_ptr<AgentLauncher> start_agents(const Scene& scene, const DistributedOptions& o, const Manager& manager) {
  if (o.agents.empty()) return nullptr;
  const AgentPool pool = parse_agent_pool(o.agents);
  std::vector<std::string> args{"--inflight", std::to_string(o.inflight)};
  // Local agents share this machine's cores rather than each taking all of them.
  if (pool.kind == AgentPool::Kind::Local) {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    args.insert(args.end(), {"--threads", std::to_string(std::max(1, cores / pool.count))});
  }
  // The agents it starts may read the scene's volume file, and nothing else.
  if (scene.volume.kind != VolumeSpec::Kind::Procedural)
    args.insert(args.end(), {"--data-root", std::filesystem::absolute(scene.volume.path).parent_path().string()});
  if (!o.key_file.empty())
    throw Error("--agents with --key: start secured agents yourself (brickcast agent --key ... --server-key ...)");
  auto agents = launch_agents(pool, manager.endpoints().front(), args);
  spdlog::info("manager: started {}", agents->describe());
  return agents;
}

namespace {

// Runs `frames` frames (the same scene; agents keep their bricks) with a manager and, when
// o.agents is set, the agents it starts; returns the last, and each frame's wall seconds.
// The manager reads no voxel in Shared mode (manager.h). With more than one stripe, each frame
// is rendered stripe by stripe, the last frame's stripes go to `striped` and the returned image
// is empty; the figures add up over the stripes.
ManagedFrame run_distributed(const Scene& scene, const DistributedOptions& o, const std::string& compositor,
                             const std::string& device, int frames, std::vector<double>& frame_seconds,
                             std::vector<std::uint64_t>& frame_read_bytes, const std::vector<Stripe>& stripes,
                             StripedOutputs* striped, Scene& rendered) {
  ManagerOptions mo = manager_options(o, compositor, device);
  mo.min_agents = min_agents(o);
  const auto ipc_dir = bind_local_agents_over_ipc(o, mo);
  Manager manager(scene, mo);
  for (const auto& ep : manager.endpoints()) spdlog::info("manager: listening on {}", ep);
  const std::unique_ptr<AgentLauncher> agents = start_agents(scene, o, manager);
  ManagedFrame f;
  for (int i = 0; i < frames; ++i) {
    if (stripes.size() <= 1) {
      f = manager.render_frame();
    } else {
      f = ManagedFrame{};
      for (const Stripe& s : stripes) {
        ManagedFrame part = manager.render_frame(s);
        add_stripe_stats(f.output.stats, part.output.stats);
        f.backups += part.backups;
        f.rescues += part.rescues;
        f.malformed += part.malformed;
        f.late_results += part.late_results;
        f.agents_lost += part.agents_lost;
        f.peak_held_bytes = std::max(f.peak_held_bytes, part.peak_held_bytes);
        f.drops += part.drops;
        f.wasted_agent_seconds += part.wasted_agent_seconds;
        f.shipped_bytes += part.shipped_bytes;
        f.bricks_at_home += part.bricks_at_home;
        f.run_length = part.run_length;
        f.run_axis = part.run_axis;
        f.jobs_sent += part.jobs_sent;
        f.tiles_received += part.tiles_received;
        f.tiles_composited += part.tiles_composited;
        for (const AgentReport& a : part.agents) {
          auto same =
              std::find_if(f.agents.begin(), f.agents.end(), [&](const AgentReport& b) { return b.name == a.name; });
          if (same == f.agents.end()) {
            f.agents.push_back(a);
            continue;
          }
          same->jobs += a.jobs;
          same->copies += a.copies;
          same->busy_seconds += a.busy_seconds;
          same->samples += a.samples;
          same->setup_seconds += a.setup_seconds;
          same->load_seconds += a.load_seconds;
          same->read_bytes += a.read_bytes;
          same->bricks_read += a.bricks_read;
        }
        if (i + 1 == frames) striped->add(s, part.output.image);
      }
    }
    frame_seconds.push_back(f.output.stats.wall_seconds);
    frame_read_bytes.push_back(agent_read_bytes(f));
  }
  rendered = manager.scene();  // the default transfer function resolved (contract §2.1)
  manager.dismiss_agents();
  return f;
}

void print_agent_summary(const ManagedFrame& f);

}  // namespace

std::uint64_t agent_read_bytes(const ManagedFrame& f) {
  std::uint64_t bytes = 0;
  for (const AgentReport& a : f.agents) bytes += a.read_bytes;
  return bytes;
}

// Per-agent figures for the stats JSON, and printed as a summary.
nlohmann::json agents_json(const ManagedFrame& f) {
  nlohmann::json agents = nlohmann::json::array();
  const double wall = std::max(1e-9, f.output.stats.wall_seconds);
  for (const AgentReport& a : f.agents)
    agents.push_back({{"name", a.name},
                      {"kind", a.kind},
                      {"jobs", a.jobs},
                      {"copies", a.copies},
                      {"busy_seconds", a.busy_seconds},
                      {"busy_share", a.busy_seconds / wall},
                      {"samples", a.samples},
                      {"setup_seconds", a.setup_seconds},
                      {"load_seconds", a.load_seconds},
                      {"read_bytes", a.read_bytes},
                      {"bricks_read", a.bricks_read}});
  return {{"agents", agents},
          {"backups", f.backups},
          {"rescues", f.rescues},
          {"malformed_messages", f.malformed},
          {"late_results", f.late_results},
          {"agents_lost", f.agents_lost},
          {"peak_held_bytes", f.peak_held_bytes},
          {"drops", f.drops},
          {"wasted_agent_seconds", f.wasted_agent_seconds},
          {"agent_read_bytes", agent_read_bytes(f)},
          {"inline_bytes_shipped", f.shipped_bytes},
          {"bricks_at_home", f.bricks_at_home},
          {"run_length", f.run_length},
          {"run_axis", f.run_axis},
          {"jobs_sent", f.jobs_sent},
          {"tiles_received", f.tiles_received},
          {"tiles_composited", f.tiles_composited}};
}

namespace {

void print_agent_summary(const ManagedFrame& f) {
  const double wall = std::max(1e-9, f.output.stats.wall_seconds);
  for (const AgentReport& a : f.agents)
    std::printf("  %-40s %4d jobs (%d sent)  busy %5.1f %%  set-up %.1f ms  read %.1f MB\n", a.name.c_str(), a.jobs,
                a.copies, 100 * a.busy_seconds / wall, 1e3 * a.setup_seconds, a.read_bytes / 1e6);
  std::printf("  backups %d, rescues %d, late results %d, malformed messages %d, agents lost %d\n", f.backups,
              f.rescues, f.late_results, f.malformed, f.agents_lost);
  std::printf("  runs of %d bricks: %d jobs sent, %d tiles received, %d composited\n", f.run_length, f.jobs_sent,
              f.tiles_received, f.tiles_composited);
}

}  // namespace

void add_stripe_entries(nlohmann::json& extra, const std::vector<Stripe>& stripes) {
  if (stripes.size() <= 1) return;
  extra["stripes"] = stripes.size();
  extra["stripe_rows"] = stripes.front().rows;
}

void render_distributed_frames(const std::vector<Scene>& scenes, const DistributedOptions& o,
                               const OutputOptions& output, const std::string& compositor, const std::string& device,
                               const std::function<void(int, const ManagedFrame&, const Scene&)>& done) {
  if (scenes.empty()) return;
  if (output_stripes(output, scenes.front()).size() > 1)
    throw Error("an animation's frames are rendered whole: " + std::to_string(scenes.front().image.width) + "x" +
                std::to_string(scenes.front().image.height) + " does not fit --image-budget " +
                std::to_string(output.image_budget_mib) + " MiB; raise it");
  ManagerOptions mo = manager_options(o, compositor, device);
  mo.min_agents = min_agents(o);
  // The progress over the whole animation is the sequence's; a frame's own would bury it.
  mo.progress = mo.log_progress = false;
  const auto ipc_dir = bind_local_agents_over_ipc(o, mo);
  Manager manager(scenes.front(), mo);
  for (const auto& ep : manager.endpoints()) spdlog::info("manager: listening on {}", ep);
  const std::unique_ptr<AgentLauncher> agents = start_agents(scenes.front(), o, manager);
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    if (i > 0) manager.set_scene(scenes[i]);  // the agents keep their bricks, the survey is kept
    const ManagedFrame f = manager.render_frame();
    done(int(i), f, manager.scene());
  }
  manager.dismiss_agents();
}

void render_distributed_and_report(const Scene& scene, const DistributedOptions& o, const OutputOptions& output,
                                   const std::string& compositor, const std::string& device, int frames,
                                   nlohmann::json extra) {
  const std::vector<Stripe> stripes = output_stripes(output, scene);
  std::optional<StripedOutputs> striped;
  if (stripes.size() > 1) striped.emplace(output, scene);
  add_stripe_entries(extra, stripes);
  std::vector<double> frame_seconds;
  std::vector<std::uint64_t> frame_read_bytes;
  Scene rendered = scene;
  const ManagedFrame f = run_distributed(scene, o, compositor, device, frames, frame_seconds, frame_read_bytes, stripes,
                                         striped ? &*striped : nullptr, rendered);
  if (striped) striped->finish();
  extra.update(agents_json(f));
  extra["frame_seconds"] = frame_seconds;
  extra["frame_agent_read_bytes"] = frame_read_bytes;
  const VolumeInfo info = read_volume_info(scene.volume);
  write_outputs(output, f.output, rendered, info, describe_volume(scene.volume, info), extra);
  print_agent_summary(f);
}

}  // namespace bc::cli
