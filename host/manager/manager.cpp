#include "host/manager/manager.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <set>
#include <span>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>
#include <zmq.hpp>

#include "host/composite/cpu_compositor.h"
#include "host/error.h"
#include "host/frame/brick_runs.h"
#include "host/io/loopback.h"
#include "host/manager/progress.h"
#include "host/manager/trace_file.h"
#include "host/manager/zap_authenticator.h"
#include "host/protocol/scene_message.h"
#include "host/protocol/survey_check.h"
#include "host/protocol/zmq_transport.h"
#include "host/render/brick_lod.h"
#include "host/render/brick_visibility.h"
#include "host/render/tile_footprint.h"
#include "host/volume/brick_data.h"
#include "host/volume/brick_ranges.h"
#include "host/volume/decoded_copy.h"
#include "host/volume/volume_source.h"
#include "host/vulkan/vulkan_compositor.h"
#include "host/vulkan/vulkan_context.h"
#include "scheduler/scheduler.h"
#include "scheduler/trace_format.h"

namespace bc {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;
namespace proto = protocol;

zmq::message_t frame_of(const std::string& s) { return zmq::message_t(s.data(), s.size()); }

// Tiles an agent's speed is the median of: more than one frame's jobs of most agents, so that
// within a frame the estimate is every tile's, few enough to sort in a microsecond a tile.
constexpr std::size_t kSpeedWindow = 256;

// An agent starts rendering a job: the busy span names the copy it renders.
json busy_event(int agent, sched::CopyKind kind) {
  json e = sched::trace::agent(0, agent, "busy");
  e["kind"] = sched::to_string(kind);
  return e;
}

struct Connection {
  int index = 0;  // agent-N, in order of arrival
  std::string routing_id;
  proto::Hello hello;
  bool ready = false;  // has the scene
  bool silent = false;
  Clock::time_point last_heard;
  std::vector<sched::AgentId> slots;
  // Measured seconds per unit brick cost of its last kSpeedWindow tiles, oldest overwritten
  // first: a warm pool's agent answers without end, and its speed is the recent one.
  std::vector<double> seconds_per_cost;
  std::size_t next_speed = 0;
  // Copies sent and not yet answered or cancelled, in the order the agent renders them.
  struct Queued {
    sched::BrickId brick;
    std::uint16_t attempt;
    sched::CopyKind kind;
  };
  std::deque<Queued> queue;
  AgentReport report;
  int failures_in_a_row = 0;  // failed jobs since its last tile
  std::string user_id;        // its CURVE public key, when CURVE is on
};

struct Copy {
  std::uint16_t attempt;
  sched::AgentId slot;
};

}  // namespace

class Manager::Impl {
 public:
  const ManagerOptions& options() const { return o_; }
  Impl(const Scene& scene, ManagerOptions options)
      : scene_(scene),
        o_(std::move(options)),
        // Inline mode ships voxels, so it must read them; Shared mode reads only the header.
        // A compressed file is read from a decoded raw copy (host/volume/decoded_copy.h).
        volume_(o_.data == BrickDataMode::Inline ? open_brick_source(scene.volume) : nullptr),
        info_(volume_ ? volume_->info() : read_volume_info(scene.volume)),
        // The camera and the grid alone fix the DAG and the footprints; the window comes later.
        frame_(scene, info_, ValueRange{}),
        grid_(info_.dims, scene.render.brick_size),
        runs_(grid_, run_axis(frame_), o_.run_length),
        dag_(visibility_dag(frame_, grid_, runs_)),
        router_(context_, zmq::socket_type::router) {
    try {
      sched::parse_policy(o_.policy);  // a typo in --policy is refused now, not at the first frame
    } catch (const std::invalid_argument& e) {
      throw Error("--policy " + o_.policy + ": " + e.what());
    }
    for (const auto& ep : o_.bind)
      if (!o_.curve && !o_.insecure && !is_loopback_endpoint(ep))
        throw Error("manager: refusing to bind " + ep +
                    " without CURVE: give --curve keys (brickcast keygen) or --insecure");
    router_.set(zmq::sockopt::linger, 0);
    router_.set(zmq::sockopt::router_mandatory, 0);
    // The largest frame an agent may legitimately send: a tile of the whole image at 16 bytes a
    // pixel, or the survey's brick ranges. A peer sending more is disconnected by ZeroMQ.
    router_.set(
        zmq::sockopt::maxmsgsize,
        std::max<std::int64_t>({std::int64_t(scene.image.width) * scene.image.height * 16,
                                grid_.brick_count() * std::int64_t(proto::kRangeBytes), std::int64_t(1) << 16}));
    if (o_.curve) {
      zap_ = std::make_unique<ZapAuthenticator>(context_, o_.allowed_keys);
      router_.set(zmq::sockopt::curve_server, 1);
      router_.set(zmq::sockopt::curve_secretkey, o_.curve->secret_key);
      router_.set(zmq::sockopt::zap_domain, "brickcast");
    }
    for (const auto& ep : o_.bind) {
      try {
        router_.bind(ep);
      } catch (const zmq::error_t& e) {  // a missing ipc folder, a port in use, a bad address
        throw Error("manager: cannot bind " + ep + ": " + e.what());
      }
      endpoints_.push_back(router_.get(zmq::sockopt::last_endpoint));
    }
    max_tile_pixels_ = std::int64_t(scene.image.width) * scene.image.height;
    scene_json_ = scene_document(scene_).dump();
    if (scene_.window) window_ = ValueRange{(*scene_.window)[0], (*scene_.window)[1]};
    inline_facts();
    if (facts_known()) volume_facts_known();
  }

  void set_scene(const Scene& scene) {
    if (scene_document(scene)["volume"] != scene_document(scene_)["volume"])
      throw Error("manager: the volume cannot change between frames (start a new manager for another volume)");
    if (std::int64_t(scene.image.width) * scene.image.height > max_tile_pixels_)
      throw Error("manager: image " + std::to_string(scene.image.width) + "x" + std::to_string(scene.image.height) +
                  " is larger than the " + std::to_string(max_tile_pixels_) + " pixels the first scene fixed");
    const bool same_grid = scene.render.brick_size == scene_.render.brick_size;
    const bool same_levels = scene.render.lod_max_level == scene_.render.lod_max_level && scene.window == scene_.window;
    if (!same_grid || !same_levels) level_ranges_.clear();  // a level's ranges are per grid, level and window
    scene_ = scene;
    scene_json_ = scene_document(scene_).dump();
    if (!same_grid) {
      grid_ = BrickGrid(info_.dims, scene_.render.brick_size);
      ranges_.reset();  // brick ranges are per brick: asked again (a file read where cached)
      home_.clear();    // other bricks: nobody holds them
    }
    window_ = scene_.window ? std::optional(ValueRange{(*scene_.window)[0], (*scene_.window)[1]}) : default_window_;
    inline_facts();
    // The camera and the grid fix the DAG and the footprints (start_frame rebuilds the rest).
    frame_ = FrameSetup(scene_, info_, window_.value_or(ValueRange{}));
    runs_ = RunGrid(grid_, run_axis(frame_), o_.run_length);  // contract §5.2: the axis follows the view
    dag_ = visibility_dag(frame_, grid_, runs_);
    if (facts_known()) volume_facts_known();
  }

  std::optional<ValueRange> window() const { return window_; }
  const Scene& scene() const { return scene_; }

