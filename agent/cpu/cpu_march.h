#pragma once
// What the CPU caster's marches share (agent/cpu/cpu_brick_renderer.cpp, the SSE2 path, and
// agent/cpu/march_avx2.cpp, the AVX2 one): the float transfer function, a brick's march context,
// and the exact start of a packet of W adjacent rays (contract §4, §7.3). Internal to agent/cpu.
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "agent/cpu/opacity_table.h"
#include "host/render/brick_renderer.h"
#include "host/render/grid_ray.h"
#include "host/render/macrocells.h"
#include "host/render/shading.h"
#include "host/render/tf_segments.h"

namespace bc {

// The transfer function as float segments (host/render/tf_segments.h, the Vulkan caster's
// too), evaluated with the rule of TransferFunction::evaluate (contract §2) without per-sample
// conversions or divisions; the later of two equal points wins. A table of 1024 bins gives the
// segment at each bin's lower edge, and a short scan settles the exact one.
struct CpuFloatTf {
  static constexpr int kBins = 1024;
  using Segment = TfSegment;
  std::vector<float> s;
  std::vector<Segment> segments;  // s.size() + 1
  std::array<std::uint16_t, kBins + 1> first{};

  explicit CpuFloatTf(const TransferFunction& tf) : segments(tf_segments(tf)) {
    for (const auto& p : tf.points()) s.push_back(float(p.s));
    const std::size_t n = s.size();
    for (int b = 0; b <= kBins; ++b) {
      const float lo = float(b) / kBins;
      std::size_t m = 0;
      while (m < n && s[m] <= lo) ++m;
      first[b] = static_cast<std::uint16_t>(m);
    }
  }

  // The segment of x in [0, 1].
  const Segment& segment(float x) const {
    std::size_t m = first[static_cast<int>(x * kBins)];
    while (m < s.size() && s[m] <= x) ++m;
    return segments[m];
  }

  std::array<float, 4> operator()(float x) const {
    const Segment& g = segment(x);
    const float d = x - g.s0;
    return {g.value[0] + d * g.slope[0], g.value[1] + d * g.slope[1], g.value[2] + d * g.slope[2],
            g.value[3] + d * g.slope[3]};
  }
};

namespace cpu_march {

struct MarchContext {
  const FrameSetup& frame;
  const std::vector<GridRay>& rays;  // per pixel of image rows rays_y0.., or empty: generate each
  const CpuFloatTf& tf;
  const BrickData& brick;
  const BrickJob& job;
  OwnedBox box;
  GridBox cells;
  OwnedBox domain;               // contract §1 D: whether p_{k-1} counts for pre-integration
  const float* table = nullptr;  // contract §11 entries, 4 floats each (PreintegrationTable layout), or null
  int table_n = 0;
  const float* gradients = nullptr;             // contract §10 per grid point of brick.points, 4 floats each, or null
  const OpacityTable* opacity_table = nullptr;  // contract §2 for exponents other than 1 and 1/2, when it is accurate
  shading::Headlight<float> light{};
  // contract §13: a brick of level l reads its level's grid, at position g / 2^l (lod_scale) with
  // the level's dims; positions, ownership and membership stay level 0's. Level 0: 1 and the dims.
  double lod_scale = 1;
  Index3 lod_dims{0, 0, 0};
  // contract §7.3: the brick's macrocells and which are empty this frame; null when none is
  // skipped (nearest sampling, pre-integration, render.skip_macrocells off, or none empty).
  const MacrocellRanges* macrocells = nullptr;
  const std::uint8_t* empty_macrocells = nullptr;

