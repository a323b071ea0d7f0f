// `brickcast serve SCENE|VOLUME_FILE`: the viewer (docs/viewer.md). A manager over a warm pool of
// agents, a session that renders coarse then exact frames of whatever the pages ask for, and the
// page itself over HTTP and WebSocket. Runs until SIGINT or SIGTERM.
#include <signal.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "host/cli/commands.h"
#include "host/cli/distributed_options.h"
#include "host/error.h"
#include "host/io/loopback.h"
#include "host/protocol/scene_message.h"
#include "host/scene/volume_file_scene.h"
#include "host/serve/http_server.h"
#include "host/serve/manager_frames.h"
#include "host/serve/view_session.h"
#include "host/volume/brick_ranges.h"
#include "host/volume/value_range.h"
#include "host/volume/volume_source.h"

namespace bc::cli {

namespace {

struct ServeOptions {
  std::string input;
  std::string bind = "127.0.0.1:8080";
  std::string renderer = "cpu";  // the --quality preview's
  std::string compositor = "cpu";
  std::string device;
  std::vector<std::string> overrides;
  double coarse_ms = 60;
  double settle_ms = 100;
  DistributedOptions distributed;
};

HttpServerOptions http_options(const ServeOptions& o) {
  HttpServerOptions h;
  const auto colon = o.bind.rfind(':');
  if (colon == std::string::npos) throw Error("--bind " + o.bind + ": expected HOST:PORT, e.g. 127.0.0.1:8080");
  h.host = o.bind.substr(0, colon);
  if (h.host.size() > 2 && h.host.front() == '[' && h.host.back() == ']') h.host = h.host.substr(1, h.host.size() - 2);
  const std::string port = o.bind.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end || p < 0 || p > 65535)
    throw Error("--bind " + o.bind + ": port " + port + " is not 0 .. 65535");
  h.port = static_cast<unsigned short>(p);
  // The Jupyter convention: off loopback, the URL carries a random token and nothing is served
  // without it, unless the user says --insecure.
  if (!is_loopback_host(h.host) && !o.distributed.insecure) {
    std::random_device rd;
    static const char hex[] = "0123456789abcdef";
    for (int i = 0; i < 32; ++i) h.token += hex[rd() % 16];
  }
  return h;
}

void run_serve(const ServeOptions& o) {
  // Blocked before any thread starts, so that only sigwait below sees them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  Scene scene = load_scene_or_volume(o.input, o.overrides);
  const HttpServerOptions http = http_options(o);
  // The page's histogram needs voxels: this process reads them once (slices, value_range.h),
  // as `render --quality` does for its preview; agents still read their own bricks. A scene
  // without a transfer function gets its default here (contract §2.1, a survey it caches), so
  // the page starts from its points.
  std::shared_ptr<const VolumeSource> volume = open_volume(scene.volume);
  resolve_histogram_tf(scene, *volume);
  VolumeFacts facts;
  facts.info = volume->info();
  facts.default_window = default_window(scene.volume, *volume, nullptr);
  facts.window = scene.window ? ValueRange{(*scene.window)[0], (*scene.window)[1]} : facts.default_window;
  facts.histogram = value_histogram(*volume, facts.window, 256);
  facts.description = volume->describe();

  DistributedOptions d = o.distributed;
  if (d.agents == "none") d.agents.clear();
  ManagerOptions mo = manager_options(d, o.compositor, o.device);
  mo.min_agents = 1;           // a view is shown as soon as one agent can render it
  mo.no_agents_timeout_s = 0;  // a viewer waits for agents; the page says so
  mo.progress = false;
  mo.log_progress = false;
  const auto ipc_dir = bind_local_agents_over_ipc(d, mo);
  auto frames = std::make_unique<ManagerFrames>(scene, mo);
  for (const auto& ep : frames->manager().endpoints()) spdlog::info("manager: listening on {}", ep);
  const std::unique_ptr<AgentLauncher> agents = start_agents(scene, d, frames->manager());
  if (!agents) spdlog::info("serve: no agents started; agents connect to {}", frames->manager().endpoints().front());

  SessionOptions so;
  so.coarse_budget_s = o.coarse_ms / 1e3;
  so.settle_s = o.settle_ms / 1e3;
  so.quality_renderer = o.renderer;
  so.device = o.device;
  so.base_dir = std::filesystem::path(o.input).parent_path();
  Manager& manager = frames->manager();
  ViewSession session(scene, std::move(facts), std::move(frames), volume, so);
  ViewServer server(session, http);
  session.set_listener([&server](const nlohmann::json& m, const std::string* png) { server.broadcast(m, png); });
  session.start();
  std::printf("brickcast: serving %s\n", viewer_url(http, server.port()).c_str());
  std::fflush(stdout);

  int sig = 0;
  sigwait(&signals, &sig);
  spdlog::info("serve: {} received, stopping", sig == SIGINT ? "SIGINT" : "SIGTERM");
  session.stop();
  manager.dismiss_agents();
}

}  // namespace

void register_serve_command(CLI::App& app) {
  auto o = std::make_shared<ServeOptions>();
  CLI::App* cmd = app.add_subcommand("serve", "Explore a scene or volume file live in a web page (docs/viewer.md)");
  cmd->add_option("input", o->input, kSceneInputHelp)->required()->check(scene_input_check());
  cmd->add_option("--bind", o->bind, "HOST:PORT of the web page (default 127.0.0.1:8080; port 0: any free port)");
  cmd->add_option("--agents", o->distributed.agents,
                  "local:N[:DEVICE] | slurm:N[:DEVICE] | none (agents connect themselves)")
      ->default_val("local:2");
  cmd->add_option("--renderer", o->renderer, "cpu | vulkan: the renderer of the quality budget's preview")
      ->check(CLI::IsMember({"cpu", "vulkan"}));
  cmd->add_option("--composite", o->compositor, "cpu | vulkan")->check(CLI::IsMember({"cpu", "vulkan"}));
  cmd->add_option("--device", o->device, "Vulkan device for the compositor and the preview");
  cmd->add_option("--set", o->overrides, "Override a scene key: path.to.key=JSON (repeatable)");
  cmd->add_option("--coarse-ms", o->coarse_ms, "The coarse frame's time budget in milliseconds")
      ->check(CLI::Range(1.0, 10000.0));
  cmd->add_option("--settle-ms", o->settle_ms,
                  "During a drag, how long the view must be still before the exact frame starts")
      ->check(CLI::Range(0.0, 10000.0));
  add_distributed_options(cmd, o->distributed, false, "--agent-bind");
  cmd->callback([o] { run_serve(*o); });
}

}  // namespace bc::cli