  const std::vector<std::string>& endpoints() const { return endpoints_; }
  const std::string& public_key() const {
    static const std::string none;
    return o_.curve ? o_.curve->public_key : none;
  }

  int refused_handshakes() const { return zap_ ? zap_->refused() : 0; }
  ManagedFrame render_frame(std::optional<Stripe> stripe, const std::function<bool()>& superseded);
  void dismiss_agents() {
    for (auto& [id, c] : conns_) proto::send(router_, proto::Bye{}, {}, id);
    conns_.clear();
    // The socket closes with linger 0 (an unreachable peer must not hold the exit): a bye still
    // queued then was dropped, and its agent waited out --give-up and exited 1 (seen in
    // CompressedVolume.AnInlineModeManagerShipsBricksFromTheDecodedCopy under load). Half a
    // second is enough to flush the byes and bounds the wait.
    router_.set(zmq::sockopt::linger, 500);
  }

 private:
  double now_s() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }
  // One step of the frame: a message, a tick or a round of heartbeats is handled at one time,
  // and the decisions it leads to are carried out before the next step. The scheduler is told
  // that time and the trace stamps the step's events with it, as the simulator stamps events
  // at one time: a tile dropped on return is traced at its result's time (docs/scheduling.md,
  // trace).
  void begin_step() { step_s_ = std::max(step_s_, now_s()); }
  // Stamps the event with the step's time (the builders' time argument is overwritten).
  void trace(json line) {
    if (!trace_ && !o_.on_event) return;
    line["t"] = step_s_;
    if (trace_) trace_->record(line);
    if (o_.on_event) o_.on_event(line);
  }
  double brick_cost(const Index3& b) const {
    const GridBox c = grid_.cells(b);
    const double full = double(grid_.brick_size()) * double(grid_.brick_size()) * double(grid_.brick_size());
    return double(c.count()) / full;
  }
  // The wire names a run by its first brick (contract §5.2); the scheduler by its run id.
  std::uint32_t first_brick(sched::BrickId r) const { return std::uint32_t(grid_.id(runs_.run(r).first)); }
  // The run a peer's brick id names, or -1 when it is not a run's first brick.
  sched::BrickId run_named(std::uint32_t brick) const {
    if (brick >= std::uint64_t(grid_.brick_count())) return -1;
    const std::int64_t r = runs_.run_of(grid_.index(brick));
    return first_brick(sched::BrickId(r)) == brick ? sched::BrickId(r) : -1;
  }

  // contract §2.1: a scene without its own transfer function waits for the histogram too.
  bool wants_histogram() const { return scene_.histogram_tf && !histogram_; }
  // contract §13: with levels and the empty skip, each level's ranges too (surveyed with the
  // level-0 ones, on the pyramid of the frame's window).
  bool wants_levels() const {
    return scene_.render.skip_empty && scene_.render.lod_max_level > 0 &&
           int(level_ranges_.size()) != scene_.render.lod_max_level;
  }
  bool wants_ranges() const { return scene_.render.skip_empty && (!ranges_ || wants_levels()); }
  bool facts_known() const { return window_ && !wants_ranges() && !wants_histogram(); }
  // Inline mode reads the voxels itself: brick by brick (brick_ranges.h), never the whole volume
  // in one buffer.
  void inline_facts() {
    if (!volume_) return;
    if ((scene_.render.skip_empty && !ranges_) || wants_histogram()) {
      BrickSurvey survey = brick_survey(scene_.volume, *volume_, grid_);
      if (scene_.render.skip_empty) ranges_ = std::move(survey.ranges);
      histogram_ = survey.histogram;
    }
    if (!window_) {
      if (!default_window_) default_window_ = default_window(scene_.volume, *volume_, ranges_ ? &*ranges_ : nullptr);
      window_ = default_window_;
    }
  }
  void volume_facts_known();  // the window (and ranges) are in: the frame terms can be built
  // Asks agents for the window and ranges until one answers (docs/protocol.md, survey); false
  // when `superseded` answered true first.
  bool survey(const std::function<bool()>& superseded);
  void send_survey();
  void on_survey_result(Connection& c, const proto::SurveyResult& m, std::vector<zmq::message_t>& payload);
  void wait_for_agents();  // throws when no agent has been connected for no_agents_timeout_s

  void start_frame(std::optional<Stripe> stripe);
  // Stops the frame in flight: its copies are cancelled on their agents; tiles still on their
  // way carry its frame number and are dropped as late.
  ManagedFrame abandon_frame();
  void send_scene(const std::string& id);  // the frame's scene and terms
  void handle(proto::Received r);
  void on_hello(const std::string& id, const proto::Hello& h, const std::string& user_id);
  void on_scene_ready(Connection& c, const proto::SceneReady& m);
  void join(const std::vector<Connection*>& joining);  // the ready agents' slots enter the scheduler
  void trace_ready(Connection& c);
  void on_tile(Connection& c, const proto::TileResult& t, std::vector<zmq::message_t>& payload);
  void on_failed(Connection& c, const proto::Failed& f, std::vector<zmq::message_t>& payload);
  // `peer_key`: the CURVE key of a peer not (or no longer) connected, to ban it by key too.
  void misbehaved(const std::string& id, const std::string& why, const std::string& peer_key = {});
  void drop(const std::string& id, const char* why, bool farewell = true);
  void heartbeats();
  // The one event loop step of the survey and of a frame: waits up to `wait` for messages,
  // handles every one that is there, and sends heartbeats when `next_heartbeat` is due.
  void serve_socket(std::chrono::milliseconds wait, Clock::time_point& next_heartbeat);
  // Ends the frame's trace and closes it, if one is written: its makespan is the last composite's
  // time, as in the simulator (the image is then complete), and `wall_s` the frame's whole time
  // (its image read back too); an abandoned frame's makespan is when it was abandoned.
  void close_trace(double makespan, double wall_s);
  void feed(const sched::Event& e);
  void carry_out();
  // `alpha`: the accumulated alpha over the brick's rect, when it is known (else empty).
  void send_job(sched::BrickId b, sched::AgentId slot, sched::CopyKind kind, const std::vector<float>& alpha);
  // Bookkeeping of one copy leaving an agent (answered, failed, cancelled, lost), with the
  // busy / ready agent states the trace shows.
  void copy_gone(Connection* c, sched::BrickId b, std::uint16_t attempt);

  Scene scene_;
  ManagerOptions o_;
  std::shared_ptr<const VolumeSource> volume_;  // Inline mode only
  VolumeInfo info_;
  std::optional<ValueRange> window_;          // the frame's: the scene's or default_window_
  std::optional<ValueRange> default_window_;  // contract §1, surveyed (or read, Inline) once
  std::int64_t max_tile_pixels_ = 0;
  FrameSetup frame_;
  BrickGrid grid_;
  RunGrid runs_;  // contract §5.2: what the scheduler calls bricks are runs of grid_'s bricks
  sched::VisibilityDag dag_;
  zmq::context_t context_;
  std::unique_ptr<ZapAuthenticator> zap_;
  zmq::socket_t router_;
  std::vector<std::string> endpoints_;
  std::string scene_json_, terms_json_;
  std::optional<std::vector<BrickValueRange>> ranges_;      // with render.skip_empty
  std::vector<std::vector<BrickValueRange>> level_ranges_;  // with it and levels (§13): [l - 1] is level l
  std::optional<ValueHistogram> histogram_;                 // for a scene's histogram_tf (any brick size)
  std::uint32_t survey_id_ = 0;
  // The agents asked for the survey (routing ids), and when another is asked too: one that
  // heartbeats but never answers must not hold the manager for ever.
  std::vector<std::string> survey_agents_;
  Clock::time_point survey_next_ask_{};
  double survey_hedge_s_ = 0;
  bool surveying(const std::string& id) const {
    return std::find(survey_agents_.begin(), survey_agents_.end(), id) != survey_agents_.end();
  }
  std::string survey_error_;                // the last agent's reason for failing it
  std::array<int, 2> survey_counts_{0, 0};  // malformed messages and agents lost while surveying
  std::optional<Stripe> stripe_;            // this frame's rows, when striped

  std::uint32_t frame_id_ = 0;
  Clock::time_point t0_;
  double step_s_ = 0;  // the time of the step being handled (begin_step), seconds from t0_
  double last_composite_s_ = 0;
  std::unique_ptr<sched::Scheduler> scheduler_;
  std::unique_ptr<Compositor> compositor_;
  std::unique_ptr<TraceFile> trace_;
  std::map<std::string, Connection> conns_;
  std::set<std::string> banned_;  // routing ids dropped for misbehaving
  std::vector<Connection*> slot_owner_;
  std::vector<std::vector<Copy>> copies_;  // per brick, outstanding
  std::vector<std::uint16_t> attempts_;
  std::vector<int> failures_;
  std::vector<std::set<int>> failed_on_;  // per brick, the agents (by index) it failed on
  // A returned tile, held until the DAG lets it be composited: its pixels stay in the message
  // they came in, so neither the check nor the blend copies them first.
  struct HeldTile {
    TileRect rect;
    TileFormat format;
    zmq::message_t bytes;
    TileView view() const { return {rect, format, {static_cast<const std::byte*>(bytes.data()), bytes.size()}}; }
  };
  std::vector<std::optional<HeldTile>> held_;
  std::vector<double> speed_scratch_;  // on_tile's median, kept to spare an allocation a tile
  std::vector<TileRect> rects_;        // per run: the union of the footprints of the bricks it renders
  // Per run: the bricks it renders, front to back (contract §5.2), their cost, and the skip mask
  // of its job (bricks offscreen or empty: bit i for brick i along the run's axis).
  std::vector<std::vector<Index3>> run_bricks_;
  std::vector<double> run_cost_;
  std::vector<std::uint64_t> run_skip_;
  std::vector<int> held_opaque_;  // per run: of its held tile's bricks, those the agent skipped as opaque
  std::vector<sched::Decision> decisions_;
  ManagedFrame result_;
  int next_agent_index_ = 0;
  // Bricks stay where they are (docs/scheduling.md, affinity): per brick (not run), the index of the
  // agent whose tile was used last (sched::kNoGroup: none yet), and what reading a brick an
  // agent did not hold has cost so far (the scheduler's fetch_s).
  std::vector<std::int32_t> home_;
  double fetch_seconds_ = 0;
  int fetches_ = 0;
  Clock::time_point no_agents_since_;
  std::string frame_error_;
  bool started_ = false;  // min_agents have been ready this frame
  int finished_ = 0;      // bricks composited or skipped
  int in_flight_ = 0;     // copies outstanding on agents
};