  GridRay ray(int x, int y) const {
    return rays.empty() ? frame.grid_ray(x, y) : rays[std::size_t(y - rays_y0) * frame.image.width + x];
  }
  int rays_y0 = 0;  // the first image row `rays` holds
  // The unit world direction of a grid ray (grid units are world units over the spacing).
  void world_direction(const GridRay& r, float out[3]) const {
    for (int a = 0; a < 3; ++a) out[a] = float(r.d[a] * frame.volume.spacing[a]);
  }
};

// Samples a march took, and the transparent ones it skipped in empty macrocells (contract §7.3)
// before the ray ended: together, those it would have taken without skipping.
struct MarchCount {
  std::uint64_t taken = 0, skipped = 0;
};

// contract §2 opacity correction with the exponent's case chosen once per brick, not per sample.
enum class AlphaMode { Exact, Half, General };

// W x-adjacent rays of a tile row (4 on SSE2, 8 on AVX2), as the trilinear marches start them: each lane's exact
// run of samples (contract §4), its first position and step relative to the brick's first
// point (float positions near 0 keep their rounding small), and what it needs besides.
template <int W>
struct Lanes {
  alignas(32) float g0[3][W] = {}, step[3][W] = {}, count[W] = {};
  alignas(32) float dir[3][W] = {};  // Shade: unit world direction
  alignas(32) float front[W] = {};   // Preint: 1 where p_{k-1} of the first sample counts
  alignas(32) double T_in[W];        // transmittance in front of the brick
  int end[W] = {};                   // samples each lane takes (lowered when it terminates)
  int steps = 0;                     // the most of them
  // contract §7.3: each lane's runs of samples outside empty macrocells; taken sample j of a lane
  // is its sample j + (the begin of the run holding j - the samples taken before that run).
  static constexpr int kRuns = kKeptRunCapacity;
  KeptRun runs[W][kRuns];
  int run_count[W] = {};
  int total[W] = {};  // the lane's owned samples, skipped ones included
};

// The shift from taken sample j to the ray's sample of lane l (contract §7.3).
template <int W>
inline int lane_shift(const Lanes<W>& lanes, int l, int j) {
  int r = 0;
  while (r + 1 < lanes.run_count[l] && lanes.runs[l][r].taken_end <= j) ++r;
  return lanes.runs[l][r].begin - (r > 0 ? lanes.runs[l][r - 1].taken_end : 0);
}

template <int W, bool Shade, bool Preint>
[[gnu::always_inline]] inline Lanes<W> start_lanes(const MarchContext& m, const Index3& view_lo, int tx0, int ty) {
  const FrameSetup& f = m.frame;
  const TileRect& rect = m.job.rect;
  Lanes<W> lanes;
  for (double& t : lanes.T_in) t = 1;
  for (int l = 0; l < W && tx0 + l < rect.width; ++l) {
    const GridRay ray = m.ray(rect.x + tx0 + l, rect.y + ty);
    const auto range = owned_samples(ray, m.box, f.dt);
    if (range.last < range.first) continue;
    if (!m.job.alpha_in.empty()) lanes.T_in[l] = 1.0 - m.job.alpha_in[std::int64_t(ty) * rect.width + tx0 + l];
    lanes.total[l] = int(range.last - range.first) + 1;
    // contract §7.3: a ray that alpha_in alone ends stops after its first sample, skipped or not.
    const bool ends_at_once = f.render.tau < 1 && lanes.T_in[l] <= 1 - f.render.tau;
    if (m.empty_macrocells && !ends_at_once) {
      lanes.run_count[l] = kept_runs(*m.macrocells, m.empty_macrocells, ray, f.dt, range.first, range.last,
                                     lanes.runs[l], Lanes<W>::kRuns);
    } else {
      lanes.runs[l][0] = {0, lanes.total[l]};
      lanes.run_count[l] = 1;
    }
    if (lanes.run_count[l] == 0) continue;  // every sample transparent: the pixel stays (0, 0, 0, 0)
    lanes.end[l] = lanes.runs[l][lanes.run_count[l] - 1].taken_end;
    lanes.steps = std::max(lanes.steps, lanes.end[l]);
    lanes.count[l] = float(lanes.end[l]);
    for (int a = 0; a < 3; ++a) {
      // contract §13: the level's position g / 2^l (lod_scale 1 at level 0 changes no bit).
      lanes.g0[a][l] = float(grid_position(ray, range.first, f.dt, a) * m.lod_scale - double(view_lo[a]));
      lanes.step[a][l] = float(f.dt * ray.d[a] * m.lod_scale);
    }
    if constexpr (Shade) {
      float d[3];
      m.world_direction(ray, d);
      for (int a = 0; a < 3; ++a) lanes.dir[a][l] = d[a];
    }
    // contract §11: p_{k-1} of the first sample counts when k > 1 and it is in D (exact, in double).
    if constexpr (Preint)
      lanes.front[l] = range.first > 1 && owns_sample(ray, range.first - 1, f.dt, m.domain) ? 1.0f : 0.0f;
  }
  return lanes;
}

// contract §7.3: taken step j of lane l is at its step j + shift[l]; shift changes at the end of
// a run (next_switch: the first taken step where some lane's does).
template <int W>
struct RunCursor {
  alignas(32) std::int32_t shift[W] = {};
  int run[W] = {};
  int next_switch = std::numeric_limits<int>::max();

  explicit RunCursor(const Lanes<W>& lanes) {
    for (int l = 0; l < W; ++l) shift[l] = lanes.run_count[l] > 0 ? lanes.runs[l][0].begin : 0;
    settle(lanes, 0);
  }
  // Moves each lane to the run holding taken step j.
  void settle(const Lanes<W>& lanes, int j) {
    next_switch = std::numeric_limits<int>::max();
    for (int l = 0; l < W; ++l) {
      while (run[l] + 1 < lanes.run_count[l] && lanes.runs[l][run[l]].taken_end <= j) {
        ++run[l];
        shift[l] = lanes.runs[l][run[l]].begin - lanes.runs[l][run[l] - 1].taken_end;
      }
      if (run[l] + 1 < lanes.run_count[l]) next_switch = std::min(next_switch, lanes.runs[l][run[l]].taken_end);
    }
  }
};

// A packet's pixels into out (rows of rect.width, 4 floats a pixel) and its samples into the
// count: colour sums c and transmittance t per lane, terminated: the lanes that stopped early.
template <int W>
void finish_lanes(const Lanes<W>& lanes, const double c[3][W], const double t[W], int terminated, int tx0, int ty,
                  int width, float* out, MarchCount& samples) {
  for (int l = 0; l < W && tx0 + l < width; ++l) {
    const int end = lanes.end[l];
    if (end == 0) {
      samples.skipped += std::uint64_t(lanes.total[l]);
      continue;
    }
    samples.taken += std::uint64_t(end);
    // Skipped before its last taken sample, and after it when the ray did not terminate.
    samples.skipped += std::uint64_t(terminated >> l & 1 ? lane_shift(lanes, l, end - 1) : lanes.total[l] - end);
    float* o = out + 4 * (std::int64_t(ty) * width + tx0 + l);
    o[0] = float(c[0][l]), o[1] = float(c[1][l]), o[2] = float(c[2][l]), o[3] = float(1 - t[l]);
  }
}

}  // namespace cpu_march
}  // namespace bc
