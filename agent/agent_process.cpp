#include "agent/agent_process.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "agent/render_worker.h"
#include "agent/renderers.h"
#include "host/error.h"
#include "host/io/loopback.h"
#include "host/protocol/zmq_transport.h"
#include "host/vulkan/vulkan_context.h"

namespace bc {

namespace {

using Clock = std::chrono::steady_clock;
namespace proto = protocol;

// --device: "cpu", "vulkan" (the first device) or a Vulkan device's name.
std::unique_ptr<BrickRenderer> make_renderer(const AgentOptions& o, proto::AgentKind& kind) {
  const bool cpu = o.device == "cpu";
  kind = cpu ? proto::AgentKind::Cpu : proto::AgentKind::Vulkan;
  std::shared_ptr<VulkanContext> vulkan;
  return make_brick_renderer(cpu ? "cpu" : "vulkan", o.threads, vulkan,
                             cpu || o.device == "vulkan" ? std::string() : o.device);
}

class Agent {
 public:
  explicit Agent(const AgentOptions& o) : o_(o) {
    std::unique_ptr<BrickRenderer> renderer = make_renderer(o, kind_);
    wake_endpoint_ = "inproc://agent-wake";
    wake_ = zmq::socket_t(context_, zmq::socket_type::pull);
    wake_.bind(wake_endpoint_);
    worker_ = std::make_unique<RenderWorker>(std::move(renderer), context_, wake_endpoint_, o.cache_bytes);
    roots_ = effective_data_roots(o);
    if (roots_.empty())
      spdlog::warn("agent: no --data-root given for a remote manager: only procedural and inline volumes will render");
  }

  ~Agent() {
    if (survey_thread_.joinable()) survey_thread_.join();
  }

  int run() {
    connect();
    Clock::duration backoff = heartbeat();
    auto unreachable_since = Clock::now();
    auto next_heartbeat = Clock::now() + heartbeat();
    while (true) {
      const auto now = Clock::now();
      const auto wait = std::max(Clock::duration::zero(), next_heartbeat - now);
      zmq::pollitem_t items[] = {{socket_.handle(), 0, ZMQ_POLLIN, 0}, {wake_.handle(), 0, ZMQ_POLLIN, 0}};
      proto::poll(items, 2, std::chrono::duration_cast<std::chrono::milliseconds>(wait) + std::chrono::milliseconds(1));
      if (items[1].revents & ZMQ_POLLIN) {
        drain_worker();
        finish_survey();
      }
      if (items[0].revents & ZMQ_POLLIN) {
        while (proto::has_message(socket_)) {
          proto::Received r = proto::receive(socket_, false);
          if (!r.envelope) {
            spdlog::warn("agent: refused a message from the manager: {}", r.error);
            continue;
          }
          last_heard_ = Clock::now();
          unreachable_since = last_heard_;
          backoff = heartbeat();
          if (!handle(std::move(*r.envelope))) return 0;
        }
      }
      if (Clock::now() >= next_heartbeat) {
        proto::send(socket_, proto::Heartbeat{});
        next_heartbeat = Clock::now() + heartbeat();
      }
      if (Clock::now() - last_heard_ > heartbeat() * o_.liveness) {
        if (o_.give_up_s && Clock::now() - unreachable_since > std::chrono::duration<double>(*o_.give_up_s)) {
          spdlog::error("agent: manager at {} unreachable for {:.0f} s, giving up", o_.endpoint, *o_.give_up_s);
          return 1;
        }
        spdlog::warn("agent: manager silent, reconnecting in {:.1f} s", std::chrono::duration<double>(backoff).count());
        std::this_thread::sleep_for(backoff);
        backoff = std::min<Clock::duration>(backoff * 2, std::chrono::duration_cast<Clock::duration>(
                                                             std::chrono::duration<double>(o_.reconnect_max_s)));
        connect();
      }
    }
  }

 private:
  Clock::duration heartbeat() const {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.heartbeat_s));
  }

