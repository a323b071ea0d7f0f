// brickcast_manager_load: one real Manager and N synthetic agents (DEALER sockets in one thread
// of this process) that answer each job after a fixed delay with a transparent tile of the job's
// footprint, so that the manager, not rendering, is what is measured (issue #12's load test).
//   brickcast_manager_load [--agents 64,256,1024] [--bricks 32] [--image 2048] [--delay-ms 2]
//                          [--format rgba32f|rgba16f|rgba8] [--inflight 2] [--run-length 1] [--json out.json]
// Prints per N: decisions (jobs sent) per second, tiles composited per second, tile MB/s into the
// manager, the manager thread's CPU share, peak RSS, frame time, agents that went silent or were
// lost (a missed heartbeat), and which resource saturated first. With --run-length K the manager
// sends runs of K bricks (contract §5.2) and the synthetic agents answer one tile a run, over the
// run's footprint.
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <queue>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <zmq.hpp>

#include "host/error.h"
#include "host/manager/manager.h"
#include "host/protocol/zmq_transport.h"
#include "host/scene/scene_parser.h"

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;
namespace proto = bc::protocol;

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

double rss_mib() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// Every agent socket needs a few descriptors (its connection on both sides, ZeroMQ's mailboxes):
// raise the soft limit to the hard one, and refuse clearly when even that is too small.
void ensure_descriptors(int agents) {
  rlimit l{};
  getrlimit(RLIMIT_NOFILE, &l);
  const rlim_t need = rlim_t(4) * agents + 256;
  if (l.rlim_cur < need && l.rlim_max >= need) {
    l.rlim_cur = need;
    setrlimit(RLIMIT_NOFILE, &l);
  }
  getrlimit(RLIMIT_NOFILE, &l);
  if (l.rlim_cur < need)
    throw bc::Error(std::to_string(agents) + " synthetic agents need about " + std::to_string(need) +
                    " file descriptors; this process may open " + std::to_string(l.rlim_cur) +
                    " (raise the hard limit: ulimit -Hn, or /etc/security/limits.conf)");
}

bc::Scene load_scene(int bricks, int image, const std::string& format) {
  const int brick = 8;  // the voxels are never read: only the grid's shape matters
  const int dims = bricks * brick + 1;
  const double c = (dims - 1) / 2.0;
  json doc{{"volume", {{"procedural", "marschner-lobb"}, {"dims", {dims, dims, dims}}, {"type", "uint8"}}},
           {"window", {0, 255}},
           {"transfer_function", {{"points", {{0, 0, 0, 0, 0.01}, {1, 1, 1, 1, 0.02}}}}},
           {"camera",
            {{"projection", "orthographic"},
             {"eye", {c + 2 * dims, c + 1.5 * dims, c + 1.2 * dims}},
             {"target", {c, c, c}},
             {"up", {0, 0, 1}},
             {"height", 1.8 * dims}}},
           {"image", {{"width", image}, {"height", image}}},
           {"render",
            {{"brick_size", brick},
             {"tile_format", format},
             {"skip_empty", false},
             {"skip_opaque", false},
             {"pass_alpha", false},
             {"tau", 1}}}};
  return bc::parse_scene(doc, "load-test scene", "/");
}

struct Due {
  Clock::time_point at;
  int agent;
  proto::Job job;
  bool operator>(const Due& o) const { return at > o.at; }
};