namespace {
// contract §13 in distributed frames: each agent reads its bricks from its own pyramid of the
// volume; inline bricks would be the manager's reads of that pyramid, and it reads no voxel.
const Scene& checked_lod(const Scene& scene, const ManagerOptions& o) {
  if (scene.render.lod_max_level > 0 && o.data == BrickDataMode::Inline)
    throw Error(
        "render.lod_max_level: levels of detail (contract §13) need shared brick data (agents read their own "
        "pyramid); use --data shared, or set render.lod_max_level to 0");
  return scene;
}
}  // namespace

Manager::Manager(const Scene& scene, ManagerOptions options)
    : impl_(std::make_unique<Impl>(checked_lod(scene, options), std::move(options))) {}
Manager::~Manager() = default;
const std::vector<std::string>& Manager::endpoints() const { return impl_->endpoints(); }
const std::string& Manager::public_key() const { return impl_->public_key(); }
int Manager::refused_handshakes() const { return impl_->refused_handshakes(); }
ManagedFrame Manager::render_frame(std::optional<Stripe> stripe, const std::function<bool()>& superseded) {
  return impl_->render_frame(stripe, superseded);
}
void Manager::set_scene(const Scene& scene) { impl_->set_scene(checked_lod(scene, impl_->options())); }
std::optional<ValueRange> Manager::window() const { return impl_->window(); }
const Scene& Manager::scene() const { return impl_->scene(); }
void Manager::dismiss_agents() { impl_->dismiss_agents(); }

void Manager::Impl::volume_facts_known() {
  if (scene_.histogram_tf) {
    // contract §2.1: resolved here, so agents get plain points and frame_ skips by them.
    resolve_histogram_tf(scene_, *histogram_, *window_);
    scene_json_ = scene_document(scene_).dump();
  }
  frame_ = FrameSetup(scene_, info_, *window_);
}

void Manager::Impl::send_survey() {
  // The longest-connected agent not yet asked. While none has answered, one more is asked after
  // --survey-hedge seconds, then after twice that, and so on; the first answer is taken.
  const Connection* next = nullptr;
  for (const auto& [id, c] : conns_)
    if (!surveying(id) && (!next || c.index < next->index)) next = &c;
  if (!next) return;
  if (survey_agents_.empty()) {
    ++survey_id_;
    survey_hedge_s_ = o_.survey_hedge_s;
  } else {
    spdlog::warn("manager: no survey answer after {:.0f} s: asking another agent too", survey_hedge_s_);
    survey_hedge_s_ *= 2;
  }
  survey_agents_.push_back(next->routing_id);
  survey_next_ask_ =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(survey_hedge_s_));
  proto::Survey s;
  s.id = survey_id_;
  s.want_window = !window_;
  s.want_ranges = wants_ranges();
  s.want_histogram = wants_histogram();
  s.levels = std::uint8_t(wants_levels() ? scene_.render.lod_max_level : 0);
  std::vector<zmq::message_t> payload;
  payload.push_back(frame_of(scene_json_));
  proto::send(router_, s, std::move(payload), next->routing_id);
  std::string what = s.want_window ? "window" : "";
  for (const auto& [want, name] : {std::pair{s.want_ranges, "brick ranges"}, {s.want_histogram, "histogram"}})
    if (want) what += (what.empty() ? "" : ", ") + std::string(name);
  spdlog::info("manager: asked {} for the volume's {}", next->report.name, what);
}

bool Manager::Impl::survey(const std::function<bool()>& superseded) {
  result_ = ManagedFrame{};  // what goes wrong while surveying is reported with the first frame
  no_agents_since_ = Clock::now();
  auto next_heartbeat = Clock::now();
  while (!facts_known()) {
    if (!frame_error_.empty()) throw Error(frame_error_);
    if (superseded && superseded()) return false;
    std::erase_if(survey_agents_, [&](const std::string& id) { return !conns_.count(id); });
    if (survey_agents_.empty() || Clock::now() >= survey_next_ask_) send_survey();
    serve_socket(std::chrono::milliseconds(100), next_heartbeat);
    wait_for_agents();
  }
  volume_facts_known();
  survey_counts_ = {result_.malformed, result_.agents_lost};
  return true;
}

