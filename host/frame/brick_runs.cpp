#include "host/frame/brick_runs.h"

#include <algorithm>
#include <cmath>

#include "host/composite/cpu_compositor.h"
#include "host/error.h"
#include "host/render/brick_visibility.h"

namespace bc {

namespace {
// The eye in grid units on `axis` (contract §6).
double eye_grid(const FrameSetup& frame, int axis) {
  return (frame.rays.camera().eye[axis] - frame.volume.origin[axis]) / frame.volume.spacing[axis];
}
bool orthographic(const FrameSetup& frame) {
  return frame.rays.camera().projection == Camera::Projection::Orthographic;
}
}  // namespace

int run_axis(const FrameSetup& frame) {
  int best = 0;
  double longest = -1;
  for (int a = 0; a < 3; ++a) {
    const double d = std::abs(frame.rays.frame().forward[a] / frame.volume.spacing[a]);
    if (d > longest) longest = d, best = a;
  }
  return best;
}

RunGrid::RunGrid(const BrickGrid& grid, int axis, int length) : bricks_(grid.counts()), axis_(axis), length_(length) {
  if (axis < 0 || axis > 2) throw Error("run axis " + std::to_string(axis) + ": not 0, 1 or 2");
  if (length < 1 || length > kMaxRunLength)
    throw Error("run length " + std::to_string(length) + ": must lie in 1.." + std::to_string(kMaxRunLength));
  counts_ = bricks_;
  counts_[axis] = (bricks_[axis] + length - 1) / length;
}

BrickRun RunGrid::run(std::int64_t id) const {
  const Index3 r{id % counts_[0], (id / counts_[0]) % counts_[1], id / (counts_[0] * counts_[1])};
  BrickRun out;
  out.first = r;
  out.first[axis_] = r[axis_] * length_;
  out.axis = axis_;
  out.length = int(std::min<std::int64_t>(length_, bricks_[axis_] - out.first[axis_]));
  return out;
}

std::int64_t RunGrid::run_of(const Index3& brick) const {
  Index3 r = brick;
  r[axis_] /= length_;
  return r[0] + counts_[0] * (r[1] + counts_[1] * r[2]);
}

sched::VisibilityDag visibility_dag(const FrameSetup& frame, const BrickGrid& grid, const RunGrid& runs) {
  sched::GridShape shape;
  for (int a = 0; a < 3; ++a) shape.counts[a] = static_cast<std::int32_t>(runs.counts()[a]);
  sched::Viewpoint view;
  view.orthographic = orthographic(frame);
  for (int a = 0; a < 3; ++a) {
    // Grid units divided by a run's extent: run i spans [i, i+1] (its lower face is exact; the
    // shorter last run, like the smaller last brick, has no neighbour behind its upper face).
    const double extent = double(grid.brick_size()) * double(a == runs.axis() ? runs.length() : 1);
    view.eye[a] = eye_grid(frame, a) / extent;
    view.direction[a] = frame.rays.frame().forward[a];  // positive spacing keeps its signs
  }
  return sched::VisibilityDag(shape, view);
}

std::vector<Index3> bricks_in_order(const FrameSetup& frame, const BrickGrid& grid, const BrickRun& run) {
  const int a = run.axis;
  std::vector<Index3> up, down, eye;  // bricks ahead of the eye on +a, on -a, and the eye's own
  // contract §6 along the axis, in brick units as the scheduler compares: a brick with the eye
  // below its lower face has its front neighbour below (so the order goes up from the eye), one
  // with the eye at or above its upper face has it above (the order goes down), and the brick
  // whose slab holds the eye has none.
  const double e = eye_grid(frame, a) / double(grid.brick_size());
  const double d = frame.rays.frame().forward[a];
  for (int i = 0; i < run.length; ++i) {
    Index3 b = run.first;
    b[a] += i;
    const double lo = double(b[a]);
    if (orthographic(frame))
      (d < 0 ? down : up).push_back(b);
    else if (e < lo)
      up.push_back(b);
    else if (e >= lo + 1)
      down.push_back(b);
    else
      eye.push_back(b);
  }
  // The eye's brick first; then the bricks above it going up and those below going down. A ray
  // starts at the eye and moves monotonically along the axis, so it never owns samples on both
  // sides: their relative order changes no pixel, and any order consistent with §6 is exact.
  std::vector<Index3> order = eye;
  order.insert(order.end(), up.begin(), up.end());
  order.insert(order.end(), down.rbegin(), down.rend());
  return order;
}

std::string check_run(const BrickGrid& grid, std::int64_t first, int axis, int length) {
  if (first < 0 || first >= grid.brick_count())
    return "run's first brick " + std::to_string(first) + " of " + std::to_string(grid.brick_count());
  if (axis < 0 || axis > 2) return "run axis " + std::to_string(axis) + " is not 0, 1 or 2";
  if (length < 1 || length > kMaxRunLength)
    return "run length " + std::to_string(length) + " outside 1.." + std::to_string(kMaxRunLength);
  const Index3 b = grid.index(first);
  if (b[axis] + length > grid.counts()[axis])
    return "run of " + std::to_string(length) + " bricks from brick " + std::to_string(first) +
           " leaves the grid on axis " + std::to_string(axis) + " (" + std::to_string(grid.counts()[axis]) + " bricks)";
  return {};
}

TileRect rect_union(const TileRect& a, const TileRect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  const int x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
  const int x1 = std::max(a.x + a.width, b.x + b.width), y1 = std::max(a.y + a.height, b.y + b.height);
  return {x0, y0, x1 - x0, y1 - y0};
}

RunResult render_run(BrickRenderer& renderer, const FrameSetup& frame, const BrickGrid& grid,
                     std::span<const RunBrick> bricks, const TileRect& rect, std::span<const float> alpha_in,
                     const BrickLoader& load) {
  RunResult out;
  if (bricks.empty()) throw Error("a run with no brick to render");
  if (!alpha_in.empty() && alpha_in.size() != std::size_t(rect.pixel_count()))
    throw Error("alpha_in of " + std::to_string(alpha_in.size()) + " values for a run rect of " +
                std::to_string(rect.pixel_count()) + " pixels");
  if (bricks.size() == 1 && bricks[0].rect == rect) {
    // One brick: its own tile, exactly as a job of one brick (contract §5).
    const std::shared_ptr<const BrickData> data = load(bricks[0].brick);
    BrickResult r = renderer.render(*data, BrickJob{bricks[0].brick, rect, alpha_in});
    out.tile = std::move(r.tile);
    out.samples = r.samples;
    out.samples_skipped = r.samples_skipped;
    out.bricks_rendered = 1;
    return out;
  }
  const RenderSettings& s = frame.render;
  // The alpha in front of each brick of the run, composited as the manager's compositor does,
  // so its rays terminate as they would in process (contract §4, §7.2).
  const bool carry_alpha = s.tau < 1 && s.pass_alpha;
  const bool final_alpha = !alpha_in.empty();  // only then may a brick be skipped as opaque
  auto local = [&](TileRect r) {
    r.x -= rect.x;
    r.y -= rect.y;
    return r;
  };
  CpuCompositor tile, alpha;
  tile.begin(rect.width, rect.height);
  if (carry_alpha || final_alpha) {
    alpha.begin(rect.width, rect.height);
    if (final_alpha) {
      std::vector<float> seed(std::size_t(rect.pixel_count()) * 4, 0.0f);
      for (std::size_t i = 0; i < alpha_in.size(); ++i) seed[4 * i + 3] = alpha_in[i];
      alpha.composite(Tile::encode(local(rect), TileFormat::RGBA32F, seed));
    }
  }
  std::vector<float> in_front;
  for (const RunBrick& b : bricks) {
    if (!rect_within(b.rect, rect)) throw Error("a run brick's footprint lies outside the run's rect");
    BrickJob job{b.brick, b.rect, {}};
    if (carry_alpha || final_alpha) {
      in_front.resize(std::size_t(b.rect.pixel_count()));
      alpha.read_alpha(local(b.rect), in_front);
      if (final_alpha && s.tau < 1 && s.skip_opaque && footprint_is_opaque(frame, grid, b.brick, b.rect, in_front)) {
        ++out.bricks_skipped_opaque;
        continue;
      }
      if (carry_alpha) job.alpha_in = in_front;
    }
    const std::shared_ptr<const BrickData> data = load(b.brick);
    BrickResult r = renderer.render(*data, job);
    out.samples += r.samples;
    out.samples_skipped += r.samples_skipped;
    ++out.bricks_rendered;
    r.tile.rect = local(r.tile.rect);
    tile.composite(r.tile);
    if (carry_alpha || final_alpha) alpha.composite(r.tile);
  }
  out.tile = Tile::encode(rect, s.tile_format, tile.finish().rgba);
  return out;
}

}  // namespace bc