// N DEALER sockets answering jobs on one thread, until `stop`.
void run_agents(const std::string& endpoint, int n, int inflight, std::chrono::microseconds delay,
                bc::TileFormat format, std::atomic<bool>& stop, std::atomic<std::uint64_t>& tile_bytes,
                double& cpu_seconds) {
  // Before the context: the buffers outlive every message that may point into them.
  std::vector<std::vector<std::byte>> zeros{std::vector<std::byte>(1 << 16)};
  zmq::context_t ctx;
  ctx.set(zmq::ctxopt::max_sockets, n + 64);
  std::vector<zmq::socket_t> sockets;
  for (int i = 0; i < n; ++i) {
    sockets.emplace_back(ctx, zmq::socket_type::dealer);
    sockets.back().set(zmq::sockopt::linger, 0);
    sockets.back().connect(endpoint);
    proto::Hello h;
    h.inflight = static_cast<std::uint16_t>(inflight);
    h.device = "synthetic";
    h.pid = static_cast<std::uint32_t>(i);
    proto::send(sockets.back(), h);
  }
  // Transparent tiles are sent without copying from `zeros`: a larger buffer is added when a
  // footprint needs one, and none is freed while a message may still point into it.
  std::priority_queue<Due, std::vector<Due>, std::greater<>> due;
  std::vector<zmq::pollitem_t> items(n);
  for (int i = 0; i < n; ++i) items[i] = {sockets[i].handle(), 0, ZMQ_POLLIN, 0};
  auto next_beat = Clock::now();
  const double cpu0 = thread_cpu_seconds();
  while (!stop) {
    auto wait = std::chrono::milliseconds(20);
    if (!due.empty())
      wait = std::clamp(std::chrono::duration_cast<std::chrono::milliseconds>(due.top().at - Clock::now()),
                        std::chrono::milliseconds(0), wait);
    zmq::poll(items.data(), items.size(), wait);
    for (int i = 0; i < n; ++i) {
      if (!(items[i].revents & ZMQ_POLLIN)) continue;
      while (sockets[i].get(zmq::sockopt::events) & ZMQ_POLLIN) {
        proto::Received r = proto::receive(sockets[i], false);
        if (!r.envelope) continue;
        if (const auto* s = std::get_if<proto::Scene>(&r.envelope->message)) {
          proto::send(sockets[i], proto::SceneReady{s->frame});
        } else if (const auto* j = std::get_if<proto::Job>(&r.envelope->message)) {
          due.push({Clock::now() + delay, i, *j});
        }
      }
    }
    const auto now = Clock::now();
    while (!due.empty() && due.top().at <= now) {
      const Due d = due.top();
      due.pop();
      proto::TileResult t;
      t.frame = d.job.frame;
      t.brick = d.job.brick;
      t.attempt = d.job.attempt;
      t.format = format;
      t.rect = d.job.rect;
      t.render_us = static_cast<std::uint32_t>(delay.count());
      const std::size_t bytes = std::size_t(t.rect.pixel_count()) * bc::bytes_per_pixel(format);
      if (zeros.back().size() < bytes) zeros.emplace_back(bytes * 2);
      std::vector<zmq::message_t> payload;
      payload.emplace_back(zeros.back().data(), bytes, nullptr, nullptr);
      proto::send(sockets[d.agent], t, std::move(payload));
      tile_bytes += bytes;
    }
    if (now >= next_beat) {
      for (auto& s : sockets) proto::send(s, proto::Heartbeat{});
      next_beat = now + std::chrono::milliseconds(300);
    }
  }
  cpu_seconds = thread_cpu_seconds() - cpu0;
  for (auto& s : sockets) proto::send(s, proto::Bye{});
}