void Manager::Impl::on_survey_result(Connection& c, const proto::SurveyResult& m,
                                     std::vector<zmq::message_t>& payload) {
  if (!surveying(c.routing_id) || m.id != survey_id_) return;  // an answer we no longer wait for
  auto bytes = [](const zmq::message_t& f) { return std::span(static_cast<const std::byte*>(f.data()), f.size()); };
  proto::SurveyCheck checked = proto::check_survey_result(
      m, bytes(payload[0]), bytes(payload[1]), bytes(payload[2]),
      {!window_, wants_ranges(), wants_histogram(), wants_levels() ? scene_.render.lod_max_level : 0}, grid_);
  if (!checked.answer) return misbehaved(c.routing_id, checked.error);
  proto::SurveyAnswer& a = *checked.answer;
  if (a.window) default_window_ = window_ = a.window;
  if (a.ranges) ranges_ = std::move(a.ranges);
  if (!a.level_ranges.empty()) level_ranges_ = std::move(a.level_ranges);
  if (a.histogram) histogram_ = a.histogram;
  spdlog::info("manager: {} surveyed the volume", c.report.name);
  survey_agents_.clear();
}

void Manager::Impl::wait_for_agents() {
  if (!conns_.empty()) {
    no_agents_since_ = Clock::now();
    return;
  }
  if (o_.no_agents_timeout_s > 0 &&
      Clock::now() - no_agents_since_ > std::chrono::duration<double>(o_.no_agents_timeout_s))
    throw Error(
        "manager: no agents connected to " + endpoints_.front() + " for " +
        std::to_string(int(o_.no_agents_timeout_s)) + " s; start agents with: brickcast agent --connect " +
        endpoints_.front() +
        (survey_error_.empty() ? std::string() : " (the last one could not read the volume: " + survey_error_ + ")"));
}

void Manager::Impl::start_frame(std::optional<Stripe> stripe) {
  stripe_ = stripe;
  terms_json_ = write_frame_terms({o_.data, *window_, info_, stripe_}).dump();  // agents learn the stripe's rows
  ++frame_id_;
  t0_ = Clock::now();
  step_s_ = last_composite_s_ = 0;
  no_agents_since_ = t0_;
  result_ = ManagedFrame{};
  result_.malformed = std::exchange(survey_counts_[0], 0);
  result_.agents_lost = std::exchange(survey_counts_[1], 0);
  result_.output.stats.bricks_at_level.assign(std::size_t(scene_.render.lod_max_level) + 1, 0);
  finished_ = 0;
  in_flight_ = 0;
  started_ = false;
  const auto n = static_cast<std::size_t>(dag_.brick_count());
  copies_.assign(n, {});
  attempts_.assign(n, 0);
  failures_.assign(n, 0);
  failed_on_.assign(n, {});
  held_.clear();
  held_.resize(n);
  rects_.resize(n);
  sched::SchedulerConfig cfg;
  cfg.policy = sched::parse_policy(o_.policy);  // checked in the constructor
  cfg.brick_cost.resize(n);
  cfg.tile_bytes.resize(n);
  run_bricks_.assign(n, {});
  run_cost_.assign(n, 0);
  run_skip_.assign(n, 0);
  held_opaque_.assign(n, 0);
  // Bricks whose footprint misses the image, or whose values the transfer function makes
  // transparent, have nothing to render (contract §7): a run renders the others, and a run
  // with none is skipped at once.
  std::vector<const char*> skip_reason(n, nullptr);
  for (std::size_t r = 0; r < n; ++r) {
    const BrickRun run = runs_.run(static_cast<std::int64_t>(r));
    rects_[r] = {};
    double all_cost = 0;
    bool any_onscreen = false;
    for (const Index3& b : bricks_in_order(frame_, grid_, run)) {
      TileRect rect = tile_footprint(frame_, grid_, b);
      if (stripe_) rect = clip_to_stripe(rect, *stripe_);
      all_cost += brick_cost(b);
      const std::uint64_t bit = std::uint64_t(1) << (b[run.axis] - run.first[run.axis]);
      if (rect.empty()) {
        ++result_.output.stats.bricks_offscreen;
        run_skip_[r] |= bit;
        continue;
      }
      any_onscreen = true;
      // contract §13: a brick at a coarser level is skipped on that level's ranges, as in process.
      const int level = brick_lod_level(frame_, grid_, b);
      const std::vector<BrickValueRange>* level_ranges =
          level == 0 ? (ranges_ ? &*ranges_ : nullptr)
                     : (level_ranges_.size() >= std::size_t(level) ? &level_ranges_[std::size_t(level - 1)] : nullptr);
      if (level_ranges && brick_is_empty(*level_ranges, grid_, b, frame_)) {
        ++result_.output.stats.bricks_skipped_empty;
        run_skip_[r] |= bit;
        continue;
      }
      run_bricks_[r].push_back(b);
      ++result_.output.stats.bricks_at_level[std::size_t(level)];  // given to agents at that level
      run_cost_[r] += brick_cost(b);
      rects_[r] = rect_union(rects_[r], rect);
    }
    if (run_bricks_[r].empty()) skip_reason[r] = any_onscreen ? "empty" : "offscreen";
    cfg.brick_cost[r] = run_bricks_[r].empty() ? all_cost : run_cost_[r];
    cfg.tile_bytes[r] = std::uint64_t(rects_[r].pixel_count()) * bytes_per_pixel(scene_.render.tile_format);
  }
  cfg.held_budget_bytes = o_.held_budget_bytes;
  // Shared mode: an agent keeps the bricks it read (agent_process.h cache_bytes). Inline bricks
  // are shipped with every job, so nobody holds them. The first frame has no homes: its
  // decisions are those of a scheduler without affinity. Homes are kept per brick, so they
  // outlive a change of run axis: a run's home is the agent holding most of its bricks (the
  // front one's on a tie).
  const auto bricks = static_cast<std::size_t>(grid_.brick_count());
  if (home_.size() != bricks) home_.assign(bricks, sched::kNoGroup);
  if (o_.affinity && o_.data == BrickDataMode::Shared &&
      std::any_of(home_.begin(), home_.end(), [](std::int32_t g) { return g != sched::kNoGroup; })) {
    cfg.home.assign(n, sched::kNoGroup);
    for (std::size_t r = 0; r < n; ++r) {
      std::map<std::int32_t, int> votes;
      int best = 0;
      for (const Index3& b : run_bricks_[r]) {
        const std::int32_t h = home_[std::size_t(grid_.id(b))];
        if (h == sched::kNoGroup) continue;
        if (++votes[h] > best) best = votes[h], cfg.home[r] = h;
      }
    }
    cfg.fetch_s = fetches_ > 0 ? fetch_seconds_ / fetches_ : 0.0;
  }
  scheduler_ = std::make_unique<sched::Scheduler>(dag_, cfg);
  slot_owner_.clear();
  // Made once: a Vulkan context per frame (or per stripe) would cost a device creation each.
  if (!compositor_) {
    if (o_.compositor == "vulkan")
      compositor_ = make_vulkan_compositor(VulkanContext::create(o_.device));
    else
      compositor_ = std::make_unique<CpuCompositor>();
  }
  compositor_->begin(scene_.image.width, stripe_ ? stripe_->rows : scene_.image.height);
  if (!o_.trace_path.empty()) {
    trace_ = std::make_unique<TraceFile>(o_.trace_path);
    json start{{"event", "start"},
               {"t", 0.0},
               {"grid", dag_.shape().counts},
               {"policy", o_.policy},
               {"agents", json::array()},
               {"tile_bytes", cfg.tile_bytes},
               {"brick_cost", cfg.brick_cost},
               {"held_tile_budget_bytes", o_.held_budget_bytes},
               {"max_copies", sched::Scheduler::max_copies()}};
    if (!cfg.home.empty()) {  // affinity (docs/scheduling.md): who holds each brick, and a read's cost
      start["home"] = cfg.home;
      start["fetch_s"] = cfg.fetch_s;
    }
    const Camera& cam = scene_.camera;
    if (cam.projection == Camera::Projection::Orthographic) {
      start["direction"] = {frame_.rays.frame().forward.x, frame_.rays.frame().forward.y,
                            frame_.rays.frame().forward.z};
    } else {
      // In the units of the DAG's cells: bricks, or runs on the run axis (contract §5.2).
      std::array<double, 3> eye{};
      for (int a = 0; a < 3; ++a)
        eye[a] = (cam.eye[a] - frame_.volume.origin[a]) / frame_.volume.spacing[a] /
                 (double(grid_.brick_size()) * (a == runs_.axis() ? runs_.length() : 1));
      start["eye"] = eye;
    }
    if (runs_.length() > 1) {
      start["run_length"] = runs_.length();
      start["run_axis"] = runs_.axis();
    }
    trace_->record(start);
  }
  result_.run_length = runs_.length();
  result_.run_axis = runs_.axis();
  for (std::size_t r = 0; r < n; ++r) {
    if (!skip_reason[r]) continue;
    trace(sched::trace::skip(0, static_cast<sched::BrickId>(r), skip_reason[r]));
    ++finished_;
    feed(sched::Event::skipped(static_cast<sched::BrickId>(r)));
  }
  // Agents still connected from an earlier frame get the scene again.
  for (auto& [id, c] : conns_) {
    c.ready = false;
    c.slots.clear();
    c.queue.clear();
    c.report.jobs = c.report.copies = 0;
    c.report.busy_seconds = 0;
    c.report.samples = 0;
    c.report.setup_seconds = c.report.load_seconds = 0;
    c.report.read_bytes = 0;
    c.report.bricks_read = 0;
    send_scene(id);
  }
}

