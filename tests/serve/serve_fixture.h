#pragma once
// A viewer session over a real manager and two `brickcast agent` processes on loopback.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "agent/cpu/cpu_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/manager/agent_launcher.h"
#include "host/scene/scene_parser.h"
#include "host/serve/manager_frames.h"
#include "host/serve/view_session.h"
#include "host/volume/brick_ranges.h"
#include "host/volume/value_range.h"
#include "host/volume/volume_source.h"
#include "tests/distributed/distributed_fixture.h"

namespace bc::test {

// Marschner–Lobb, tau 1 (no early termination, so a frame is exact whatever the schedule). At
// 96x80 a frame takes some 20 ms on two one-thread agents; 384x320 at step 0.05 some 0.5 s,
// long enough to change the view mid-frame.
inline Scene viewer_scene(int width = 96, int height = 80, double step = 0.25) {
  Scene s = distributed_scene(1.0, 8);
  s.image.width = width;
  s.image.height = height;
  s.render.step = step;
  return s;
}

inline Image render_in_process(const Scene& scene) { return in_process_image(scene, *open_volume(scene.volume)); }

inline float max_difference(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) return INFINITY;
  float d = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) d = std::max(d, std::abs(a.rgba[i] - b.rgba[i]));
  return d;
}

// Everything the listener heard, for the tests to look through.
struct Heard {
  std::mutex mutex;
  std::vector<nlohmann::json> messages;
  void add(const nlohmann::json& m) {
    std::lock_guard lock(mutex);
    messages.push_back(m);
  }
  std::vector<nlohmann::json> all() {
    std::lock_guard lock(mutex);
    return messages;
  }
  // Waits until `pred` holds for some message heard.
  template <typename Pred>
  bool wait_for(Pred pred, double timeout_s = 60) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      for (const auto& m : all())
        if (pred(m)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
};

struct LiveSession {
  Scene scene;
  std::unique_ptr<ViewSession> session;
  Manager* manager = nullptr;  // the session's
  std::unique_ptr<AgentLauncher> agents;
  Heard heard;

  explicit LiveSession(Scene s, int agent_count = 2, double coarse_budget_s = 0.06, double settle_s = 0.1)
      : scene(std::move(s)) {
    ManagerOptions mo;
    mo.log_progress = false;
    mo.no_agents_timeout_s = 30;
    auto frames = std::make_unique<ManagerFrames>(scene, mo);
    manager = &frames->manager();
    AgentPool pool;
    pool.count = agent_count;
    agents = launch_agents(pool, frames->manager().endpoints().front(), {"--threads", "1", "--inflight", "2"},
                           BRICKCAST_EXE);
    std::shared_ptr<const VolumeSource> volume = open_volume(scene.volume);
    VolumeFacts facts;
    facts.info = volume->info();
    facts.default_window = facts.window = default_window(scene.volume, *volume, nullptr);
    facts.histogram = value_histogram(*volume, facts.window, 256);
    facts.description = volume->describe();
    SessionOptions so;
    so.coarse_budget_s = coarse_budget_s;
    so.settle_s = settle_s;
    session = std::make_unique<ViewSession>(scene, std::move(facts), std::move(frames), volume, so);
    session->set_listener([this](const nlohmann::json& m, const std::string*) { heard.add(m); });
    session->start();
  }
  ~LiveSession() {
    session->stop();
    manager->dismiss_agents();  // they exit now rather than wait to be killed
  }

  nlohmann::json edit(const nlohmann::json& set, int id = 1) {
    return session->receive(nlohmann::json{{"type", "edit"}, {"id", id}, {"set", set}}.dump());
  }
  // The camera turned by `degrees` about the scene's up axis (z) through the target.
  nlohmann::json orbit(double degrees) const {
    const double a = degrees * 3.14159265358979 / 180;
    const double x = scene.camera.eye.x - scene.camera.target.x, y = scene.camera.eye.y - scene.camera.target.y;
    return {{"camera",
             {{"eye",
               {scene.camera.target.x + x * std::cos(a) - y * std::sin(a),
                scene.camera.target.y + x * std::sin(a) + y * std::cos(a), scene.camera.eye.z}}}}};
  }
};

}  // namespace bc::test
