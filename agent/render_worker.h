#pragma once
// The agent's rendering thread. The socket thread hands it jobs and keeps answering heartbeats
// while a brick renders; finished jobs come back through take_done(), announced by a message on
// an inproc socket so the socket thread's poll wakes up.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <zmq.hpp>

#include "agent/frame_assets.h"
#include "host/protocol/messages.h"
#include "host/render/brick_renderer.h"
#include "host/volume/brick_cache.h"

namespace bc {

struct RenderTask {
  protocol::Job job;
  std::shared_ptr<const FrameAssets> assets;
  std::vector<float> alpha;       // job.has_alpha
  std::vector<std::byte> voxels;  // job.inline_voxels
};

struct RenderDone {
  protocol::Job job;
  std::optional<Tile> tile;  // empty: failed (error says why) or cancelled
  std::string error;
  std::uint64_t samples = 0;
  std::uint32_t render_us = 0;
  std::uint32_t setup_us = 0;       // the frame's fixed cost, on the job that began the frame
  std::uint32_t load_us = 0;        // reading the job's bricks (0: held in the cache, or inline)
  std::uint64_t read_bytes = 0;     // voxel bytes read from the volume for them
  std::uint16_t bricks_read = 0;    // its bricks that were not held
  std::uint16_t bricks_opaque = 0;  // its bricks skipped as opaque (contract §7.2)
};

class RenderWorker {
 public:
  RenderWorker(std::unique_ptr<BrickRenderer> renderer, zmq::context_t& context, std::string wake_endpoint,
               std::uint64_t cache_bytes);
  ~RenderWorker();
  RenderWorker(const RenderWorker&) = delete;
  RenderWorker& operator=(const RenderWorker&) = delete;

  void submit(RenderTask task);
  // Drops the job if it has not started; a started one finishes and is reported as cancelled.
  void cancel(std::uint32_t frame, std::uint32_t brick, std::uint16_t attempt);
  std::vector<RenderDone> take_done();
  const BrickRenderer& renderer() const { return *renderer_; }

 private:
  void run(zmq::context_t& context);
  RenderDone render(const RenderTask& task);

  std::unique_ptr<BrickRenderer> renderer_;
  std::string wake_endpoint_;
  BrickCache cache_;
  std::shared_ptr<const FrameAssets> current_assets_;  // held, so a new frame never reuses its address
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<RenderTask> queue_;
  std::vector<RenderDone> done_;
  std::optional<protocol::Job> running_;
  bool running_cancelled_ = false;
  bool stop_ = false;
  std::jthread thread_;
};

}  // namespace bc