void Manager::Impl::send_scene(const std::string& id) {
  std::vector<zmq::message_t> payload;
  payload.push_back(frame_of(scene_json_));
  payload.push_back(frame_of(terms_json_));
  proto::send(router_, proto::Scene{frame_id_}, std::move(payload), id);
}

ManagedFrame Manager::Impl::render_frame(std::optional<Stripe> stripe, const std::function<bool()>& superseded) {
  if (!facts_known() && !survey(superseded)) {
    ManagedFrame abandoned;
    abandoned.superseded = true;
    return abandoned;
  }
  start_frame(stripe);
  Progress progress(o_.progress, o_.log_progress, dag_.brick_count());
  auto next_heartbeat = Clock::now();
  carry_out();
  while (!scheduler_->done()) {
    if (!frame_error_.empty()) throw Error(frame_error_);
    if (superseded && superseded()) return abandon_frame();
    const auto now = Clock::now();
    auto wake = next_heartbeat;
    if (const auto w = scheduler_->next_wakeup()) {
      const auto at = t0_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(*w));
      wake = std::min(wake, at);
    }
    serve_socket(std::clamp(std::chrono::duration_cast<std::chrono::milliseconds>(wake - now),
                            std::chrono::milliseconds(0), std::chrono::milliseconds(100)),
                 next_heartbeat);
    begin_step();
    scheduler_->tick(step_s_, decisions_);
    carry_out();
    progress.update(now_s(), finished_, in_flight_, static_cast<int>(conns_.size()));
    if (o_.on_progress) o_.on_progress(finished_, dag_.brick_count());
    wait_for_agents();
  }
  progress.finish(now_s());
  result_.output.image = compositor_->finish();
  FrameStats& st = result_.output.stats;
  st.wall_seconds = now_s();
  st.bricks_total = grid_.brick_count();
  st.renderer = "distributed";
  st.compositor = compositor_->name();
  st.device = std::to_string(conns_.size()) + " agents";
  result_.backups = scheduler_->backup_count();
  result_.rescues = scheduler_->rescue_count();
  result_.peak_held_bytes = scheduler_->peak_held_bytes();
  result_.drops = scheduler_->drop_count();
  result_.wasted_agent_seconds = scheduler_->dropped_agent_seconds();
  for (auto& [id, c] : conns_) result_.agents.push_back(c.report);
  std::sort(result_.agents.begin(), result_.agents.end(), [](auto& a, auto& b) { return a.name < b.name; });
  close_trace(last_composite_s_, st.wall_seconds);
  return std::move(result_);
}

void Manager::Impl::serve_socket(std::chrono::milliseconds wait, Clock::time_point& next_heartbeat) {
  zmq::pollitem_t items[] = {{router_.handle(), 0, ZMQ_POLLIN, 0}};
  proto::poll(items, 1, wait);
  // The drain is bounded in time: one peer sending as fast as it can would otherwise keep it going
  // for ever, the scheduler would never tick, and the agents, hearing no heartbeat, would take
  // the manager for gone.
  const auto drain_until = std::min(next_heartbeat, Clock::now() + std::chrono::milliseconds(50));
  if (items[0].revents & ZMQ_POLLIN)
    while (Clock::now() < drain_until && proto::has_message(router_)) {
      handle(proto::receive(router_, true));
      carry_out();  // within the message's step: its decisions are traced at its time
    }
  if (Clock::now() >= next_heartbeat) {
    heartbeats();
    carry_out();
    next_heartbeat =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.heartbeat_s));
  }
}

void Manager::Impl::close_trace(double makespan, double wall_s) {
  if (!trace_) return;
  json end = sched::trace::end(makespan);
  end["wall_s"] = wall_s;
  trace_->record(end);
  trace_->commit();
  trace_.reset();
}

ManagedFrame Manager::Impl::abandon_frame() {
  begin_step();
  for (std::size_t b = 0; b < copies_.size(); ++b) {
    for (const Copy& cp : copies_[b]) {
      Connection* c = slot_owner_[cp.slot];
      if (!c) continue;
      proto::send(router_, proto::Cancel{frame_id_, first_brick(sched::BrickId(b)), cp.attempt}, {}, c->routing_id);
      trace(sched::trace::cancel(0, static_cast<sched::BrickId>(b), c->index));
    }
    copies_[b].clear();
  }
  for (auto& [id, c] : conns_) {
    c.queue.clear();
    c.slots.clear();  // they rejoin the next frame's scheduler when they have its scene
    c.ready = false;
  }
  slot_owner_.clear();
  in_flight_ = 0;
  for (auto& h : held_) h.reset();
  scheduler_.reset();  // until the next frame starts, its tiles are late and jobs unanswerable
  close_trace(step_s_, step_s_);
  ManagedFrame abandoned = std::move(result_);
  abandoned.superseded = true;
  abandoned.output.stats.wall_seconds = now_s();
  for (auto& [id, c] : conns_) abandoned.agents.push_back(c.report);
  return abandoned;
}

