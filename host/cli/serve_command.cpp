// `brickcast serve SCENE|VOLUME_FILE`: the viewer (docs/viewer.md). A manager over a warm pool of
// agents, a session that renders coarse then exact frames of whatever the pages ask for, and the
// page itself over HTTP and WebSocket. Runs until SIGINT or SIGTERM.
#include <signal.h>

#include <cmath>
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
#include "host/scene/scene_parser.h"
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

// A volume file alone: the whole volume seen from a corner, a grey ramp (until the newcomer
// issue's automatic defaults exist). Built as a document so render's parser checks it.
nlohmann::json default_scene_document(const std::filesystem::path& file) {
  VolumeSpec spec;
  spec.kind = VolumeSpec::Kind::File;
  spec.path = std::filesystem::absolute(file);
  const VolumeInfo info = read_volume_info(spec);
  const glm::dvec3 lo = info.origin;
  const glm::dvec3 hi = info.origin + glm::dvec3(info.dims[0] - 1, info.dims[1] - 1, info.dims[2] - 1) * info.spacing;
  const glm::dvec3 centre = (lo + hi) * 0.5;
  const double radius =
      0.5 * std::sqrt((hi.x - lo.x) * (hi.x - lo.x) + (hi.y - lo.y) * (hi.y - lo.y) + (hi.z - lo.z) * (hi.z - lo.z));
  const double distance = radius / std::tan(15.0 * 3.14159265358979 / 180.0) * 1.1;  // fov_y 30
  const glm::dvec3 dir = glm::dvec3(1, -1, 0.8) / std::sqrt(2.64);
  const glm::dvec3 eye = centre + dir * distance;
  return {{"volume", {{"file", spec.path.string()}}},
          {"transfer_function", {{"points", {{0, 0, 0, 0, 0}, {0.1, 0, 0, 0, 0}, {1, 1, 1, 1, 0.05}}}}},
          {"camera",
           {{"projection", "perspective"},
            {"eye", {eye.x, eye.y, eye.z}},
            {"target", {centre.x, centre.y, centre.z}},
            {"up", {0, 0, 1}},
            {"fov_y", 30}}},
          {"image", {{"width", 512}, {"height", 512}, {"background", {0, 0, 0}}}},
          {"render", {{"step", 0.5}, {"tau", 0.99}}}};
}

Scene load_input(const ServeOptions& o) {
  const std::filesystem::path input(o.input);
  if (input.extension() == ".json") return load_scene(input, o.overrides);
  nlohmann::json doc = default_scene_document(input);
  for (const std::string& assignment : o.overrides) apply_override(doc, assignment);
  return parse_scene(doc, o.input + " (the default scene of a volume file)", input.parent_path());
}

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

  const Scene scene = load_input(o);
  const HttpServerOptions http = http_options(o);
  // The page's histogram needs voxels: this process reads them once (slices, value_range.h),
  // as `render --quality` does for its preview; agents still read their own bricks.
  std::shared_ptr<const VolumeSource> volume = open_volume(scene.volume);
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
  cmd->add_option("input", o->input, "Scene JSON file, or a volume file (NIfTI, NRRD, MetaImage)")
      ->required()
      ->check(CLI::ExistingFile);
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
  cmd->add_option("--settle-ms", o->settle_ms, "How long the view must be still before the exact frame starts")
      ->check(CLI::Range(0.0, 10000.0));
  add_distributed_options(cmd, o->distributed, false, "--agent-bind");
  cmd->callback([o] { run_serve(*o); });
}

}  // namespace bc::cli
