// One run of the seed paper's real experiment (section 5.2, Table 4; section 5.4's interruptions;
// issue #16) on this machine: a procedural Shepp–Logan volume of N^3 uint16 voxels (contract §9;
// every agent generates only the bricks it renders, so no process ever holds the volume), bricks
// of B cells, one frame at the paper's screen size through a real manager and local agents.
// With --pause-jobs, the agent that receives each of those job numbers is stopped (SIGSTOP) for
// --pause-seconds, as the paper's owners took their machines away.
//
// Writes one JSON line of figures (--json), the frame's trace with the pauses marked
// (--trace; tools/plot_simulation.py draws it) and a downscaled picture (--png). Every output is
// written whole at the end or not at all; SIGINT or SIGTERM stops the agents and writes nothing.
// Driven by tools/bench/paper_scale.sh.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "agent/agent_process.h"
#include "host/error.h"
#include "host/frame/stripes.h"
#include "host/image_io/image_writers.h"
#include "host/io/atomic_file.h"
#include "host/io/json_input.h"
#include "host/io/private_dir.h"
#include "host/manager/agent_launcher.h"
#include "host/manager/manager.h"
#include "host/scene/scene_parser.h"
#include "tools/proc_status.h"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

long mem_available_kib() { return bc::tools::proc_field_kib("/proc/meminfo", "MemAvailable:"); }

// SIGINT and SIGTERM are taken by a thread of their own (blocked everywhere else): it stops
// the agents, removes the scratch folder and exits, so an interrupted run leaves nothing.
class SignalStop {
 public:
  SignalStop() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, nullptr);  // before any other thread exists
    std::thread([this] {
      int sig = 0;
      sigwait(&set_, &sig);
      std::lock_guard lock(m_);
      for (pid_t p : agents_) {
        ::kill(p, SIGCONT);
        ::kill(p, SIGKILL);
      }
      std::error_code ec;
      if (!scratch_.empty()) std::filesystem::remove_all(scratch_, ec);
      std::fprintf(stderr, "paper_run: stopped by signal %d, nothing written\n", sig);
      ::_exit(128 + sig);
    }).detach();
  }
  void agents(std::vector<pid_t> pids) {
    std::lock_guard lock(m_);
    agents_ = std::move(pids);
  }
  void scratch(std::filesystem::path dir) {
    std::lock_guard lock(m_);
    scratch_ = std::move(dir);
  }

 private:
  sigset_t set_;
  std::mutex m_;
  std::vector<pid_t> agents_;
  std::filesystem::path scratch_;
};

// Resumes stopped agents when their time is up, on a thread of its own.
class Waker {
 public:
  Waker() : thread_([this](std::stop_token st) { run(st); }) {}
  ~Waker() {
    thread_.request_stop();
    cv_.notify_all();
    thread_.join();
    std::lock_guard lock(m_);
    for (const auto& [when, pid] : due_) ::kill(pid, SIGCONT);
  }
  void resume_at(Clock::time_point when, pid_t pid) {
    std::lock_guard lock(m_);
    due_.emplace(when, pid);
    cv_.notify_all();
  }

 private:
  void run(std::stop_token st) {
    std::unique_lock lock(m_);
    while (!st.stop_requested()) {
      if (due_.empty()) {
        cv_.wait(lock, st, [&] { return !due_.empty(); });
        continue;
      }
      const auto [when, pid] = *due_.begin();
      if (Clock::now() >= when) {
        ::kill(pid, SIGCONT);
        due_.erase(due_.begin());
        continue;
      }
      cv_.wait_until(lock, st, when, [&] { return !due_.empty() && due_.begin()->first < when; });
    }
  }

  std::mutex m_;
  std::condition_variable_any cv_;
  std::multimap<Clock::time_point, pid_t> due_;
  std::jthread thread_;
};