void Manager::Impl::handle(proto::Received r) {
  if (banned_.count(r.routing_id)) return;
  begin_step();
  if (!r.envelope) {
    misbehaved(r.routing_id, r.error, r.user_id);
    return;
  }
  proto::Envelope& e = *r.envelope;
  if (const auto* h = std::get_if<proto::Hello>(&e.message)) {
    on_hello(e.routing_id, *h, r.user_id);
    return;
  }
  // Before the first frame starts (a survey) there is no scene, job or tile to answer.
  if (!scheduler_ &&
      (std::holds_alternative<proto::SceneReady>(e.message) || std::holds_alternative<proto::TileResult>(e.message)))
    return;
  if (const auto* f = std::get_if<proto::Failed>(&e.message);
      f && !scheduler_ && f->brick != proto::Failed::kSurveyFailure && f->brick != proto::Failed::kSceneFailure)
    return;
  const auto it = conns_.find(e.routing_id);
  if (it == conns_.end()) return;  // a peer we dropped or never greeted: it will time out and say hello again
  Connection& c = it->second;
  c.last_heard = Clock::now();
  if (c.silent) {
    c.silent = false;
    spdlog::info("manager: agent-{} answers again", c.index);
    for (sched::AgentId s : c.slots) feed(sched::Event::resumed(s));
    trace(c.queue.empty() ? sched::trace::agent(0, c.index, "ready") : busy_event(c.index, c.queue.front().kind));
  }
  std::visit(
      [&](auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, proto::SurveyResult>)
          on_survey_result(c, m, e.payload);
        else if constexpr (std::is_same_v<T, proto::SceneReady>)
          on_scene_ready(c, m);
        else if constexpr (std::is_same_v<T, proto::TileResult>)
          on_tile(c, m, e.payload);
        else if constexpr (std::is_same_v<T, proto::Failed>)
          on_failed(c, m, e.payload);
        else if constexpr (std::is_same_v<T, proto::Bye>)
          drop(e.routing_id, "said bye");
        else if constexpr (std::is_same_v<T, proto::Heartbeat>) {
        } else
          misbehaved(e.routing_id, std::string("unexpected ") + proto::type_name(proto::Message(m)) + " from an agent");
      },
      e.message);
}

void Manager::Impl::on_hello(const std::string& id, const proto::Hello& h, const std::string& user_id) {
  if (conns_.count(id)) drop(id, "said hello twice");
  Connection c;
  c.index = next_agent_index_++;
  c.routing_id = id;
  c.hello = h;
  c.user_id = user_id;
  c.last_heard = Clock::now();
  c.report.name = "agent-" + std::to_string(c.index) + " (" + proto::printable(h.device, 64) + ")";
  c.report.kind = h.kind == proto::AgentKind::Vulkan ? "vulkan" : "cpu";
  c.report.pid = h.pid;
  spdlog::info("manager: {} joined (pid {}), {} in flight", c.report.name, h.pid, h.inflight);
  conns_.emplace(id, std::move(c));
  if (scheduler_) send_scene(id);  // else the frame has not started: start_frame sends it
}

void Manager::Impl::on_scene_ready(Connection& c, const proto::SceneReady& m) {
  if (m.frame != frame_id_ || c.ready) return;
  c.ready = true;
  const int ready =
      static_cast<int>(std::count_if(conns_.begin(), conns_.end(), [](auto& kv) { return kv.second.ready; }));
  if (!started_ && ready < o_.min_agents) return;  // joined together once enough are ready
  std::vector<Connection*> joining;
  if (!started_) {
    started_ = true;
    for (auto& [id, other] : conns_)
      if (other.ready && &other != &c) joining.push_back(&other);
  }
  joining.push_back(&c);
  join(joining);
}

void Manager::Impl::join(const std::vector<Connection*>& joining) {
  // Together, in one dispatch: every agent of the pool is there when the first brick is placed
  // (the one that holds it from the last frame among them).
  std::vector<sched::Event> joins;
  for (Connection* c : joining) {
    // One scheduler agent per job the agent may hold: pipelining without a second model.
    const int slots = std::clamp<int>(c->hello.inflight, 1, 16);
    for (int i = 0; i < slots; ++i) {
      const auto slot = static_cast<sched::AgentId>(slot_owner_.size());
      slot_owner_.push_back(c);
      c->slots.push_back(slot);
      // A silent agent joins paused: no work for it. Its slots are one group: they hold the same bricks.
      joins.push_back(sched::Event::joined(slot, 1.0 * slots, c->silent, c->index));
    }
  }
  if (scheduler_) scheduler_->handle_all(step_s_, joins, decisions_);
  for (Connection* c : joining) trace_ready(*c);
}

void Manager::Impl::trace_ready(Connection& c) {
  const int slots = int(c.slots.size());
  // A silent agent joins paused (join): the trace says so, and a checker allows it no job.
  json ready = sched::trace::agent(0, c.index, c.silent ? "silent" : "ready");
  ready["inflight"] = slots;
  ready["name"] = c.report.name;
  ready["pid"] = c.report.pid;
  trace(ready);
}

void Manager::Impl::send_job(sched::BrickId b, sched::AgentId slot, sched::CopyKind kind,
                             const std::vector<float>& alpha) {
  Connection* c = slot_owner_[slot];
  proto::Job job;
  job.frame = frame_id_;
  job.brick = first_brick(b);  // contract §5.2: the run, by its first brick, axis and length
  job.run_axis = static_cast<std::uint8_t>(runs_.axis());
  job.run_length = static_cast<std::uint16_t>(runs_.run(b).length);
  job.skip = run_skip_[b];
  job.attempt = ++attempts_[b];
  job.rect = rects_[b];
  std::vector<zmq::message_t> payload;
  if (!alpha.empty()) {
    job.has_alpha = true;
    payload.emplace_back(alpha.data(), alpha.size() * sizeof(float));
  }
  if (o_.data == BrickDataMode::Inline) {
    // The voxels of the bricks it renders, one after another along the run's axis.
    std::vector<Index3> along = run_bricks_[b];
    const int axis = runs_.axis();
    std::sort(along.begin(), along.end(), [&](const Index3& x, const Index3& y) { return x[axis] < y[axis]; });
    std::vector<std::byte> voxels;
    for (const Index3& i : along) {
      const BrickData d = load_brick(*volume_, grid_, i, frame_.ghost);
      voxels.insert(voxels.end(), d.voxels.begin(), d.voxels.end());
    }
    job.inline_voxels = true;
    result_.shipped_bytes += voxels.size();
    payload.emplace_back(voxels.data(), voxels.size());
  }
  proto::send(router_, job, std::move(payload), c->routing_id);
  ++result_.jobs_sent;
  copies_[b].push_back({job.attempt, slot});
  ++in_flight_;
  ++c->report.copies;
  c->queue.push_back({b, job.attempt, kind});
  json sent = sched::trace::send(0, b, c->index, int(copies_[b].size()) - 1, kind);
  sent["slot"] = slot;
  sent["attempt"] = job.attempt;
  trace(sent);
  if (c->queue.size() == 1) trace(busy_event(c->index, kind));  // after the send: busy with this job
}

