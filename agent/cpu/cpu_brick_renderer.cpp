#include "agent/cpu/cpu_brick_renderer.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <thread>
#include <vector>

#include <emmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "host/error.h"
#include "host/render/grid_ray.h"
#include "host/render/sampling.h"
#include "host/render/voxel_access.h"

namespace bc {

// The transfer function as float segments, evaluated with the rule of
// TransferFunction::evaluate (SPEC §2) without per-sample conversions or divisions. Segment m
// holds where exactly m control points lie at or below s (the later of two equal points wins);
// below the first and from the last point on, a segment is constant (slope 0). A table of 1024
// bins gives m at each bin's lower edge, and a short scan settles the exact one.
struct CpuFloatTf {
  static constexpr int kBins = 1024;
  struct alignas(16) Segment {
    float value[4];  // r, g, b, a at s0
    float slope[4];
    float s0;
  };
  std::vector<float> s;
  std::vector<Segment> segments;  // s.size() + 1
  std::array<std::uint16_t, kBins + 1> first{};

  explicit CpuFloatTf(const TransferFunction& tf) {
    std::vector<std::array<float, 4>> v;
    for (const auto& p : tf.points()) {
      s.push_back(float(p.s));
      v.push_back({float(p.r), float(p.g), float(p.b), float(p.a)});
    }
    const std::size_t n = s.size();
    segments.assign(n + 1, Segment{});
    for (std::size_t m = 0; m <= n && n > 0; ++m) {
      const std::size_t i = m == 0 ? 0 : m - 1;
      Segment& g = segments[m];
      g.s0 = m == 0 ? 0.0f : s[i];
      for (int c = 0; c < 4; ++c) {
        g.value[c] = v[i][c];
        if (m > 0 && m < n && s[m] > s[i]) g.slope[c] = (v[m][c] - v[i][c]) / (s[m] - s[i]);
      }
    }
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

namespace {

struct MarchContext {
  const FrameSetup& frame;
  const std::vector<GridRay>& rays;  // per pixel of the image, or empty: generate each
  const CpuFloatTf& tf;
  const BrickData& brick;
  const BrickJob& job;
  OwnedBox box;
  GridBox cells;

  GridRay ray(int x, int y) const {
    return rays.empty() ? to_grid(frame.rays.ray(x, y), frame.volume) : rays[std::size_t(y) * frame.image.width + x];
  }
};

// SPEC §2 opacity correction with the exponent's case chosen once per brick, not per sample.
enum class AlphaMode { Exact, Half, General };

template <AlphaMode Mode>
inline float corrected(float a, float exponent) {
  if constexpr (Mode == AlphaMode::Exact) return std::clamp(a, 0.0f, 1.0f);
  else if constexpr (Mode == AlphaMode::Half) return a <= 0 ? 0.0f : a >= 1 ? 1.0f : 1 - std::sqrt(1 - a);
  else return sampling::corrected_alpha(a, exponent);
}

// Nearest-neighbour sampling, one ray at a time: positions in double, as the reference takes them.
template <typename T, AlphaMode Mode>
std::uint64_t march_rows_nearest(const MarchContext& m, int row_begin, int row_end, float* out) {
  const FrameSetup& f = m.frame;
  const VoxelView<T> view(m.brick.voxels.data(), m.brick.points);
  const float lo = float(f.window.lo), hi = float(f.window.hi);
  const float exponent = float(f.opacity_exponent);
  const bool terminate = f.render.tau < 1;
  const double one_minus_tau = 1 - f.render.tau;
  const Index3& dims = f.volume.dims;
  const TileRect& rect = m.job.rect;
  std::uint64_t samples = 0;

  for (int ty = row_begin; ty < row_end; ++ty) {
    for (int tx = 0; tx < rect.width; ++tx) {
      const std::int64_t pix = std::int64_t(ty) * rect.width + tx;
      const GridRay ray = m.ray(rect.x + tx, rect.y + ty);
      const auto range = owned_samples(ray, m.box, f.dt);
      // Accumulated in double as transmittance: a ray composites hundreds of samples, and
      // float sums drift past the 1e-5 the reference comparison allows.
      double C[3] = {0, 0, 0}, trans = 1;
      const double T_in = m.job.alpha_in.empty() ? 1.0 : 1.0 - m.job.alpha_in[pix];
      for (std::int64_t k = range.first; k <= range.last; ++k) {
        ++samples;
        std::int64_t n[3];
        for (int a = 0; a < 3; ++a)
          n[a] = std::clamp<std::int64_t>(std::int64_t(std::floor(grid_position(ray, k, f.dt, a) + 0.5)), 0,
                                          dims[a] - 1);
        float value = float(view.at(n[0], n[1], n[2]));
        if constexpr (std::is_same_v<T, float>) {
          if (std::isnan(value)) continue;  // SPEC §1: a NaN voxel makes the sample transparent
          value = sampling::replace_infinity(value, lo, hi);
        }
        const auto rgba = m.tf(sampling::normalise(value, lo, hi));
        const double t = trans * corrected<Mode>(rgba[3], exponent);
        C[0] += t * rgba[0];
        C[1] += t * rgba[1];
        C[2] += t * rgba[2];
        trans -= t;
        // SPEC §4: terminate on the accumulated alpha, counting what lies in front.
        if (terminate && T_in * trans <= one_minus_tau) break;
      }
      float* o = out + 4 * pix;
      o[0] = float(C[0]), o[1] = float(C[1]), o[2] = float(C[2]), o[3] = float(1 - trans);
    }
  }
  return samples;
}

// The 2 x-adjacent corner values at p and p + 1 of each lane, as floats across lanes.
template <typename T>
inline void corner_pairs(const T* const p[4], __m128& v0, __m128& v1) {
  v0 = _mm_setr_ps(float(p[0][0]), float(p[1][0]), float(p[2][0]), float(p[3][0]));
  v1 = _mm_setr_ps(float(p[0][1]), float(p[1][1]), float(p[2][1]), float(p[3][1]));
}

// uint8: the 8 corners of each lane in two 32-bit words, from four 2-byte loads, then spread
// across the lanes with shifts; a conversion per corner per lane would cost twice as much.
inline void corners_u8(const std::uint8_t* const p[4][4], __m128 v[8]) {
  auto pair = [](const std::uint8_t* q) {
    std::uint16_t x;
    std::memcpy(&x, q, 2);
    return std::uint32_t(x);
  };
  auto word = [&](int r, int l) { return int(pair(p[r][l]) | pair(p[r + 1][l]) << 16); };
  const __m128i bytes = _mm_set1_epi32(0xff);
  for (int h = 0; h < 2; ++h) {
    const __m128i w = _mm_setr_epi32(word(2 * h, 0), word(2 * h, 1), word(2 * h, 2), word(2 * h, 3));
    v[4 * h + 0] = _mm_cvtepi32_ps(_mm_and_si128(w, bytes));
    v[4 * h + 1] = _mm_cvtepi32_ps(_mm_and_si128(_mm_srli_epi32(w, 8), bytes));
    v[4 * h + 2] = _mm_cvtepi32_ps(_mm_and_si128(_mm_srli_epi32(w, 16), bytes));
    v[4 * h + 3] = _mm_cvtepi32_ps(_mm_srli_epi32(w, 24));
  }
}

// Trilinear sampling, 4 x-adjacent rays marched in lockstep, SIMD across the rays: one ray's
// samples form a long dependency chain, four give the core independent work. Each lane keeps
// its own exact run [first, last]; lane j-th samples are first + j.
template <typename T, AlphaMode Mode>
std::uint64_t march_rows_trilinear(const MarchContext& m, int row_begin, int row_end, float* out) {
  constexpr bool kFloat = std::is_same_v<T, float>;
  const FrameSetup& f = m.frame;
  const VoxelView<T> view(m.brick.voxels.data(), m.brick.points);
  const float lo = float(f.window.lo), hi = float(f.window.hi);
  const float exponent = float(f.opacity_exponent);
  const bool terminate = f.render.tau < 1;
  const __m128d one_minus_tau = _mm_set1_pd(1 - f.render.tau);
  // The brick's cells relative to its first grid point, as floats: clamping g to them before
  // truncating gives the same cell as clamping the truncated index.
  __m128 cell_lo[3], cell_hi[3];
  for (int a = 0; a < 3; ++a) {
    cell_lo[a] = _mm_set1_ps(float(m.cells.lo[a] - view.lo[a]));
    cell_hi[a] = _mm_set1_ps(float(m.cells.hi[a] - 1 - view.lo[a]));
  }
  const std::ptrdiff_t nx = view.nx, nxy = view.nxy;
  const __m128 lo4 = _mm_set1_ps(lo), hi4 = _mm_set1_ps(hi), range4 = _mm_set1_ps(hi - lo);
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1);
  const __m128 inf = _mm_set1_ps(std::numeric_limits<float>::infinity()), minus_inf = _mm_sub_ps(zero, inf);
  const bool flat = hi == lo;
  constexpr int kChunk = 16;
  const std::size_t tf_points = m.tf.s.size();
  constexpr std::size_t kFewPoints = 16;
  const bool few_points = tf_points <= kFewPoints;
  __m128 tf_s[kFewPoints];
  for (std::size_t i = 0; i < tf_points && few_points; ++i) tf_s[i] = _mm_set1_ps(m.tf.s[i]);
  const TileRect& rect = m.job.rect;
  std::uint64_t samples = 0;

  for (int ty = row_begin; ty < row_end; ++ty) {
    for (int tx0 = 0; tx0 < rect.width; tx0 += 4) {
      alignas(16) float g0[3][4] = {}, step[3][4] = {}, count[4] = {};
      alignas(16) double T_in[4] = {1, 1, 1, 1};
      int end[4] = {0, 0, 0, 0};  // samples each lane takes
      int steps = 0;
      for (int l = 0; l < 4 && tx0 + l < rect.width; ++l) {
        const GridRay ray = m.ray(rect.x + tx0 + l, rect.y + ty);
        const auto range = owned_samples(ray, m.box, f.dt);
        if (range.last < range.first) continue;
        end[l] = int(range.last - range.first) + 1;
        steps = std::max(steps, end[l]);
        count[l] = float(end[l]);
        // Float positions relative to the brick's first point keep their rounding small.
        for (int a = 0; a < 3; ++a) {
          g0[a][l] = float(grid_position(ray, range.first, f.dt, a) - double(view.lo[a]));
          step[a][l] = float(f.dt * ray.d[a]);
        }
        if (!m.job.alpha_in.empty()) T_in[l] = 1.0 - m.job.alpha_in[std::int64_t(ty) * rect.width + tx0 + l];
      }
      if (steps == 0) continue;
      __m128 G0[3], S[3];
      for (int a = 0; a < 3; ++a) G0[a] = _mm_load_ps(g0[a]), S[a] = _mm_load_ps(step[a]);
      const __m128 count4 = _mm_load_ps(count);
      const __m128d T_in01 = _mm_load_pd(T_in), T_in23 = _mm_load_pd(T_in + 2);
      // Accumulated in double as transmittance: a ray composites hundreds of samples, and
      // float sums drift past the 1e-5 the reference comparison allows. Lanes 0-1 and 2-3.
      __m128d trans[2] = {_mm_set1_pd(1), _mm_set1_pd(1)};
      __m128d C[3][2] = {};
      __m128 done = zero;  // lanes stopped early

      // Three passes over chunks of steps: values, then colour and opacity, then compositing.
      // One pass per sample would be a dependency chain longer than the core's reorder window;
      // split, each pass's steps overlap. Steps past a lane's termination are computed, not taken.
      for (int j0 = 0; j0 < steps; j0 += kChunk) {
        const int n = std::min(kChunk, steps - j0);
        __m128 value[kChunk];
        for (int jj = 0; jj < n; ++jj) {
          const __m128 fj = _mm_set1_ps(float(j0 + jj));
          __m128 w[3];
          alignas(16) std::int32_t c[3][4];
          for (int a = 0; a < 3; ++a) {
            const __m128 g = _mm_add_ps(G0[a], _mm_mul_ps(fj, S[a]));
            // The cell is clamped to the brick: float rounding may put g a hair outside it.
            // Truncation equals floor there (cell_lo >= 0).
            const __m128i ci = _mm_cvttps_epi32(_mm_min_ps(_mm_max_ps(g, cell_lo[a]), cell_hi[a]));
            w[a] = _mm_sub_ps(g, _mm_cvtepi32_ps(ci));
            _mm_store_si128(reinterpret_cast<__m128i*>(c[a]), ci);
          }
          const T* p[4][4];  // the rows (y, z) = (0, 0), (1, 0), (0, 1), (1, 1), then the lane
          for (int l = 0; l < 4; ++l) {
            p[0][l] = view.data + (c[0][l] + nx * c[1][l] + nxy * c[2][l]);
            p[1][l] = p[0][l] + nx;
            p[2][l] = p[0][l] + nxy;
            p[3][l] = p[0][l] + nxy + nx;
          }
          __m128 v[8];
          if constexpr (std::is_same_v<T, std::uint8_t>) {
            corners_u8(p, v);
          } else {
            for (int r = 0; r < 4; ++r) corner_pairs<T>(p[r], v[2 * r], v[2 * r + 1]);
          }
          if constexpr (kFloat)
            for (__m128& q : v) {
              // SPEC §1: +-Inf become hi and lo; NaN stays and makes the value NaN.
              const __m128 pos = _mm_cmpeq_ps(q, inf), neg = _mm_cmpeq_ps(q, minus_inf);
              q = _mm_or_ps(_mm_andnot_ps(_mm_or_ps(pos, neg), q),
                            _mm_or_ps(_mm_and_ps(pos, hi4), _mm_and_ps(neg, lo4)));
            }
          auto lerp = [](__m128 x, __m128 y, __m128 t) { return _mm_add_ps(x, _mm_mul_ps(t, _mm_sub_ps(y, x))); };
          const __m128 x00 = lerp(v[0], v[1], w[0]), x10 = lerp(v[2], v[3], w[0]);
          const __m128 x01 = lerp(v[4], v[5], w[0]), x11 = lerp(v[6], v[7], w[0]);
          value[jj] = lerp(lerp(x00, x10, w[1]), lerp(x01, x11, w[1]), w[2]);
        }

        __m128 colour[kChunk][4];  // r, g, b, alpha across the lanes; alpha 0 where transparent
        for (int jj = 0; jj < n; ++jj) {
          // SPEC §1 normalisation; max(s, 0) also turns a NaN value into 0 for the lookup.
          const __m128 x = value[jj];
          const __m128 s4 = flat ? _mm_and_ps(_mm_cmpge_ps(x, lo4), one)
                                 : _mm_min_ps(_mm_max_ps(_mm_div_ps(_mm_sub_ps(x, lo4), range4), zero), one);
          alignas(16) float sv[4];
          alignas(16) std::int32_t seg[4];
          _mm_store_ps(sv, s4);
          if (few_points) {
            // The segment is the number of control points at or below s: counted across the
            // lanes without a branch, where a scan per lane mispredicts.
            __m128i count = _mm_setzero_si128();
            for (std::size_t i = 0; i < tf_points; ++i)
              count = _mm_sub_epi32(count, _mm_castps_si128(_mm_cmple_ps(tf_s[i], s4)));
            _mm_store_si128(reinterpret_cast<__m128i*>(seg), count);
          } else {
            for (int l = 0; l < 4; ++l) seg[l] = int(&m.tf.segment(sv[l]) - m.tf.segments.data());
          }
          __m128* rgba = colour[jj];
          for (int l = 0; l < 4; ++l) {
            const CpuFloatTf::Segment& g = m.tf.segments[std::size_t(seg[l])];
            const __m128 d = _mm_set1_ps(sv[l] - g.s0);
            rgba[l] = _mm_add_ps(_mm_load_ps(g.value), _mm_mul_ps(d, _mm_load_ps(g.slope)));
          }
          _MM_TRANSPOSE4_PS(rgba[0], rgba[1], rgba[2], rgba[3]);
          const __m128 a = rgba[3];
          __m128 alpha;
          if constexpr (Mode == AlphaMode::Exact) {
            alpha = _mm_min_ps(_mm_max_ps(a, zero), one);
          } else if constexpr (Mode == AlphaMode::Half) {
            const __m128 inner = _mm_sub_ps(one, _mm_sqrt_ps(_mm_max_ps(_mm_sub_ps(one, a), zero)));
            const __m128 opaque = _mm_cmpge_ps(a, one);
            alpha = _mm_or_ps(_mm_and_ps(opaque, one), _mm_andnot_ps(opaque, _mm_and_ps(_mm_cmpgt_ps(a, zero), inner)));
          } else {
            alignas(16) float av[4];
            _mm_store_ps(av, a);
            for (float& q : av) q = sampling::corrected_alpha(q, exponent);
            alpha = _mm_load_ps(av);
          }
          // SPEC §1: a NaN value (a NaN corner) makes the sample transparent.
          if constexpr (kFloat) alpha = _mm_and_ps(alpha, _mm_cmpord_ps(x, x));
          rgba[3] = alpha;
        }

        for (int jj = 0; jj < n; ++jj) {
          const int j = j0 + jj;
          const __m128 active = _mm_andnot_ps(done, _mm_cmplt_ps(_mm_set1_ps(float(j)), count4));
          const __m128* rgba = colour[jj];
          const __m128 alpha = _mm_and_ps(rgba[3], active);
          const __m128d alpha2[2] = {_mm_cvtps_pd(alpha), _mm_cvtps_pd(_mm_movehl_ps(alpha, alpha))};
          __m128d weight[2];
          for (int h = 0; h < 2; ++h) {
            weight[h] = _mm_mul_pd(trans[h], alpha2[h]);
            trans[h] = _mm_sub_pd(trans[h], weight[h]);
          }
          for (int ch = 0; ch < 3; ++ch) {
            const __m128 cv = rgba[ch];
            C[ch][0] = _mm_add_pd(C[ch][0], _mm_mul_pd(weight[0], _mm_cvtps_pd(cv)));
            C[ch][1] = _mm_add_pd(C[ch][1], _mm_mul_pd(weight[1], _mm_cvtps_pd(_mm_movehl_ps(cv, cv))));
          }
          // SPEC §4: terminate on the accumulated alpha, counting what lies in front.
          if (terminate) {
            const int stop01 = _mm_movemask_pd(_mm_cmple_pd(_mm_mul_pd(T_in01, trans[0]), one_minus_tau));
            const int stop23 = _mm_movemask_pd(_mm_cmple_pd(_mm_mul_pd(T_in23, trans[1]), one_minus_tau));
            const int stop = (stop01 | stop23 << 2) & _mm_movemask_ps(active);
            if (stop) {
              for (int l = 0; l < 4; ++l)
                if (stop >> l & 1) end[l] = j + 1;
              done = _mm_or_ps(done, _mm_castsi128_ps(_mm_setr_epi32(-(stop & 1), -(stop >> 1 & 1),
                                                                     -(stop >> 2 & 1), -(stop >> 3 & 1))));
            }
          }
        }
        if (_mm_movemask_ps(_mm_andnot_ps(done, _mm_cmplt_ps(_mm_set1_ps(float(j0 + n)), count4))) == 0) break;
      }
      alignas(16) double out_c[3][4], out_t[4];
      for (int h = 0; h < 2; ++h) {
        for (int ch = 0; ch < 3; ++ch) _mm_store_pd(&out_c[ch][2 * h], C[ch][h]);
        _mm_store_pd(&out_t[2 * h], trans[h]);
      }
      for (int l = 0; l < 4 && tx0 + l < rect.width; ++l) {
        if (end[l] == 0) continue;
        samples += std::uint64_t(end[l]);
        float* o = out + 4 * (std::int64_t(ty) * rect.width + tx0 + l);
        o[0] = float(out_c[0][l]), o[1] = float(out_c[1][l]), o[2] = float(out_c[2][l]), o[3] = float(1 - out_t[l]);
      }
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
  tf_ = std::make_shared<CpuFloatTf>(frame.transfer_function);
  // Every brick a pixel's ray meets would build the same ray again (4-7 bricks a pixel here):
  // build each once per frame, exactly as render() would, while the image is not huge.
  const int w = frame.image.width, h = frame.image.height;
  rays_.clear();
  if (std::int64_t(w) * h > kMaxCachedRays) return;
  rays_.resize(std::size_t(w) * h);
  arena_->execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
      for (int y = rows.begin(); y < rows.end(); ++y)
        for (int x = 0; x < w; ++x) rays_[std::size_t(y) * w + x] = to_grid(frame_->rays.ray(x, y), frame_->volume);
    });
  });
}

BrickResult CpuBrickRenderer::render(const BrickData& brick, const BrickJob& job) {
  if (!frame_) throw Error("CpuBrickRenderer: render() before begin_frame()");
  require_points(brick, *grid_, job.brick, frame_->ghost);
  const TileRect& rect = job.rect;
  std::vector<float> rgba(static_cast<std::size_t>(rect.pixel_count()) * 4, 0.0f);
  const MarchContext m{*frame_, rays_, *tf_, brick, job, owned_box(*grid_, job.brick), grid_->cells(job.brick)};
  const bool nearest = frame_->render.interpolation == Interpolation::Nearest;
  const float exponent = float(frame_->opacity_exponent);
  const AlphaMode mode = exponent == 1.0f ? AlphaMode::Exact : exponent == 0.5f ? AlphaMode::Half : AlphaMode::General;
  std::atomic<std::uint64_t> samples{0};
  arena_->execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, rect.height, 2), [&](const tbb::blocked_range<int>& rows) {
      const std::uint64_t n = dispatch_voxel_type(brick.type, [&](auto tag) {
        using T = decltype(tag);
        auto march = [&]<AlphaMode M>() {
          return nearest ? march_rows_nearest<T, M>(m, rows.begin(), rows.end(), rgba.data())
                         : march_rows_trilinear<T, M>(m, rows.begin(), rows.end(), rgba.data());
        };
        switch (mode) {
          case AlphaMode::Exact: return march.template operator()<AlphaMode::Exact>();
          case AlphaMode::Half: return march.template operator()<AlphaMode::Half>();
          case AlphaMode::General: break;
        }
        return march.template operator()<AlphaMode::General>();
      });
      samples += n;
    });
  });
  return BrickResult{Tile::encode(rect, frame_->render.tile_format, rgba), samples.load()};
}

}  // namespace bc