json measure(int n, int bricks, int image, double delay_ms, const std::string& format, int inflight,
             const std::string& policy, int run_length) {
  ensure_descriptors(n);
  const bc::Scene scene = load_scene(bricks, image, format);
  bc::ManagerOptions o;
  o.policy = policy;
  o.log_progress = false;
  o.min_agents = n;
  o.run_length = run_length;
  o.no_agents_timeout_s = 60;
  const double rss0 = rss_mib();
  bc::Manager manager(scene, o);
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> tile_bytes{0};
  double agents_cpu = 0;
  std::thread agents([&] {
    run_agents(manager.endpoints().front(), n, inflight, std::chrono::microseconds(std::int64_t(delay_ms * 1e3)),
               scene.render.tile_format, stop, tile_bytes, agents_cpu);
  });
  // The first frame waits for every agent to join; the second, measured, starts with all ready.
  bc::ManagedFrame f;
  std::string error;
  double wall = 0, cpu = 0, process_cpu = 0, rss_joined = 0;
  std::uint64_t bytes = 0;
  try {
    manager.render_frame();
    rss_joined = rss_mib();
    const std::uint64_t bytes0 = tile_bytes;
    const auto t0 = Clock::now();
    const double cpu0 = thread_cpu_seconds(), process0 = process_cpu_seconds();
    f = manager.render_frame();
    wall = std::chrono::duration<double>(Clock::now() - t0).count();
    cpu = thread_cpu_seconds() - cpu0;
    process_cpu = process_cpu_seconds() - process0;
    bytes = tile_bytes - bytes0;
  } catch (const std::exception& e) {
    error = e.what();
  }
  stop = true;
  agents.join();
  manager.dismiss_agents();
  if (!error.empty()) throw bc::Error("load test with " + std::to_string(n) + " agents: " + error);
  std::uint64_t sends = 0;
  for (const auto& a : f.agents) sends += std::uint64_t(a.copies);
  const int composited = f.tiles_composited;
  return {{"agents", n},
          {"run_length", run_length},
          {"bricks_composited_per_s", double(f.output.stats.bricks_rendered) / wall},
          {"bricks", f.output.stats.bricks_total},
          {"image", image},
          {"format", format},
          {"delay_ms", delay_ms},
          {"policy", policy},
          {"frame_seconds", wall},
          {"jobs_sent", sends},
          {"decisions_per_s", double(sends) / wall},
          {"tiles_composited_per_s", double(composited) / wall},
          {"tile_mb_per_s", double(bytes) / wall / 1e6},
          {"manager_cpu_share", cpu / wall},
          {"agents_thread_cpu_share", agents_cpu / wall},
          // Everything in this process (both threads, ZeroMQ's I/O threads) in cores: near the
          // machine's core count, the test itself is what saturates.
          {"process_cpu_cores", process_cpu / wall},
          {"cores", std::thread::hardware_concurrency()},
          {"rss_before_mib", rss0},
          {"rss_agents_joined_mib", rss_joined},
          {"peak_rss_mib", peak_rss_mib()},
          {"agents_lost", f.agents_lost},
          {"agents_silent", f.agents_silent},
          {"late_results", f.late_results}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"brickcast_manager_load: one manager, N synthetic agents"};
  std::string agent_list = "64,256,1024";
  int bricks = 32, image = 2048, inflight = 2, run_length = 1;
  double delay_ms = 2;
  std::string format = "rgba32f", json_out, policy = "combined";
  app.add_option("--agents", agent_list, "Comma-separated agent counts");
  app.add_option("--bricks", bricks, "Bricks per axis")->check(CLI::Range(1, 64));
  app.add_option("--image", image, "Image width and height")->check(CLI::Range(16, 8192));
  app.add_option("--delay-ms", delay_ms, "Each synthetic agent's time per job")->check(CLI::Range(0.0, 10000.0));
  app.add_option("--format", format, "Tile format")->check(CLI::IsMember({"rgba32f", "rgba16f", "rgba8"}));
  app.add_option("--inflight", inflight, "Jobs in flight per agent")->check(CLI::Range(1, 16));
  app.add_option("--policy", policy, "Scheduling policy (docs/scheduling.md)");
  app.add_option("--run-length", run_length, "Bricks a synthetic agent answers with one tile (contract §5.2)")
      ->check(CLI::Range(1, 64));
  app.add_option("--json", json_out, "Write the figures as JSON");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);
  try {
    json all = json::array();
    std::stringstream list(agent_list);
    std::printf("%7s %4s %8s %12s %12s %10s %10s %9s %10s %10s %9s %6s\n", "agents", "run", "bricks", "decisions/s",
                "tiles/s", "bricks/s", "tile MB/s", "mgr CPU", "all cores", "peak RSS", "frame s", "lost");
    for (std::string item; std::getline(list, item, ',');) {
      const int n = std::stoi(item);
      if (n < 1 || n > 8192) throw bc::Error("--agents " + item + ": must lie in 1..8192");
      json r = measure(n, bricks, image, delay_ms, format, inflight, policy, run_length);
      std::printf("%7d %4d %8d %12.0f %12.0f %10.0f %10.0f %8.0f%% %5.2f of %d %6.0f MiB %9.2f %6d\n", n, run_length,
                  r["bricks"].get<int>(), r["decisions_per_s"].get<double>(), r["tiles_composited_per_s"].get<double>(),
                  r["bricks_composited_per_s"].get<double>(), r["tile_mb_per_s"].get<double>(),
                  100 * r["manager_cpu_share"].get<double>(), r["process_cpu_cores"].get<double>(),
                  r["cores"].get<int>(), r["peak_rss_mib"].get<double>(), r["frame_seconds"].get<double>(),
                  r["agents_lost"].get<int>() + r["agents_silent"].get<int>());
      std::fflush(stdout);
      all.push_back(r);
    }
    if (!json_out.empty()) std::ofstream(json_out) << all.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "brickcast_manager_load: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