std::vector<int> parse_jobs(const std::string& list) {
  std::vector<int> jobs;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    if (item.empty()) continue;
    std::size_t used = 0;
    int n = 0;
    try {
      n = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || n < 1) throw bc::Error("--pause-jobs: \"" + item + "\" is not a job number (1, 2, ...)");
    jobs.push_back(n);
  }
  std::sort(jobs.begin(), jobs.end());
  return jobs;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"One run of the seed paper's real experiment (issue #16)"};
  int size = 2048, brick = 512, width = 3000, height = 3600, agents_n = 2, threads = 1;
  std::string policy = "dynamic", pause_jobs, json_out, trace_out, png_out, exe = BRICKCAST_EXE;
  std::string scene_file = std::string(BRICKCAST_SOURCE_DIR) + "/scenes/default.json";
  double pause_seconds = 0;
  int png_scale = 8;
  unsigned budget_mib = 1024;
  app.add_option("--size", size, "Voxels a side (the paper: 2048 or 4096)")->check(CLI::Range(16, 16384));
  app.add_option("--brick", brick, "Brick cells a side (the paper: 512 for 64 sub-volumes of 2048^3)")
      ->check(CLI::Range(8, 4096));
  app.add_option("--width", width, "Image width")->check(CLI::Range(1, 65536));
  app.add_option("--height", height, "Image height")->check(CLI::Range(1, 65536));
  app.add_option("--policy", policy, "Scheduling policy");
  app.add_option("--agents", agents_n, "Local CPU agents")->check(CLI::Range(1, 64));
  app.add_option("--threads", threads, "Threads of each agent")->check(CLI::Range(1, 256));
  app.add_option("--pause-jobs", pause_jobs, "Job numbers whose agent is stopped, e.g. 100,200,300,400,500");
  app.add_option("--pause-seconds", pause_seconds, "How long each of those agents is stopped")
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--image-budget", budget_mib, "MiB for the image being rendered: larger images go in stripes")
      ->check(CLI::Range(1u, 1u << 20));
  app.add_option("--json", json_out, "Write the run's figures (one JSON object)");
  app.add_option("--trace", trace_out, "Write the frame's trace (JSON lines, pauses marked)");
  app.add_option("--png", png_out, "Write the image, downscaled by --png-scale");
  app.add_option("--png-scale", png_scale, "Downscale factor of --png")->check(CLI::Range(1, 64));
  app.add_option("--scene", scene_file, "Scene whose transfer function and render settings are used")
      ->check(CLI::ExistingFile);
  app.add_option("--exe", exe, "The brickcast binary the agents run");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);
  SignalStop stop;
  try {
    const std::vector<int> jobs = parse_jobs(pause_jobs);
    if (!jobs.empty() && pause_seconds <= 0) throw bc::Error("--pause-jobs needs --pause-seconds > 0");
    // The scene: --scene's transfer function and settings (scenes/default.json unless told),
    // with the paper's volume, screen and camera, framed from the front.
    json doc = bc::read_json_file(scene_file);
    // The world size of scenes/default.json (spacing 256 / N) and its opacity per world unit
    // (contract §2: reference_distance N / 256 voxels): every resolution gives its picture.
    doc["volume"] = {{"procedural", "shepp-logan"},
                     {"dims", {size, size, size}},
                     {"type", "uint16"},
                     {"spacing", {256.0 / size, 256.0 / size, 256.0 / size}}};
    doc["window"] = {0, 65535};
    doc["camera"] = {{"projection", "perspective"}, {"view", "front"}, {"fov_y", 30}};
    doc["image"]["width"] = width;
    doc["image"]["height"] = height;
    json& render = doc["render"];
    render["brick_size"] = brick;
    render["reference_distance"] = size / 256.0;
    // The paper's agents render every voxel: no empty-space skip (and so no survey of voxels).
    render["skip_empty"] = false;
    render["skip_macrocells"] = false;
    render["jitter"] = true;  // contract §12: no wood-grain rings in the picture, at the same cost
    const bc::Scene scene = bc::parse_scene(doc, scene_file, std::filesystem::path(scene_file).parent_path());
    const auto stripes = bc::plan_stripes(width, height, std::uint64_t(budget_mib) << 20);

    // Refused up front when it cannot fit: the manager holds a stripe and up to its held-tile
    // budget (256 MiB) of tiles; each agent its brick cache (the agent's default), a brick
    // with its ghost layers for each of its 2 jobs in flight, and their tiles.
    int stripe_rows = 0;
    for (const auto& s : stripes) stripe_rows = std::max(stripe_rows, s.rows);
    const double mib = 1.0 / (1 << 20);
    const double manager_mib = double(width) * stripe_rows * bc::kStripeBytesPerPixel * mib + 256;
    const double cells = double(brick + 3);
    const double agent_mib = double(bc::kDefaultBrickCacheBytes) * mib + 2 * cells * cells * cells * 2 * mib +
                             2 * double(width) * stripe_rows * 16 * mib;
    const double need_mib = manager_mib + agents_n * agent_mib;
    const double have_mib = double(mem_available_kib()) / 1024;
    if (have_mib > 0 && need_mib > have_mib)
      throw bc::Error("this run needs about " + std::to_string(long(need_mib)) + " MiB of memory (manager " +
                      std::to_string(long(manager_mib)) + ", each of " + std::to_string(agents_n) + " agents " +
                      std::to_string(long(agent_mib)) + "); " + std::to_string(long(have_mib)) +
                      " MiB are available: fewer agents, smaller bricks or a smaller --image-budget");

    // The manager writes each stripe's trace (a frame of its own); they are joined into one run
    // on one clock, with the pauses marked as the owners' interruptions are in the simulator.
    const bc::PrivateDir scratch("brickcast-paper");
    const std::string frame_trace = (scratch / "frame.jsonl").string();
    stop.scratch(scratch.path());
    std::vector<json> trace, marks;
    std::map<int, pid_t> pid_of;                    // agent index -> pid, from the trace's agent events
    std::map<pid_t, Clock::time_point> stopped_to;  // when a stopped agent is resumed
    Waker waker;
    int jobs_sent = 0, pauses = 0;
    std::size_t next_pause = 0;
    bc::ManagerOptions mo;
    mo.policy = policy;
    mo.log_progress = true;
    mo.min_agents = agents_n;
    mo.no_agents_timeout_s = 60;
    mo.trace_path = frame_trace;
    mo.on_event = [&](const json& e) {
      const std::string ev = e.value("event", "");
      if (ev == "agent" && e.contains("pid")) pid_of[e["agent"].get<int>()] = e["pid"].get<pid_t>();
      if (ev != "send" || e.value("kind", "") != "primary") return;
      ++jobs_sent;
      if (next_pause >= jobs.size() || jobs_sent != jobs[next_pause]) return;
      ++next_pause;
      const int agent = e["agent"].get<int>();
      const auto pid = pid_of.find(agent);
      const auto now = Clock::now();
      if (pid == pid_of.end()) return;
      if (const auto s = stopped_to.find(pid->second); s != stopped_to.end() && s->second > now) return;
      const auto until =
          now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(pause_seconds));
      ::kill(pid->second, SIGSTOP);
      stopped_to[pid->second] = until;
      waker.resume_at(until, pid->second);
      ++pauses;
      const double t = e["t"].get<double>();
      marks.push_back({{"event", "agent"}, {"agent", agent}, {"state", "paused"}, {"t", t}, {"job", jobs_sent}});
      // The stopped job goes on where it was.
      marks.push_back(
          {{"event", "agent"}, {"agent", agent}, {"state", "busy"}, {"kind", "primary"}, {"t", t + pause_seconds}});
    };

    bc::Manager manager(scene, mo);
    bc::AgentPool pool;
    pool.count = agents_n;
    pool.device = "cpu";
    const auto agents = bc::launch_agents(pool, manager.endpoints().front(),
                                          {"--threads", std::to_string(threads), "--inflight", "2"}, exe);
    stop.agents(agents->pids());

    const int sw = std::max(1, width / png_scale), sh = std::max(1, height / png_scale);
    bc::Image small(sw, sh);
    std::vector<float> weight(std::size_t(sw) * sh, 0.0f);
    std::uint64_t samples = 0;
    int bricks_total = 0;
    int bricks_rendered = 0, backups = 0, rescues = 0, lost = 0;
    std::map<std::uint32_t, double> busy_by_pid;
    const auto t0 = Clock::now();
    for (const bc::Stripe& s : stripes) {
      const double t_stripe = std::chrono::duration<double>(Clock::now() - t0).count();
      const bc::ManagedFrame f = manager.render_frame(s);
      if (f.superseded) throw bc::Error("the frame was abandoned");
      std::vector<json> lines;
      std::ifstream in(frame_trace);
      for (std::string text; std::getline(in, text);)
        if (!text.empty()) lines.push_back(json::parse(text));
      lines.insert(lines.end(), marks.begin(), marks.end());
      marks.clear();
      std::stable_sort(lines.begin(), lines.end(),
                       [](const json& a, const json& b) { return a.value("t", 0.0) < b.value("t", 0.0); });
      for (json& line : lines) {
        const std::string ev = line.value("event", "");
        if (ev == "start") {
          // One run for the whole image: the first stripe's start line, told every stripe's bricks.
          const auto& g = line["grid"];
          bricks_total += g[0].get<int>() * g[1].get<int>() * g[2].get<int>();
          if (!trace.empty()) continue;
          line["scenario"] = "Shepp-Logan " + std::to_string(size) + "^3 uint16 in bricks of " + std::to_string(brick) +
                             ", " + std::to_string(width) + "x" + std::to_string(height);
        }
        if (ev == "end") continue;  // the run's end is written after the last stripe
        if (line.contains("t")) line["t"] = t_stripe + line["t"].get<double>();
        trace.push_back(std::move(line));
      }
      for (int y = 0; y < s.rows; ++y)
        for (int x = 0; x < width; ++x) {
          const int sx = std::min(sw - 1, x / png_scale), sy = std::min(sh - 1, (s.y0 + y) / png_scale);
          const float* p = f.output.image.pixel(x, y);
          float* q = small.pixel(sx, sy);
          for (int c = 0; c < 4; ++c) q[c] += p[c];
          weight[std::size_t(sy) * sw + sx] += 1.0f;
        }
      samples += f.output.stats.samples;
      bricks_rendered += f.output.stats.bricks_rendered;
      backups += f.backups;
      rescues += f.rescues;
      lost += f.agents_lost;
      for (const auto& a : f.agents) busy_by_pid[a.pid] += a.busy_seconds;
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    std::vector<long> agent_peak_kib;
    for (pid_t p : agents->pids())
      agent_peak_kib.push_back(bc::tools::proc_field_kib("/proc/" + std::to_string(p) + "/status", "VmHWM:"));
    manager.dismiss_agents();
    double busy = 0;
    for (const auto& [pid, s] : busy_by_pid) busy += s;
    trace.push_back({{"event", "end"}, {"makespan", elapsed}, {"t", elapsed}});
    if (!trace.empty()) trace.front()["bricks_total"] = bricks_total;

    const json figures = {{"size", size},
                          {"brick", brick},
                          {"bricks", bricks_total / int(stripes.size())},
                          {"width", width},
                          {"height", height},
                          {"stripes", stripes.size()},
                          {"policy", policy},
                          {"agents", agents_n},
                          {"threads", threads},
                          {"pause_jobs", jobs},
                          {"pause_seconds", pause_seconds},
                          {"pauses", pauses},
                          {"elapsed_s", elapsed},
                          {"samples", samples},
                          {"bricks_rendered", bricks_rendered},
                          {"backups", backups},
                          {"rescues", rescues},
                          {"agents_lost", lost},
                          // The paper's "average number of agents utilised": agent-seconds spent rendering the
                          // tiles that were used (a stopped job's pause included, as the agent held it) / elapsed.
                          {"average_agents_utilised", elapsed > 0 ? busy / elapsed : 0.0},
                          {"manager_peak_rss_kib", bc::tools::proc_field_kib("/proc/self/status", "VmHWM:")},
                          {"agent_peak_rss_kib", agent_peak_kib}};
    if (!trace_out.empty()) {
      bc::AtomicFile out(trace_out);
      for (const auto& line : trace) std::fputs((line.dump() + "\n").c_str(), out.stream());
      out.commit();
    }
    if (!png_out.empty()) {
      for (std::size_t i = 0; i < weight.size(); ++i)
        for (int c = 0; c < 4; ++c) small.rgba[i * 4 + c] /= std::max(1.0f, weight[i]);
      bc::write_png(png_out, small, scene.image.background, false);
    }
    if (!json_out.empty()) {
      bc::AtomicFile out(json_out);
      std::fputs((figures.dump() + "\n").c_str(), out.stream());
      out.commit();
    }
    std::printf("%s\n", figures.dump().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paper_run: error: %s\n", e.what());
    return 1;
  }
}