  void connect() {
    socket_ = zmq::socket_t(context_, zmq::socket_type::dealer);
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::maxmsgsize, kAgentMaxFrameBytes);
    if (o_.curve) {
      socket_.set(zmq::sockopt::curve_serverkey, o_.server_public_key);
      socket_.set(zmq::sockopt::curve_publickey, o_.curve->public_key);
      socket_.set(zmq::sockopt::curve_secretkey, o_.curve->secret_key);
    }
    socket_.connect(o_.endpoint);
    proto::Hello hello;
    hello.kind = kind_;
    hello.threads = static_cast<std::uint16_t>(o_.threads > 0 ? o_.threads : std::thread::hardware_concurrency());
    hello.inflight = static_cast<std::uint16_t>(std::max(1, o_.inflight));
    hello.device = worker_->renderer().device();
    hello.pid = static_cast<std::uint32_t>(::getpid());
    proto::send(socket_, hello);
    last_heard_ = Clock::now();
    assets_.reset();
  }

  // A survey reads the whole volume (once per volume and brick size: brick_ranges caches it), so
  // it runs on its own thread while this one keeps answering heartbeats.
  void start_survey(const proto::Survey& s, std::string scene_json) {
    if (survey_thread_.joinable()) survey_thread_.join();
    survey_thread_ =
        std::jthread([this, s, scene_json = std::move(scene_json), opened = opened_, roots = roots_]() mutable {
          SurveyDone done{s, {}, {}, {}};
          try {
            done.survey = survey_volume(scene_json, s.want_window, s.want_ranges, opened, roots);
          } catch (const std::exception& e) {
            done.error = e.what();
          }
          done.opened = std::move(opened);
          {
            std::lock_guard lock(survey_mutex_);
            survey_done_ = std::move(done);
          }
          zmq::socket_t wake(context_, zmq::socket_type::push);
          wake.set(zmq::sockopt::linger, 0);
          wake.connect(wake_endpoint_);
          wake.send(zmq::str_buffer("survey"), zmq::send_flags::dontwait);
        });
  }

  void finish_survey() {
    std::optional<SurveyDone> done;
    {
      std::lock_guard lock(survey_mutex_);
      done.swap(survey_done_);
    }
    if (!done) return;
    if (!done->error.empty()) {
      spdlog::error("agent: survey {}: {}", done->request.id, done->error);
      proto::send(socket_, proto::Failed{done->request.id, proto::Failed::kSurveyFailure, 0}, one_frame(done->error));
      return;
    }
    opened_ = std::move(done->opened);
    proto::SurveyResult r;
    r.id = done->request.id;
    std::vector<zmq::message_t> payload;
    if (done->survey.window) {
      r.has_window = true;
      r.lo = done->survey.window->lo;
      r.hi = done->survey.window->hi;
    }
    if (done->survey.ranges) {
      r.has_ranges = true;
      r.bricks = static_cast<std::uint32_t>(done->survey.ranges->size());
      const auto bytes = proto::encode_ranges(*done->survey.ranges);
      payload.emplace_back(bytes.data(), bytes.size());
    } else {
      payload.emplace_back(0);
    }
    proto::send(socket_, r, std::move(payload));
  }

  // False when the manager said bye.
  bool handle(proto::Envelope e) {
    if (std::holds_alternative<proto::Bye>(e.message)) return false;
    if (const auto* s = std::get_if<proto::Scene>(&e.message)) {
      try {
        auto a = std::make_shared<FrameAssets>(
            load_frame_assets(e.payload[0].to_string(), e.payload[1].to_string(), opened_, roots_));
        assets_ = std::move(a);
        frame_ = s->frame;
        proto::send(socket_, proto::SceneReady{s->frame});
      } catch (const std::exception& ex) {
        spdlog::error("agent: scene of frame {}: {}", s->frame, ex.what());
        proto::send(socket_, proto::Failed{s->frame, proto::Failed::kSceneFailure, 0}, one_frame(ex.what()));
      }
    } else if (const auto* j = std::get_if<proto::Job>(&e.message)) {
      if (!assets_ || j->frame != frame_) {  // refused before its payloads are copied
        proto::send(socket_, proto::Failed{j->frame, j->brick, j->attempt}, one_frame("no scene for this frame"));
        return true;
      }
      const zmq::message_t* alpha = j->has_alpha ? &e.payload[0] : nullptr;
      const zmq::message_t* voxels = j->inline_voxels ? &e.payload[j->has_alpha ? 1 : 0] : nullptr;
      const std::string refused = check_job(*assets_, *j, alpha ? alpha->data() : nullptr, alpha ? alpha->size() : 0,
                                            voxels ? voxels->size() : 0);
      if (!refused.empty()) {
        spdlog::warn("agent: refused a job: {}", refused);
        proto::send(socket_, proto::Failed{j->frame, j->brick, j->attempt}, one_frame("job refused: " + refused));
        return true;
      }
      RenderTask task{*j, assets_, {}, {}};
      if (alpha) {
        task.alpha.resize(alpha->size() / sizeof(float));
        std::memcpy(task.alpha.data(), alpha->data(), alpha->size());
      }
      if (voxels)
        task.voxels.assign(static_cast<const std::byte*>(voxels->data()),
                           static_cast<const std::byte*>(voxels->data()) + voxels->size());
      worker_->submit(std::move(task));
    } else if (const auto* sv = std::get_if<proto::Survey>(&e.message)) {
      start_survey(*sv, e.payload[0].to_string());
    } else if (const auto* c = std::get_if<proto::Cancel>(&e.message)) {
      worker_->cancel(c->frame, c->brick, c->attempt);
    }
    return true;
  }

  static std::vector<zmq::message_t> one_frame(const std::string& text) {
    std::vector<zmq::message_t> v;
    v.emplace_back(text.data(), text.size());
    return v;
  }

  void drain_worker() {
    zmq::message_t m;
    while (wake_.recv(m, zmq::recv_flags::dontwait)) {
    }
    for (RenderDone& d : worker_->take_done()) {
      if (!d.tile && d.error.empty()) continue;  // cancelled
      if (!d.tile) {
        proto::send(socket_, proto::Failed{d.job.frame, d.job.brick, d.job.attempt}, one_frame(d.error));
        continue;
      }
      if (o_.crop_tiles) d.tile = crop_to_visible(std::move(*d.tile));
      proto::TileResult t;
      t.frame = d.job.frame;
      t.brick = d.job.brick;
      t.attempt = d.job.attempt;
      t.format = d.tile->format;
      t.rect = d.tile->rect;
      t.samples = d.samples;
      t.render_us = d.render_us;
      std::vector<zmq::message_t> payload;
      payload.emplace_back(d.tile->pixels.data(), d.tile->pixels.size());
      proto::send(socket_, t, std::move(payload));
    }
  }

  const AgentOptions& o_;
  proto::AgentKind kind_ = proto::AgentKind::Cpu;
  zmq::context_t context_;
  zmq::socket_t socket_;
  zmq::socket_t wake_;
  std::string wake_endpoint_;
  std::unique_ptr<RenderWorker> worker_;
  std::shared_ptr<const FrameAssets> assets_;
  std::vector<std::filesystem::path> roots_;
  OpenedVolume opened_;  // the volume bricks and surveys are read from (Shared mode)
  struct SurveyDone {
    proto::Survey request;
    VolumeSurvey survey;
    OpenedVolume opened;
    std::string error;
  };
  std::mutex survey_mutex_;
  std::optional<SurveyDone> survey_done_;
  std::jthread survey_thread_;  // last member: joined before the rest is destroyed
  std::uint32_t frame_ = 0;
  Clock::time_point last_heard_;
};

}  // namespace

std::vector<std::filesystem::path> effective_data_roots(const AgentOptions& o) {
  if (!o.data_roots.empty()) return o.data_roots;
  if (is_loopback_endpoint(o.endpoint)) return {std::filesystem::current_path()};
  return {};
}

int run_agent(const AgentOptions& options) {
  Agent agent(options);
  return agent.run();
}

}  // namespace bc
