#pragma once
// One frame rendered in this process: bricks in an obstacle-flag order (contract §6, the DAG of
// scheduler/), each rendered by a BrickRenderer from the alpha accumulated in front of it and
// composited at once. The distributed manager produces the same image from the same pieces.
#include <cstdint>
#include <optional>
#include <span>
#include <string>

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

struct FrameStats {
  double wall_seconds = 0;
  double render_seconds = 0;     // inside BrickRenderer::render
  double composite_seconds = 0;  // inside Compositor::composite / read_alpha
  double load_seconds = 0;       // reading bricks from the volume
  std::uint64_t samples = 0;
  std::uint64_t tile_bytes = 0;  // pixels of every tile produced, in the scene's tile format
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
FrameOutput render_local_frame(const FrameSetup& frame, const VolumeSource& volume, BrickRenderer& renderer,
                               Compositor& compositor, BrickCache* cache = nullptr,
                               std::span<const BrickValueRange> ranges = {},
                               std::optional<Stripe> stripe = std::nullopt);

}  // namespace bc