void Manager::Impl::on_tile(Connection& c, const proto::TileResult& t, std::vector<zmq::message_t>& payload) {
  if (t.frame != frame_id_) {
    ++result_.late_results;
    return;
  }
  const sched::BrickId b = run_named(t.brick);
  if (b < 0) return misbehaved(c.routing_id, "tile for unknown brick " + std::to_string(t.brick));
  ++result_.tiles_received;
  auto& copies = copies_[b];
  const auto copy = std::find_if(copies.begin(), copies.end(),
                                 [&](const Copy& cp) { return cp.attempt == t.attempt && slot_owner_[cp.slot] == &c; });
  if (copy == copies.end()) {
    // A late copy (another won, or its agent was given up on) or a duplicate: (frame, brick, attempt) decides.
    if (t.attempt == 0 || t.attempt > attempts_[b]) return misbehaved(c.routing_id, "tile for an attempt never sent");
    ++result_.late_results;
    return;
  }
  if (t.format != scene_.render.tile_format) return misbehaved(c.routing_id, "tile in the wrong format");
  // contract §5: the footprint (§5.2: of the run), or the part of it an agent cropped its
  // transparent border from.
  if (!rect_within(t.rect, rects_[b])) return misbehaved(c.routing_id, "tile rect is not within the brick's footprint");
  const std::size_t expected = std::size_t(t.rect.pixel_count()) * bytes_per_pixel(t.format);
  if (payload[0].size() != expected)
    return misbehaved(c.routing_id, "tile payload of " + std::to_string(payload[0].size()) + " bytes, expected " +
                                        std::to_string(expected));
  HeldTile tile{t.rect, t.format, std::move(payload[0])};
  if (!tile.view().values_within(0.0f, 1.0001f))
    return misbehaved(c.routing_id, "tile pixel out of [0, 1] or not finite");
  const sched::AgentId slot = copy->slot;
  copies.erase(copy);
  c.failures_in_a_row = 0;
  const double render_s = t.render_us * 1e-6;
  // Paid whether or not this copy's tile is the one used.
  c.report.setup_seconds += t.setup_us * 1e-6;
  c.report.read_bytes += t.read_bytes;
  if (t.read_bytes > 0) {
    c.report.bricks_read += std::max<int>(1, t.bricks_read);
    c.report.load_seconds += t.load_us * 1e-6;
    fetch_seconds_ += t.load_us * 1e-6;
    ++fetches_;
  }
  c.report.busy_seconds += render_s;
  c.report.samples += t.samples;
  result_.output.stats.samples += t.samples;
  result_.output.stats.render_seconds += render_s;
  // Online speed: seconds per unit brick cost, the median of what this agent has returned.
  const double measured = render_s / std::max(1e-9, run_cost_[b]);
  if (c.seconds_per_cost.size() < kSpeedWindow)
    c.seconds_per_cost.push_back(measured);
  else
    c.seconds_per_cost[std::exchange(c.next_speed, (c.next_speed + 1) % kSpeedWindow)] = measured;
  speed_scratch_.assign(c.seconds_per_cost.begin(), c.seconds_per_cost.end());
  std::nth_element(speed_scratch_.begin(), speed_scratch_.begin() + speed_scratch_.size() / 2, speed_scratch_.end());
  const double spc = std::max(1e-6, speed_scratch_[speed_scratch_.size() / 2]) * double(c.slots.size());
  json returned = sched::trace::result(0, b, c.index);
  returned["slot"] = slot;
  returned["render_s"] = render_s;
  trace(returned);
  copy_gone(&c, b, t.attempt);  // after the result: the agent's next job starts once this one is back
  if (!held_[b]) {
    held_[b] = std::move(tile);
    for (const Index3& i : run_bricks_[b]) {
      std::int32_t& home = home_[std::size_t(grid_.id(i))];
      if (home == c.index) ++result_.bricks_at_home;
      home = c.index;
    }
    ++c.report.jobs;
    // The agent skipped those of the run's bricks it found opaque (contract §7.2).
    const int opaque = std::min<int>(t.bricks_opaque, int(run_bricks_[b].size()));
    result_.output.stats.bricks_rendered += std::int64_t(run_bricks_[b].size()) - opaque;
    result_.output.stats.bricks_skipped_opaque += opaque;
    held_opaque_[b] = opaque;
    feed(sched::Event::result(b, slot));
  } else {
    // Another copy's tile is held already. This is still this slot's result: told as a result
    // the scheduler ignores it when it knows the brick returned, and takes it as the brick's
    // return when it does not. Told as `ready` it would put the brick back in the queue, and
    // with the tile held here every later copy would do the same: a brick sent forever (found
    // by tools/soak.sh: 64,000 attempts of one brick).
    ++result_.late_results;
    feed(sched::Event::result(b, slot));
  }
  for (sched::AgentId s : c.slots) feed(sched::Event::speed(s, spc));
}

void Manager::Impl::on_failed(Connection& c, const proto::Failed& f, std::vector<zmq::message_t>& payload) {
  const std::string why = proto::printable(payload[0].to_string_view());
  if (f.brick == proto::Failed::kSurveyFailure) {
    if (!surveying(c.routing_id) || f.frame != survey_id_) return;
    spdlog::error("manager: {} cannot survey the volume: {}", c.report.name, why);
    survey_error_ = why;
    drop(c.routing_id, "cannot read the volume");  // the next agent is asked
    return;
  }
  if (f.brick == proto::Failed::kSceneFailure) {
    spdlog::error("manager: {} cannot load the scene: {}", c.report.name, why);
    drop(c.routing_id, "cannot load the scene");
    return;
  }
  if (!scheduler_ || f.frame != frame_id_) return;
  const sched::BrickId b = run_named(f.brick);
  if (b < 0) return;
  auto& copies = copies_[b];
  const auto copy = std::find_if(copies.begin(), copies.end(),
                                 [&](const Copy& cp) { return cp.attempt == f.attempt && slot_owner_[cp.slot] == &c; });
  if (copy == copies.end()) return;
  const sched::AgentId slot = copy->slot;
  copies.erase(copy);
  spdlog::warn("manager: brick {} attempt {} failed on {}: {}", b, f.attempt, c.report.name, why);
  trace({{"event", "failed"}, {"brick", b}, {"agent", c.index}, {"error", why}});
  copy_gone(&c, b, f.attempt);
  ++failures_[b];
  failed_on_[b].insert(c.index);
  // An agent that fails every job, however fast, must not use up a brick's attempts while
  // healthy agents wait: after max_attempts failures in a row it is given up on, and a brick
  // fails the frame only once it failed on two agents (or on the only one there is).
  const bool agent_broken = ++c.failures_in_a_row >= o_.max_attempts && conns_.size() > 1;
  if (failures_[b] >= o_.max_attempts && (failed_on_[b].size() >= 2 || conns_.size() == 1)) {
    const Index3 i = grid_.index(f.brick);
    const int length = runs_.run(b).length;
    frame_error_ =
        (length > 1 ? "the run of " + std::to_string(length) + " bricks from brick " : std::string("brick ")) +
        std::to_string(f.brick) + " (" + std::to_string(i[0]) + ", " + std::to_string(i[1]) + ", " +
        std::to_string(i[2]) + ") failed on " + std::to_string(failures_[b]) + " attempts; last error: " + why;
    return;
  }
  if (agent_broken) {
    spdlog::error("manager: {} failed {} jobs in a row; giving up on it", c.report.name, c.failures_in_a_row);
    drop(c.routing_id, "fails every job");
    return;
  }
  feed(sched::Event::ready(slot));
}

void Manager::Impl::misbehaved(const std::string& id, const std::string& why, const std::string& peer_key) {
  ++result_.malformed;
  const auto it = conns_.find(id);
  spdlog::warn("manager: dropping {}: {}", it == conns_.end() ? std::string("an unknown peer") : it->second.report.name,
               why);
  banned_.insert(id);
  // With CURVE the key is banned too: a reconnect gets a new routing id but not a new key.
  const std::string& key = it != conns_.end() ? it->second.user_id : peer_key;
  if (zap_ && !key.empty()) zap_->ban(key);
  if (it != conns_.end()) drop(id, "misbehaved");
}

