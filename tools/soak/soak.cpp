// Soak run (issue #10): one manager in this process, 4 local agents, many frames of a scene
// while agents are killed mid-frame and restarted, paused mid-frame and resumed, and a
// misbehaving peer sends junk.
// Every frame's image must equal the clean in-process one; the manager's RSS and open file
// descriptors must stay flat; no temporary file may be left in the caches. Bounded in frames
// and in seconds; exits 1 on any failure. Figures, printed at the end, go in the README.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <zmq.hpp>

#include "agent/cpu/cpu_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/error.h"
#include "host/frame/local_frame.h"
#include "host/io/atomic_file.h"
#include "host/manager/agent_launcher.h"
#include "host/manager/manager.h"
#include "host/protocol/zmq_transport.h"
#include "host/scene/scene_parser.h"
#include "host/volume/volume_cache.h"
#include "host/volume/volume_source.h"
#include "tools/proc_status.h"

namespace {

int open_fds() {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
  return n;
}

int cache_temporaries() {
  int n = 0;
  std::error_code ec;
  if (const auto dir = bc::user_cache_dir(); dir && std::filesystem::is_directory(*dir, ec))
    for (const auto& e : std::filesystem::directory_iterator(*dir, ec)) n += bc::is_atomic_temporary(e.path()) ? 1 : 0;
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"brickcast soak run"};
  std::string scene_file = std::string(BRICKCAST_SOURCE_DIR) + "/scenes/ml256.json";
  std::string exe = BRICKCAST_EXE;
  int frames = 200, agents_n = 4, size = 128;
  double seconds = 900;
  unsigned seed = 1;
  app.add_option("scene", scene_file, "Scene JSON (default scenes/ml256.json)");
  app.add_option("--frames", frames, "Frames to render");
  app.add_option("--seconds", seconds, "Stop after this long, whatever the frame count");
  app.add_option("--agents", agents_n, "Local agents");
  app.add_option("--size", size, "Image width and height");
  app.add_option("--seed", seed, "Seed of the fault schedule");
  app.add_option("--exe", exe, "The brickcast binary agents run");
  std::string trace;
  app.add_option("--trace", trace, "The manager's trace of the frame in progress (the last one when it ends)");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::err);
  try {
    // tau 1: every frame must equal the in-process image exactly (to float rounding), not
    // within early termination's 1 - tau.
    const std::vector<std::string> overrides{"image.width=" + std::to_string(size),
                                             "image.height=" + std::to_string(size), "render.tau=1"};
    const bc::Scene scene = bc::load_scene(scene_file, overrides);
    const auto volume = bc::open_volume(scene.volume);
    const bc::FrameSetup frame(scene, volume->info(), volume->default_window());
    bc::CpuBrickRenderer renderer(2);
    bc::CpuCompositor compositor;
    const bc::Image clean = bc::render_local_frame(frame, *volume, renderer, compositor).image;

    bc::ManagerOptions mo;
    mo.log_progress = false;
    mo.no_agents_timeout_s = 30;
    mo.trace_path = trace;
    bc::Manager manager(scene, mo);
    const std::string endpoint = manager.endpoints().front();
    auto start_agent = [&] {
      bc::AgentPool one;
      one.count = 1;
      return bc::launch_agents(one, endpoint, {"--threads", "1", "--inflight", "2"}, exe);
    };
    std::vector<std::unique_ptr<bc::AgentLauncher>> agents;
    for (int i = 0; i < agents_n; ++i) agents.push_back(start_agent());

    std::mt19937 rng(seed);
    zmq::context_t ctx;
    std::vector<pid_t> paused;
    std::vector<long> rss;
    std::vector<int> fds;
    int bad = 0, kills = 0, pauses = 0, junk = 0, done = 0, kill_slot = -1;
    double max_diff = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int f = 0; f < frames; ++f) {
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > seconds) break;
      // Between frames, one fault at random: the manager must carry every frame through it.
      switch (rng() % 5) {
        case 0:  // kill one mid-frame (below), and start a replacement after it
          kill_slot = int(rng() % agents.size());
          ++kills;
          break;
        case 1: {  // pause one (resumed a frame later)
          const pid_t p = agents[rng() % agents.size()]->pids().front();
          ::kill(p, SIGSTOP);
          paused.push_back(p);
          ++pauses;
          break;
        }
        case 2: {  // a peer that says hello and sends junk
          zmq::socket_t peer(ctx, zmq::socket_type::dealer);
          peer.set(zmq::sockopt::linger, 0);
          peer.connect(endpoint);
          bc::protocol::send(peer, bc::protocol::Hello{});
          peer.send(zmq::str_buffer("junk, not a header"));
          bc::protocol::send(peer, bc::protocol::Failed{0, 0, 1}, [] {
            std::vector<zmq::message_t> v;
            v.emplace_back(std::string("x"));
            return v;
          }());
          ++junk;
          break;
        }
        default:
          break;
      }
      // A frame where the pause starts mid-frame: resume it from another thread after 300 ms.
      std::vector<pid_t> resume = std::exchange(paused, {});
      const pid_t victim = kill_slot >= 0 ? agents[std::size_t(kill_slot)]->pids().front() : 0;
      std::jthread waker([resume, victim] {
        std::this_thread::sleep_for(std::chrono::milliseconds(150));
        if (victim) ::kill(victim, SIGKILL);
        std::this_thread::sleep_for(std::chrono::milliseconds(150));
        for (pid_t p : resume) ::kill(p, SIGCONT);
      });
      const bc::ManagedFrame m = manager.render_frame();
      waker.join();
      if (kill_slot >= 0) agents[std::size_t(std::exchange(kill_slot, -1))] = start_agent();
      const double d = bc::max_abs_difference(m.output.image, clean);
      max_diff = std::max(max_diff, d);
      if (d > 1e-6) {
        ++bad;
        std::fprintf(stderr, "soak: frame %d differs from the clean image by %g\n", f, d);
      }
      if (f % 20 == 19) std::fprintf(stderr, "soak: %d frames\n", f + 1);
      rss.push_back(bc::tools::proc_field_kib("/proc/self/status", "VmRSS:"));
      fds.push_back(open_fds());
      ++done;
    }
    manager.dismiss_agents();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Flat: the second half's peak no higher than the first half's by more than 10 % (RSS) or 8 (fds).
    const std::size_t half = rss.size() / 2;
    const long rss_first = half ? *std::max_element(rss.begin(), rss.begin() + long(half)) : 0;
    const long rss_second = half ? *std::max_element(rss.begin() + long(half), rss.end()) : 0;
    const int fd_first = half ? *std::max_element(fds.begin(), fds.begin() + long(half)) : 0;
    const int fd_second = half ? *std::max_element(fds.begin() + long(half), fds.end()) : 0;
    const int temps = cache_temporaries();
    std::printf(
        "soak: %d frames in %.1f s (%d kills + restarts, %d pauses, %d junk peers), max |diff| %.2g, %d bad frames\n",
        done, wall, kills, pauses, junk, max_diff, bad);
    std::printf(
        "soak: manager RSS peak %ld -> %ld KiB (first half -> second half), open fds %d -> %d, cache temporaries %d\n",
        rss_first, rss_second, fd_first, fd_second, temps);
    const bool flat = rss_second <= rss_first + rss_first / 10 && fd_second <= fd_first + 8;
    if (bad || temps || !flat || done < 2) {
      std::printf("soak: FAILED\n");
      return 1;
    }
    std::printf("soak: passed\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "soak: error: %s\n", e.what());
    return 1;
  }
}
