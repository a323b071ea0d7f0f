#pragma once
// The manager: a ZeroMQ ROUTER that greets agents, hands them the scene, and drives the
// scheduler (scheduler/scheduler.h, the same object the simulator drives) with what it hears:
// agents joining, answering or falling silent, tiles returning. It carries out the scheduler's
// decisions — send a brick, cancel a copy, composite a tile — and checks every inbound message
// (docs/protocol.md); a misbehaving agent is logged, counted and dropped, and nothing else is lost.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/frame/local_frame.h"
#include "host/frame/stripes.h"
#include "host/protocol/curve_keys.h"
#include "host/protocol/scene_message.h"
#include "host/scene/scene.h"

namespace bc {

struct ManagerOptions {
  std::vector<std::string> bind{"tcp://127.0.0.1:*"};
  std::string policy = "combined";
  BrickDataMode data = BrickDataMode::Shared;
  std::string compositor = "cpu";  // or "vulkan"
  std::string device;              // Vulkan device for the compositor
  double heartbeat_s = 1.0;
  int liveness = 3;                 // missed heartbeats before an agent is lost
  int silent_after = 2;             // missed heartbeats before it is reported silent (rescue copies)
  int max_attempts = 3;             // failed attempts of one brick before the frame fails
  double no_agents_timeout_s = 60;  // with no agent at all for this long: error (0: wait forever)
  int min_agents = 1;               // no job is sent before this many agents are ready
  double survey_hedge_s = 10;       // with no survey answer this long, another agent is asked too
  std::uint64_t held_budget_bytes = std::uint64_t(256) << 20;
  // Bricks stay where they are (docs/scheduling.md, affinity): from the second frame on, a brick
  // prefers the agent that rendered it last (Shared mode).
  bool affinity = true;
  // contract §5.2: agents render runs of this many bricks along the view's main axis and send
  // one tile a run (1: a tile a brick). The scheduler schedules runs.
  int run_length = 1;
  std::string trace_path;                 // JSON lines, the simulator's format
  bool progress = false;                  // a progress bar on stderr (a terminal)
  bool log_progress = true;               // plain progress lines
  std::optional<CurveKeys> curve;         // the manager's key pair: CURVE on
  std::vector<std::string> allowed_keys;  // agents' public keys (Z85) accepted with CURVE
  bool insecure = false;                  // allow a non-loopback bind without CURVE
  // Called from the manager's loop with (bricks composited or skipped, total): tests inject
  // faults at a given point of the frame.
  std::function<void(int, int)> on_progress;
  // Called with every trace event (the lines of --trace), whether or not a trace is written.
  std::function<void(const nlohmann::json&)> on_event;
};

struct AgentReport {
  std::string name;  // "agent-N (device)"
  std::string kind;
  std::uint32_t pid = 0;
  int jobs = 0;    // tiles it returned that were used
  int copies = 0;  // jobs it was sent
  double busy_seconds = 0;
  std::uint64_t samples = 0;
  // Its per-frame fixed cost (scene set-up and the renderer's begin_frame), as it told it.
  double setup_seconds = 0;
  double load_seconds = 0;       // reading bricks it did not hold
  std::uint64_t read_bytes = 0;  // voxel bytes it read from the volume (Shared mode)
  int bricks_read = 0;           // bricks it had to read (did not hold)
};

struct ManagedFrame {
  FrameOutput output;
  std::vector<AgentReport> agents;
  int backups = 0;
  int rescues = 0;
  int malformed = 0;     // inbound messages refused
  int late_results = 0;  // duplicate or late tiles ignored
  int agents_lost = 0;
  int agents_silent = 0;  // times an agent missed heartbeats long enough to be reported silent
  std::uint64_t peak_held_bytes = 0;
  int drops = 0;                    // tiles dropped for the held-tile budget (rendered again)
  double wasted_agent_seconds = 0;  // agent time spent on tiles dropped for the held-tile budget
  std::uint64_t shipped_bytes = 0;  // voxel bytes the manager sent with jobs (Inline mode)
  int bricks_at_home = 0;           // bricks rendered by the agent that rendered them the frame before
  // contract §5.2: the frame's runs (length, axis) and the messages they cost: jobs sent (copies
  // included) and tiles received (used or not), besides heartbeats and the scene.
  int run_length = 1;
  int run_axis = 0;
  int jobs_sent = 0;
  int tiles_received = 0;
  int tiles_composited = 0;
  bool superseded = false;  // abandoned for a newer frame: no image
};

// The manager never reads a voxel in Shared mode: it knows the volume by its header
// (read_volume_info) and asks an agent, with a survey message, for what needs the voxels: the
// contract §1 default window (unless the scene sets one), with render.skip_empty each brick's
// value range, and for a scene without a transfer function the value histogram (§2.1). The answer is kept for every
// later frame. In Inline mode it opens the volume itself and reads one brick at a time to ship it (a compressed file
// from a decoded raw copy, host/volume/decoded_copy.h: decoded whole once, on the first run on that host).
class Manager {
 public:
  Manager(const Scene& scene, ManagerOptions options);
  ~Manager();
  Manager(const Manager&) = delete;
  Manager& operator=(const Manager&) = delete;

  // The endpoints bound, with wildcard ports resolved: what agents connect to.
  const std::vector<std::string>& endpoints() const;
  const std::string& public_key() const;
  // CURVE handshakes refused so far (unknown or banned keys); 0 without CURVE.
  int refused_handshakes() const;

  // Renders the frame with whatever agents connect; throws bc::Error when it cannot finish.
  // With `stripe`, only its rows (host/frame/stripes.h): the image is the stripe.
  // `superseded` is asked between messages: when it answers true the frame is abandoned (every
  // copy still on an agent is cancelled, its late tiles are dropped by frame number) and the
  // result has `superseded` set and no image.
  ManagedFrame render_frame(std::optional<Stripe> stripe = std::nullopt, const std::function<bool()>& superseded = {});
  // The scene of the next frames: camera, transfer function, window, image, render and shading
  // settings may change; the volume may not, nor may the image outgrow the first scene's (the
  // size of a tile an agent may send is fixed when the socket binds). Agents keep their bricks,
  // and the survey is kept unless the brick size changes. Throws bc::Error naming the change.
  void set_scene(const Scene& scene);
  // The window frames use: the scene's, else the contract §1 default once surveyed.
  std::optional<ValueRange> window() const;
  // The scene frames use: the last one given, its default transfer function resolved into
  // points (contract §2.1) once the survey brought the histogram.
  const Scene& scene() const;
  // Tells every connected agent goodbye (they exit).
  void dismiss_agents();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bc