void Manager::Impl::drop(const std::string& id, const char* why, bool farewell) {
  const auto it = conns_.find(id);
  if (it == conns_.end()) return;
  Connection& c = it->second;
  spdlog::warn("manager: {} lost ({})", c.report.name, why);
  ++result_.agents_lost;
  result_.agents.push_back(c.report);
  for (auto& copies : copies_)
    for (auto cp = copies.begin(); cp != copies.end();)
      if (slot_owner_[cp->slot] == &c) {
        cp = copies.erase(cp);
        --in_flight_;
        c.queue.clear();
      } else {
        ++cp;
      }
  trace(sched::trace::agent(0, c.index, "lost"));
  for (sched::AgentId s : c.slots) {
    slot_owner_[s] = nullptr;
    feed(sched::Event::lost(s));
  }
  // An agent that merely went quiet may be a paused machine that comes back: it will say hello
  // again. One that misbehaved or said bye is told to leave.
  if (farewell) proto::send(router_, proto::Bye{}, {}, id);
  conns_.erase(it);
}

void Manager::Impl::heartbeats() {
  begin_step();
  const auto now = Clock::now();
  const auto beat = std::chrono::duration<double>(o_.heartbeat_s);
  std::vector<std::string> lost;
  for (auto& [id, c] : conns_) {
    proto::send(router_, proto::Heartbeat{}, {}, id);
    const auto quiet = now - c.last_heard;
    if (quiet > beat * o_.liveness) {
      lost.push_back(id);
    } else if (!c.silent && quiet > beat * o_.silent_after) {
      c.silent = true;
      ++result_.agents_silent;
      spdlog::warn("manager: {} silent for {:.1f} s", c.report.name, std::chrono::duration<double>(quiet).count());
      trace(sched::trace::agent(0, c.index, "silent"));
      for (sched::AgentId s : c.slots) feed(sched::Event::silent(s));
    }
  }
  for (const auto& id : lost) drop(id, "missed heartbeats", false);
}

void Manager::Impl::copy_gone(Connection* c, sched::BrickId b, std::uint16_t attempt) {
  --in_flight_;
  const auto it = std::find_if(c->queue.begin(), c->queue.end(),
                               [&](const Connection::Queued& q) { return q.brick == b && q.attempt == attempt; });
  if (it == c->queue.end()) return;
  const bool was_rendering = it == c->queue.begin();
  c->queue.erase(it);
  if (!was_rendering || c->silent) return;  // a silent agent stays shown as silent
  // The agent renders its jobs in order: the next one starts now.
  if (c->queue.empty())
    trace(sched::trace::agent(0, c->index, "ready"));
  else
    trace(busy_event(c->index, c->queue.front().kind));
}

void Manager::Impl::feed(const sched::Event& e) {
  if (!scheduler_) return;  // between an abandoned frame and the next: nothing to schedule
  scheduler_->handle(step_s_, e, decisions_);
}

void Manager::Impl::carry_out() {
  // Carrying out a decision may feed events that add decisions: work through the queue. A
  // composite waits until every other decision queued is carried out: those were made before
  // the scheduler was told of it, so they go out (and are traced) before it, as they were
  // decided. (Carried out after it, a dynamic-eh send of a count-1 brick, right when it was
  // made, would follow the composite that made another brick count-0.)
  std::deque<sched::Decision> composites;
  for (std::size_t i = 0;;) {
    if (i < decisions_.size() && decisions_[i].kind == sched::Decision::Kind::kComposite) {
      composites.push_back(decisions_[i++]);
      continue;
    }
    if (i == decisions_.size() && composites.empty()) break;
    const sched::Decision d = i < decisions_.size() ? decisions_[i++] : composites.front();
    if (d.kind == sched::Decision::Kind::kComposite) composites.pop_front();
    switch (d.kind) {
      case sched::Decision::Kind::kSend: {
        if (d.agent < 0 || std::size_t(d.agent) >= slot_owner_.size() || !slot_owner_[d.agent]) break;
        // contract §4: a combinable brick's accumulated alpha is known exactly; rays start from it,
        // and a footprint already opaque everywhere needs no rendering at all.
        std::vector<float> alpha;
        const RenderSettings& r = scene_.render;
        if (r.tau < 1 && (r.pass_alpha || r.skip_opaque) && scheduler_->flag(d.brick) == 0) {
          alpha.resize(static_cast<std::size_t>(rects_[d.brick].pixel_count()));
          compositor_->read_alpha(stripe_ ? in_stripe(rects_[d.brick], *stripe_) : rects_[d.brick], alpha);
          // A run is skipped when each of its bricks is (every pixel of the run's rect whose ray
          // owns a sample in the brick is opaque); the agent skips those of a run it renders.
          const auto& bricks = run_bricks_[d.brick];
          if (r.skip_opaque && std::all_of(bricks.begin(), bricks.end(), [&](const Index3& i) {
                return footprint_is_opaque(frame_, grid_, i, rects_[d.brick], alpha);
              })) {
            trace(sched::trace::skip(0, d.brick, "opaque"));
            result_.output.stats.bricks_skipped_opaque += std::int64_t(bricks.size());
            ++finished_;
            feed(sched::Event::skipped(d.brick));
            break;
          }
          if (!r.pass_alpha) alpha.clear();
        }
        send_job(d.brick, d.agent, d.copy, alpha);
        if (d.copy == sched::CopyKind::kBackup) ++result_.backups;
        break;
      }
      case sched::Decision::Kind::kCancel: {
        auto& copies = copies_[d.brick];
        for (auto cp = copies.begin(); cp != copies.end();) {
          if (cp->slot != d.agent) {
            ++cp;
            continue;
          }
          if (Connection* c = slot_owner_[cp->slot])
            proto::send(router_, proto::Cancel{frame_id_, first_brick(d.brick), cp->attempt}, {}, c->routing_id);
          Connection* owner = slot_owner_[cp->slot];
          trace(sched::trace::cancel(0, d.brick, owner ? owner->index : -1));
          const std::uint16_t attempt = cp->attempt;
          cp = copies.erase(cp);
          if (owner)
            copy_gone(owner, d.brick, attempt);
          else
            --in_flight_;
        }
        break;
      }
      case sched::Decision::Kind::kDrop:
        // Holding the tile would break the held-tile budget: the brick is sent again later.
        if (held_[d.brick]) {
          held_[d.brick].reset();
          const int opaque = std::exchange(held_opaque_[d.brick], 0);
          result_.output.stats.bricks_rendered -= std::int64_t(run_bricks_[d.brick].size()) - opaque;
          result_.output.stats.bricks_skipped_opaque -= opaque;
        }
        trace(sched::trace::drop(0, d.brick, "budget"));
        break;
      case sched::Decision::Kind::kComposite: {
        if (held_[d.brick]) {
          if (stripe_) held_[d.brick]->rect = in_stripe(held_[d.brick]->rect, *stripe_);
          compositor_->composite(held_[d.brick]->view());
          held_[d.brick].reset();
          ++result_.tiles_composited;
        }
        ++finished_;
        last_composite_s_ = step_s_;
        trace(sched::trace::composite(0, d.brick));
        feed(sched::Event::composited(d.brick));
        break;
      }
    }
  }
  decisions_.clear();
}

}  // namespace bc
