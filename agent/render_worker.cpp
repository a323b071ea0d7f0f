#include "agent/render_worker.h"

#include <algorithm>
#include <chrono>
#include <map>

#include "host/error.h"
#include "host/render/brick_lod.h"

namespace bc {

namespace {
bool same_job(const protocol::Job& j, std::uint32_t frame, std::uint32_t brick, std::uint16_t attempt) {
  return j.frame == frame && j.brick == brick && j.attempt == attempt;
}
}  // namespace

RenderWorker::RenderWorker(std::unique_ptr<BrickRenderer> renderer, zmq::context_t& context, std::string wake_endpoint,
                           std::uint64_t cache_bytes)
    : renderer_(std::move(renderer)), wake_endpoint_(std::move(wake_endpoint)), cache_(cache_bytes) {
  thread_ = std::jthread([this, &context] { run(context); });
}

RenderWorker::~RenderWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
}

void RenderWorker::submit(RenderTask task) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(task));
  }
  cv_.notify_one();
}

void RenderWorker::cancel(std::uint32_t frame, std::uint32_t brick, std::uint16_t attempt) {
  std::lock_guard lock(mutex_);
  std::erase_if(queue_, [&](const RenderTask& t) { return same_job(t.job, frame, brick, attempt); });
  if (running_ && same_job(*running_, frame, brick, attempt)) running_cancelled_ = true;
}

std::vector<RenderDone> RenderWorker::take_done() {
  std::lock_guard lock(mutex_);
  return std::exchange(done_, {});
}

void RenderWorker::run(zmq::context_t& context) {
  zmq::socket_t wake(context, zmq::socket_type::push);
  wake.set(zmq::sockopt::linger, 0);
  wake.connect(wake_endpoint_);
  while (true) {
    RenderTask task;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      task = std::move(queue_.front());
      queue_.pop_front();
      running_ = task.job;
      running_cancelled_ = false;
    }
    RenderDone done = render(task);
    {
      std::lock_guard lock(mutex_);
      if (running_cancelled_) done.tile.reset();
      running_.reset();
      done_.push_back(std::move(done));
    }
    wake.send(zmq::str_buffer("done"), zmq::send_flags::dontwait);
  }
}

namespace {
std::uint32_t micros(double seconds) { return static_cast<std::uint32_t>(std::clamp(seconds * 1e6, 0.0, 4e9)); }
double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

RenderDone RenderWorker::render(const RenderTask& task) {
  RenderDone done;
  done.job = task.job;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const FrameAssets& a = *task.assets;
    if (task.job.brick >= std::uint64_t(a.grid->brick_count()))
      throw Error("job for brick " + std::to_string(task.job.brick) + " of " + std::to_string(a.grid->brick_count()));
    if (current_assets_ != task.assets) {
      // The frame's fixed cost (issue #12): what the agent pays however few bricks it renders.
      renderer_->begin_frame(*a.frame, *a.grid);
      if (a.rows) renderer_->restrict_rows(a.rows->y0, a.rows->rows);
      current_assets_ = task.assets;
      done.setup_us = micros(a.load_seconds + seconds_since(t0));
    }
    // contract §5.2: the job's run, front to back (one brick when run_length is 1).
    if (const std::string bad = check_run(*a.grid, task.job.brick, task.job.run_axis, task.job.run_length);
        !bad.empty())
      throw Error("job's " + bad);
    const std::vector<RunBrick> bricks = job_bricks(a, task.job);
    // Inline voxels come one brick after another in the order of the run's axis.
    std::map<std::int64_t, std::size_t> inline_at;  // brick id -> its first byte
    if (task.job.inline_voxels) {
      std::vector<Index3> along;
      for (const RunBrick& b : bricks) along.push_back(b.brick);
      const int axis = task.job.run_axis;
      std::sort(along.begin(), along.end(), [&](const Index3& x, const Index3& y) { return x[axis] < y[axis]; });
      std::size_t at = 0;
      for (const Index3& b : along) {
        inline_at[a.grid->id(b)] = at;
        at += std::size_t(a.grid->points(b, a.frame->ghost).count()) * voxel_size(a.info.type);
      }
      if (task.voxels.size() != at)
        throw Error("brick " + std::to_string(task.job.brick) + ": inline voxels of " +
                    std::to_string(task.voxels.size()) + " bytes, expected " + std::to_string(at));
    }
    double load_s = 0;
    const BrickLoader load = [&](const Index3& brick) -> std::shared_ptr<const BrickData> {
      if (task.job.inline_voxels) {
        auto d = std::make_shared<BrickData>();
        d->brick = brick;
        d->points = a.grid->points(brick, a.frame->ghost);
        d->type = a.info.type;
        const std::size_t at = inline_at.at(a.grid->id(brick));
        const std::size_t n = std::size_t(d->points.count()) * voxel_size(d->type);
        d->voxels.assign(task.voxels.begin() + std::ptrdiff_t(at), task.voxels.begin() + std::ptrdiff_t(at + n));
        return d;
      }
      const auto t_load = std::chrono::steady_clock::now();
      // contract §13: the brick's level, by the rule the manager uses.
      const int level = a.pyramid ? brick_lod_level(*a.frame, *a.grid, brick) : 0;
      const VolumeSource& source = level > 0 ? a.pyramid->level(level) : *a.volume;
      const bool held = cached_brick(cache_, *a.grid, brick, a.frame->ghost, a.volume_key, level) != nullptr;
      auto data = fetch_brick(source, *a.grid, brick, a.frame->ghost, &cache_, a.volume_key, level);
      if (!held) {
        done.read_bytes += data->voxels.size();
        ++done.bricks_read;
        load_s += seconds_since(t_load);
      }
      return data;
    };
    if (task.job.has_alpha && task.alpha.size() != std::size_t(task.job.rect.pixel_count()))
      throw Error("alpha_in holds " + std::to_string(task.alpha.size()) + " values for a rect of " +
                  std::to_string(task.job.rect.pixel_count()) + " pixels");
    RunResult r = render_run(*renderer_, *a.frame, *a.grid, bricks, task.job.rect, task.alpha, load);
    done.load_us = micros(load_s);
    done.tile = std::move(r.tile);
    done.samples = r.samples;
    done.bricks_opaque = static_cast<std::uint16_t>(r.bricks_skipped_opaque);
  } catch (const std::exception& e) {
    done.error = e.what();
  }
  done.render_us = static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count());
  return done;
}

}  // namespace bc
