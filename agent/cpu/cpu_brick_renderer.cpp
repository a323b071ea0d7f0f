#include "agent/cpu/cpu_brick_renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "host/error.h"
#include "host/render/grid_ray.h"
#include "host/render/sampling.h"
#include "host/render/voxel_access.h"

namespace bc {

namespace {

// The transfer function as float segments, evaluated with the rule of
// TransferFunction::evaluate (SPEC §2) without per-sample conversions or divisions: a table of
// 1024 bins names the first candidate segment, and a short scan settles the exact one.
struct FloatTf {
  static constexpr int kBins = 1024;
  std::vector<float> s;
  std::vector<std::array<float, 4>> v, slope;
  std::array<std::uint16_t, kBins + 1> first{};

  explicit FloatTf(const TransferFunction& tf) {
    for (const auto& p : tf.points()) {
      s.push_back(float(p.s));
      v.push_back({float(p.r), float(p.g), float(p.b), float(p.a)});
    }
    slope.resize(v.size());
    for (std::size_t i = 0; i + 1 < v.size(); ++i)
      if (s[i + 1] > s[i])
        for (int c = 0; c < 4; ++c) slope[i][c] = (v[i + 1][c] - v[i][c]) / (s[i + 1] - s[i]);
    for (int b = 0; b <= kBins; ++b) {
      const float lo = float(b) / kBins;
      std::size_t i = 0;
      while (i + 1 < s.size() && s[i + 1] <= lo) ++i;
      first[b] = static_cast<std::uint16_t>(i);
    }
  }

  std::array<float, 4> operator()(float x) const {
    const std::size_t n = s.size();
    if (n == 0) return {0, 0, 0, 0};
    if (x < s[0]) return v[0];
    std::size_t i = first[static_cast<int>(x * kBins)];
    while (i + 1 < n && s[i + 1] <= x) ++i;
    if (i + 1 == n) return v[i];
    const float d = x - s[i];
    const auto& a = v[i];
    const auto& k = slope[i];
    return {a[0] + d * k[0], a[1] + d * k[1], a[2] + d * k[2], a[3] + d * k[3]};
  }
};

struct MarchContext {
  const FrameSetup& frame;
  const BrickGrid& grid;
  const BrickData& brick;
  const BrickJob& job;
  FloatTf tf;
  OwnedBox box;
  GridBox cells;
};

template <typename T, bool Nearest>
std::uint64_t march_rows(const MarchContext& m, int row_begin, int row_end, float* out) {
  const FrameSetup& f = m.frame;
  const VoxelView<T> view(m.brick.voxels.data(), m.brick.points);
  const float lo = float(f.window.lo), hi = float(f.window.hi);
  const float exponent = float(f.opacity_exponent);
  const bool terminate = f.render.tau < 1;
  const double one_minus_tau = 1 - f.render.tau;
  // The brick's cells, relative to its first grid point.
  std::int64_t cell_lo[3], cell_hi[3];
  for (int a = 0; a < 3; ++a) {
    cell_lo[a] = m.cells.lo[a] - view.lo[a];
    cell_hi[a] = m.cells.hi[a] - 1 - view.lo[a];
  }
  const Index3& dims = f.volume.dims;
  const TileRect& rect = m.job.rect;
  std::uint64_t samples = 0;

  for (int ty = row_begin; ty < row_end; ++ty) {
    for (int tx = 0; tx < rect.width; ++tx) {
      const std::int64_t pix = std::int64_t(ty) * rect.width + tx;
      float* o = out + 4 * pix;
      const GridRay ray = to_grid(f.rays.ray(rect.x + tx, rect.y + ty), f.volume);
      const auto range = owned_samples(ray, m.box, f.dt);
      // Accumulated in double: a ray composites hundreds of samples, and float sums drift
      // past the 1e-5 the reference comparison allows.
      double C[3] = {0, 0, 0}, A = 0;
      const double T_in = m.job.alpha_in.empty() ? 1.0 : 1.0 - m.job.alpha_in[pix];
      // Float positions relative to the brick's first point keep their rounding small.
      float g0[3], step[3];
      for (int a = 0; a < 3; ++a) {
        g0[a] = float(grid_position(ray, range.first, f.dt, a) - double(view.lo[a]));
        step[a] = float(f.dt * ray.d[a]);
      }
      for (std::int64_t k = range.first; k <= range.last; ++k) {
        ++samples;
        float value;
        if constexpr (Nearest) {
          std::int64_t n[3];
          for (int a = 0; a < 3; ++a)
            n[a] = std::clamp<std::int64_t>(std::int64_t(std::floor(grid_position(ray, k, f.dt, a) + 0.5)), 0,
                                            dims[a] - 1);
          value = float(view.at(n[0], n[1], n[2]));
          if constexpr (std::is_same_v<T, float>) value = sampling::replace_infinity(value, lo, hi);
        } else {
          const float j = float(k - range.first);
          std::int64_t c[3];
          float w[3];
          for (int a = 0; a < 3; ++a) {
            const float g = g0[a] + j * step[a];
            // The cell is clamped to the brick: float rounding may put g a hair outside it.
            // Truncation equals floor here: g < 0 only by rounding, and cell_lo >= 0.
            c[a] = std::clamp<std::int64_t>(static_cast<std::int64_t>(g), cell_lo[a], cell_hi[a]);
            w[a] = g - float(c[a]);
          }
          const T* p = &view.data[c[0] + view.nx * c[1] + view.nxy * c[2]];
          float v[8] = {float(p[0]), float(p[1]), float(p[view.nx]), float(p[view.nx + 1]),
                        float(p[view.nxy]), float(p[view.nxy + 1]), float(p[view.nxy + view.nx]),
                        float(p[view.nxy + view.nx + 1])};
          if constexpr (std::is_same_v<T, float>) {
            bool nan = false;
            for (float& x : v) {
              nan |= std::isnan(x);
              x = sampling::replace_infinity(x, lo, hi);
            }
            if (nan) continue;  // SPEC §1: a NaN corner makes the sample transparent
          }
          const float x00 = v[0] + w[0] * (v[1] - v[0]), x10 = v[2] + w[0] * (v[3] - v[2]);
          const float x01 = v[4] + w[0] * (v[5] - v[4]), x11 = v[6] + w[0] * (v[7] - v[6]);
          const float y0 = x00 + w[1] * (x10 - x00), y1 = x01 + w[1] * (x11 - x01);
          value = y0 + w[2] * (y1 - y0);
        }
        if constexpr (std::is_same_v<T, float>)
          if (std::isnan(value)) continue;
        const float s = sampling::normalise(value, lo, hi);
        const auto rgba = m.tf(s);
        const double alpha = sampling::corrected_alpha(rgba[3], exponent);
        const double t = (1.0 - A) * alpha;
        C[0] += t * rgba[0];
        C[1] += t * rgba[1];
        C[2] += t * rgba[2];
        A += t;
        // SPEC §4: terminate on the accumulated alpha, counting what lies in front.
        if (terminate && T_in * (1.0 - A) <= one_minus_tau) break;
      }
      o[0] = float(C[0]), o[1] = float(C[1]), o[2] = float(C[2]), o[3] = float(A);
    }
  }
  return samples;
}

}  // namespace

CpuBrickRenderer::CpuBrickRenderer(int threads)
    : threads_(threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()))),
      arena_(std::make_unique<tbb::task_arena>(threads_)) {}

