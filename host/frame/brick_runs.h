#pragma once
// contract §5.2: runs of bricks adjacent along the view's main axis, rendered by one agent and
// composited into one tile before they travel (fewer, larger messages into the manager). The
// scheduler is not told: it sees a coarser grid whose cells are runs (RunGrid), ordered by the
// same §6 rule, since a run is a box of a rectilinear grid like a brick.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "host/render/brick_renderer.h"
#include "host/render/frame_setup.h"
#include "host/render/tile.h"
#include "host/volume/brick_data.h"
#include "host/volume/brick_grid.h"
#include "scheduler/visibility_dag.h"

namespace bc {

// The longest run one job may name (its skip mask on the wire has one bit a brick).
inline constexpr int kMaxRunLength = 64;

// contract §5.2: the axis runs lie along for this frame: the largest |forward_a / spacing_a|
// (the view direction in grid units; perspective: the centre ray's), the lowest axis on a tie.
int run_axis(const FrameSetup& frame);

// One run: `length` bricks from `first` up along `axis` (1 = a single brick).
struct BrickRun {
  Index3 first{0, 0, 0};
  int axis = 0;
  int length = 1;
};

// The grid of runs: on `axis` every `length` bricks are one run (the last run shorter when the
// count is not a multiple), on the other axes one brick each. Run id = i + cx*(j + cy*k) over
// counts(), as brick ids over the brick grid; length 1 is the brick grid itself.
class RunGrid {
 public:
  RunGrid(const BrickGrid& grid, int axis, int length);  // throws bc::Error for a length outside 1..kMaxRunLength

  int axis() const { return axis_; }
  int length() const { return length_; }
  const Index3& counts() const { return counts_; }
  std::int64_t run_count() const { return counts_[0] * counts_[1] * counts_[2]; }
  BrickRun run(std::int64_t id) const;
  std::int64_t run_of(const Index3& brick) const;

 private:
  Index3 bricks_;  // bricks per axis
  Index3 counts_;  // runs per axis
  int axis_ = 0;
  int length_ = 1;
};

// contract §6 over the runs: the run grid's shape, the eye (perspective) divided by the run's
// extent on each axis (brick size, times the length on the run axis), the direction
// (orthographic) unchanged. Which side of each face plane the eye lies on is all the DAG uses,
// and dividing by a positive extent keeps it. Length 1 gives the brick DAG.
sched::VisibilityDag visibility_dag(const FrameSetup& frame, const BrickGrid& grid, const RunGrid& runs);

// contract §5.2: the run's bricks front to back (the §6 order along its axis).
std::vector<Index3> bricks_in_order(const FrameSetup& frame, const BrickGrid& grid, const BrickRun& run);

// Why a run named by a peer does not lie in the grid (empty: it does).
std::string check_run(const BrickGrid& grid, std::int64_t first, int axis, int length);

// The smallest rectangle holding both (an empty one is ignored).
TileRect rect_union(const TileRect& a, const TileRect& b);

// A brick of a run to render, with its footprint (clipped to the frame's rows when striped).
struct RunBrick {
  Index3 brick{0, 0, 0};
  TileRect rect;
};
// Loads a brick's voxels when the run reaches it (one brick in memory at a time).
using BrickLoader = std::function<std::shared_ptr<const BrickData>(const Index3&)>;

struct RunResult {
  Tile tile;  // over `rect`, in the frame's tile format
  std::uint64_t samples = 0;
  std::uint64_t samples_skipped = 0;
  int bricks_rendered = 0;
  int bricks_skipped_opaque = 0;  // contract §7.2, between the run's bricks
};

// contract §5.2: renders `bricks` (front to back, non-empty rects) and composites their tiles
// over `rect` (their union) with the CPU compositor. `alpha_in`: the final alpha in front of the
// run over `rect`, or empty (a copy sent before the run was combinable). With early termination
// and render.pass_alpha, each brick's rays start from the alpha in front of it (alpha_in, then
// the run's bricks before it, composited as the manager composites); with alpha_in given and
// render.skip_opaque, a brick whose footprint is then opaque is skipped (§7.2). A run of one
// brick is that brick's tile as BrickRenderer::render gives it.
RunResult render_run(BrickRenderer& renderer, const FrameSetup& frame, const BrickGrid& grid,
                     std::span<const RunBrick> bricks, const TileRect& rect, std::span<const float> alpha_in,
                     const BrickLoader& load);

}  // namespace bc
