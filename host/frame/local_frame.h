#pragma once
// One frame rendered in this process: bricks in an obstacle-flag order (contract §6, the DAG of
// scheduler/), each rendered by a BrickRenderer from the alpha accumulated in front of it and
// composited at once. The distributed manager produces the same image from the same pieces.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "host/composite/compositor.h"
#include "host/frame/stripes.h"
#include "host/render/brick_renderer.h"
#include "host/render/frame_setup.h"
#include "host/render/image.h"
#include "host/volume/brick_cache.h"
#include "host/volume/brick_ranges.h"
#include "scheduler/visibility_dag.h"

namespace bc {

class VolumeSource;
class VolumePyramid;

// contract §13: what a frame with render.lod_max_level > 0 reads besides the volume: the pyramid
// (its level 0 the frame's volume) and, for render.skip_empty, each level's brick ranges.
struct FrameLevels {
  const VolumePyramid* pyramid = nullptr;
  std::vector<std::vector<BrickValueRange>> ranges;  // [l - 1] for level l >= 1; empty: none
};

// The levels of `pyramid` for a frame on `grid`, with each level's ranges when `with_ranges`.
FrameLevels frame_levels(const VolumePyramid& pyramid, const BrickGrid& grid, bool with_ranges);

struct FrameStats {
  double wall_seconds = 0;
  double render_seconds = 0;     // inside BrickRenderer::render
  double composite_seconds = 0;  // inside Compositor::composite / read_alpha
  double load_seconds = 0;       // reading bricks from the volume
  std::uint64_t samples = 0;
  std::uint64_t samples_skipped = 0;  // contract §7.3: transparent, in empty macrocells (not taken)
  std::uint64_t voxels_read = 0;  // grid points (of their levels, contract §13) of the bricks rendered, ghosts included
  std::vector<std::int64_t> bricks_at_level;  // bricks rendered at each level (contract §13), [0] = full resolution
  std::uint64_t tile_bytes = 0;               // pixels of every tile produced, in the scene's tile format
  std::int64_t bricks_total = 0;
  std::int64_t bricks_rendered = 0;
  std::int64_t bricks_offscreen = 0;       // empty footprint: nothing to render
  std::int64_t bricks_skipped_empty = 0;   // the transfer function makes them transparent
  std::int64_t bricks_skipped_opaque = 0;  // everything in front of them is already opaque
  std::string renderer, device, compositor;
};

struct FrameOutput {
  Image image;  // premultiplied, before the background
  FrameStats stats;
};

// The scheduler's view of this frame's bricks: grid shape and viewpoint in brick units.
sched::VisibilityDag visibility_dag(const FrameSetup& frame, const BrickGrid& grid);

// `cache`, when given, keeps the bricks read from `volume` for later frames of the same volume;
// `ranges` (brick_ranges.h), when given, lets render.skip_empty skip transparent bricks.
// With `stripe`, only its rows (stripes.h): every footprint clipped to them, the image the
// stripe; the per-brick path then (the Vulkan whole-frame path composites in image rows).
// `levels` is required when frame.render.lod_max_level > 0 (contract §13): each brick is then
// read from its level of the pyramid and skipped on that level's ranges.
FrameOutput render_local_frame(const FrameSetup& frame, const VolumeSource& volume, BrickRenderer& renderer,
                               Compositor& compositor, BrickCache* cache = nullptr,
                               std::span<const BrickValueRange> ranges = {},
                               std::optional<Stripe> stripe = std::nullopt, const FrameLevels* levels = nullptr);

}  // namespace bc