CpuBrickRenderer::~CpuBrickRenderer() = default;

std::string CpuBrickRenderer::device() const { return "cpu (" + std::to_string(threads_) + " threads)"; }

void CpuBrickRenderer::begin_frame(const FrameSetup& frame, const BrickGrid& grid) {
  frame_.emplace(frame);
  grid_.emplace(grid);
}

BrickResult CpuBrickRenderer::render(const BrickData& brick, const BrickJob& job) {
  if (!frame_) throw Error("CpuBrickRenderer: render() before begin_frame()");
  const TileRect& rect = job.rect;
  std::vector<float> rgba(static_cast<std::size_t>(rect.pixel_count()) * 4, 0.0f);
  MarchContext m{*frame_, *grid_, brick, job, FloatTf(frame_->transfer_function), owned_box(*grid_, job.brick),
                 grid_->cells(job.brick)};
  const bool nearest = frame_->render.interpolation == Interpolation::Nearest;
  std::atomic<std::uint64_t> samples{0};
  arena_->execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, rect.height, 2), [&](const tbb::blocked_range<int>& rows) {
      const std::uint64_t n = dispatch_voxel_type(brick.type, [&](auto tag) {
        using T = decltype(tag);
        return nearest ? march_rows<T, true>(m, rows.begin(), rows.end(), rgba.data())
                       : march_rows<T, false>(m, rows.begin(), rows.end(), rgba.data());
      });
      samples += n;
    });
  });
  return BrickResult{Tile::encode(rect, frame_->render.tile_format, rgba), samples.load()};
}

}  // namespace bc
