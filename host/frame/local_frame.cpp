#include "host/frame/local_frame.h"

#include <chrono>
#include <vector>

#include "host/error.h"
#include "host/frame/brick_runs.h"
#include "host/render/brick_lod.h"
#include "host/render/brick_visibility.h"
#include "host/render/tile_footprint.h"
#include "host/volume/volume_pyramid.h"
#include "host/volume/volume_source.h"
#include "host/vulkan/vulkan_frame.h"

namespace bc {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Both sides of the whole-frame path (vulkan_frame.h): set only when the renderer and the
// compositor are Vulkan on one context.
struct WholeFrame {
  VulkanFrameRenderer* renderer = nullptr;
  VulkanFrameCompositor* compositor = nullptr;
  explicit operator bool() const { return renderer; }
};

WholeFrame whole_frame_path(BrickRenderer& renderer, Compositor& compositor) {
  auto* r = dynamic_cast<VulkanFrameRenderer*>(&renderer);
  auto* c = dynamic_cast<VulkanFrameCompositor*>(&compositor);
  if (!r || !c || &r->vulkan_context() != &c->vulkan_context()) return {};
  return {r, c};
}

}  // namespace

sched::VisibilityDag visibility_dag(const FrameSetup& frame, const BrickGrid& grid) {
  return visibility_dag(frame, grid, RunGrid(grid, 0, 1));  // runs of one brick: the bricks
}

FrameLevels frame_levels(const VolumePyramid& pyramid, const BrickGrid& grid, bool with_ranges) {
  FrameLevels out;
  out.pyramid = &pyramid;
  if (with_ranges)
    for (int l = 1; l <= pyramid.max_level(); ++l)
      out.ranges.push_back(compute_level_ranges(pyramid.level(l), grid, l));
  return out;
}

FrameOutput render_local_frame(const FrameSetup& frame, const VolumeSource& volume, BrickRenderer& renderer,
                               Compositor& compositor, BrickCache* cache, std::span<const BrickValueRange> ranges,
                               std::optional<Stripe> stripe, const FrameLevels* levels) {
  const auto t_frame = Clock::now();
  const BrickGrid grid(frame.volume.dims, frame.render.brick_size);
  const int max_level = frame.render.lod_max_level;
  if (max_level > 0 && (!levels || !levels->pyramid || levels->pyramid->max_level() < max_level))
    throw Error("render.lod_max_level " + std::to_string(max_level) +
                ": this frame has no pyramid of that many levels (contract §13)");
  const sched::VisibilityDag dag = visibility_dag(frame, grid);
  FrameOutput out;
  FrameStats& st = out.stats;
  st.renderer = renderer.name();
  st.device = renderer.device();
  st.compositor = compositor.name();
  st.bricks_total = grid.brick_count();
  st.bricks_at_level.assign(std::size_t(max_level) + 1, 0);

  renderer.begin_frame(frame, grid);
  if (stripe) renderer.restrict_rows(stripe->y0, stripe->rows);
  compositor.begin(frame.image.width, stripe ? stripe->rows : frame.image.height);
  std::vector<float> alpha;
  // One submission for the whole frame instead of ~2 round trips a brick. Its renders read the
  // alpha in front on the device, so the opaque-footprint skip (host-side alpha) cannot run
  // there: those bricks are rendered, their rays ending at their first sample, and the image
  // stays within the 1 - tau bound.
  const WholeFrame whole_frame = stripe ? WholeFrame{} : whole_frame_path(renderer, compositor);
  std::vector<VulkanFrameBrick> frame_bricks;
  std::vector<std::shared_ptr<const BrickData>> frame_data;  // alive until render_frame has run
  // Only early termination reads the alpha in front; the opaque skip needs it too.
  const bool read_alpha = !whole_frame && frame.render.tau < 1 && (frame.render.pass_alpha || frame.render.skip_opaque);
  const bool skip_empty = frame.render.skip_empty && ranges.size() == std::size_t(grid.brick_count());
  for (const sched::BrickId id : dag.topological_order()) {
    const Index3 brick = grid.index(id);
    BrickJob job{brick, tile_footprint(frame, grid, brick), {}};
    if (stripe) job.rect = clip_to_stripe(job.rect, *stripe);
    // Where the compositor keeps the rect: image rows, or the stripe's own.
    const TileRect held = stripe ? in_stripe(job.rect, *stripe) : job.rect;
    if (job.rect.empty()) {
      ++st.bricks_offscreen;
      continue;
    }
    // contract §13: the brick's level, whose ranges decide the empty skip (§7.1).
    const int level = brick_lod_level(frame, grid, brick);
    const bool level_ranges = level > 0 && levels->ranges.size() >= std::size_t(level);
    if (level > 0 ? frame.render.skip_empty && level_ranges &&
                        brick_is_empty(levels->ranges[std::size_t(level - 1)], grid, brick, frame)
                  : skip_empty && brick_is_empty(ranges, grid, brick, frame)) {
      ++st.bricks_skipped_empty;
      continue;
    }
    auto t = Clock::now();
    if (read_alpha) {
      alpha.resize(static_cast<std::size_t>(job.rect.pixel_count()));
      compositor.read_alpha(held, alpha);
    }
    st.composite_seconds += seconds_since(t);
    if (read_alpha && frame.render.skip_opaque && footprint_is_opaque(frame, grid, brick, job.rect, alpha)) {
      ++st.bricks_skipped_opaque;
      continue;
    }
    if (read_alpha && frame.render.pass_alpha) job.alpha_in = alpha;
    t = Clock::now();
    const VolumeSource& source = level > 0 ? levels->pyramid->level(level) : volume;
    std::shared_ptr<const BrickData> data = fetch_brick(source, grid, brick, frame.ghost, cache, "local", level);
    st.load_seconds += seconds_since(t);
    st.voxels_read += std::uint64_t(data->points.count());
    ++st.bricks_at_level[std::size_t(level)];
    if (whole_frame) {
      frame_bricks.push_back({data.get(), job});
      frame_data.push_back(std::move(data));
      st.tile_bytes += static_cast<std::uint64_t>(job.rect.pixel_count()) * bytes_per_pixel(frame.render.tile_format);
      ++st.bricks_rendered;
      continue;
    }
    t = Clock::now();
    BrickResult result = renderer.render(*data, job);
    st.render_seconds += seconds_since(t);
    st.samples += result.samples;
    st.samples_skipped += result.samples_skipped;
    st.tile_bytes += result.tile.pixels.size();
    ++st.bricks_rendered;
    t = Clock::now();
    if (stripe) result.tile.rect = held;
    compositor.composite(result.tile);
    st.composite_seconds += seconds_since(t);
  }
  if (whole_frame) {
    // Renders and composites in one; counted as render time.
    const auto t = Clock::now();
    const VulkanFrameSamples n = whole_frame.renderer->render_frame(frame_bricks, *whole_frame.compositor,
                                                                    frame.render.tau < 1 && frame.render.pass_alpha);
    st.samples = n.taken;
    st.samples_skipped = n.skipped;
    st.render_seconds += seconds_since(t);
  }
  out.image = compositor.finish();
  st.wall_seconds = seconds_since(t_frame);
  return out;
}

}  // namespace bc
