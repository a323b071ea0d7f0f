#include "agent/agent_process.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <thread>

#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "agent/render_worker.h"
#include "agent/renderers.h"
#include "agent/slow_work.h"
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
    slow_ = std::make_unique<SlowWork>(context_, wake_endpoint_);
    roots_ = effective_data_roots(o);
    if (roots_.empty())
      spdlog::warn("agent: no --data-root given for a remote manager: only procedural and inline volumes will render");
  }

  ~Agent() { slow_.reset(); }  // its work reads members: it stops first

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
        for (const SlowWork::Answer& answer : slow_->take_answers()) answer();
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
    ++connection_;  // answers to the last connection's requests are not sent on this one
  }

  // A survey reads the whole volume (once per volume and brick size: brick_ranges caches it).
  void post_survey(const proto::Survey& request, std::string scene_json) {
    slow_->post("survey", [this, request, scene_json = std::move(scene_json), connection = connection_] {
      try {
        VolumeSurvey survey = survey_volume(scene_json, request.want_window, request.want_ranges,
                                            request.want_histogram, request.levels, opened_, roots_);
        return SlowWork::Answer([this, request, connection, survey = std::move(survey)] {
          if (connection == connection_) send_survey(request, survey);
        });
      } catch (const std::exception& e) {
        spdlog::error("agent: survey {}: {}", request.id, e.what());
        return SlowWork::Answer([this, request, connection, why = std::string(e.what())] {
          if (connection == connection_)
            proto::send(socket_, proto::Failed{request.id, proto::Failed::kSurveyFailure, 0}, one_frame(why));
        });
      }
    });
  }

  void send_survey(const proto::Survey& request, const VolumeSurvey& survey) {
    proto::SurveyResult r;
    r.id = request.id;
    std::vector<zmq::message_t> payload;
    if (survey.window) {
      r.has_window = true;
      r.lo = survey.window->lo;
      r.hi = survey.window->hi;
    }
    if (survey.ranges) {
      r.has_ranges = true;
      r.bricks = static_cast<std::uint32_t>(survey.ranges->size());
      const auto bytes = proto::encode_ranges(*survey.ranges);
      payload.emplace_back(bytes.data(), bytes.size());
    } else {
      payload.emplace_back(0);
    }
    if (survey.histogram) {
      r.has_histogram = true;
      const auto bytes = proto::encode_histogram(*survey.histogram);
      payload.emplace_back(bytes.data(), bytes.size());
    } else {
      payload.emplace_back(0);
    }
    // contract §13: each level's ranges after the other, level 1 first.
    r.levels = static_cast<std::uint8_t>(survey.level_ranges.size());
    std::vector<std::byte> levels;
    for (const auto& level : survey.level_ranges) {
      const auto bytes = proto::encode_ranges(level);
      levels.insert(levels.end(), bytes.begin(), bytes.end());
    }
    payload.emplace_back(levels.data(), levels.size());
    proto::send(socket_, r, std::move(payload));
  }

  // A frame's scene opens its volume, which for a compressed file may mean decoding it first.
  // Until the answer is sent the previous frame's assets stay: its late jobs still render.
  void post_scene(std::uint32_t frame, std::string scene_json, std::string terms_json) {
    slow_->post("scene", [this, frame, scene_json = std::move(scene_json), terms_json = std::move(terms_json),
                          connection = connection_] {
      try {
        const auto t0 = Clock::now();
        FrameAssets loaded = load_frame_assets(scene_json, terms_json, opened_, roots_);
        loaded.load_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        auto assets = std::make_shared<const FrameAssets>(std::move(loaded));
        return SlowWork::Answer([this, frame, connection, assets] {
          if (connection != connection_) return;
          assets_ = assets;
          frame_ = frame;
          proto::send(socket_, proto::SceneReady{frame});
        });
      } catch (const std::exception& e) {
        spdlog::error("agent: scene of frame {}: {}", frame, e.what());
        return SlowWork::Answer([this, frame, connection, why = std::string(e.what())] {
          if (connection == connection_)
            proto::send(socket_, proto::Failed{frame, proto::Failed::kSceneFailure, 0}, one_frame(why));
        });
      }
    });
  }

  // False when the manager said bye.
  bool handle(proto::Envelope e) {
    if (std::holds_alternative<proto::Bye>(e.message)) return false;
    if (const auto* s = std::get_if<proto::Scene>(&e.message)) {
      post_scene(s->frame, e.payload[0].to_string(), e.payload[1].to_string());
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
      post_survey(*sv, e.payload[0].to_string());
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
      t.setup_us = d.setup_us;
      t.load_us = d.load_us;
      t.read_bytes = d.read_bytes;
      t.bricks_read = d.bricks_read;
      t.bricks_opaque = d.bricks_opaque;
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
  OpenedVolume opened_;  // what bricks and surveys are read from (Shared mode); slow_'s thread only
  std::unique_ptr<SlowWork> slow_;
  std::uint64_t connection_ = 0;  // counts connects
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
