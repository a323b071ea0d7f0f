#include "agent/cpu/cpu_brick_renderer.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <emmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "agent/cpu/cpu_march.h"
#include "agent/cpu/march_avx2.h"
#include "agent/cpu/opacity_table.h"
#include "agent/cpu/simd_math.h"
#include "host/error.h"
#include "host/render/brick_lod.h"
#include "host/render/grid_gradients.h"
#include "host/render/grid_ray.h"
#include "host/render/macrocells.h"
#include "host/render/preintegration_table.h"
#include "host/render/sampling.h"
#include "host/render/shading.h"
#include "host/render/tf_segments.h"
#include "host/render/voxel_access.h"

namespace bc {

namespace {

using namespace cpu_march;

template <AlphaMode Mode>
inline float corrected(float a, float exponent) {
  if constexpr (Mode == AlphaMode::Exact)
    return std::clamp(a, 0.0f, 1.0f);
  else if constexpr (Mode == AlphaMode::Half)
    return a <= 0 ? 0.0f : a >= 1 ? 1.0f : 1 - std::sqrt(1 - a);
  else
    return sampling::corrected_alpha(a, exponent);
}

// contract §11, nearest sampling: s_f's value for a ray's first sample k in the brick, the voxel
// nearest p_{k-1} (in the ghost layers) when k > 1 and p_{k-1} is in D, else NaN (the caller
// then takes s_f = s_b, as for a NaN voxel). The trilinear packets interpolate it themselves.
template <typename T>
float front_value_nearest(const MarchContext& m, const VoxelView<T>& view, const GridRay& ray, std::int64_t k) {
  const FrameSetup& f = m.frame;
  if (k <= 1 || !owns_sample(ray, k - 1, f.dt, m.domain)) return std::numeric_limits<float>::quiet_NaN();
  std::int64_t n[3];
  for (int a = 0; a < 3; ++a)
    n[a] = std::clamp<std::int64_t>(std::int64_t(std::floor(grid_position(ray, k - 1, f.dt, a) * m.lod_scale + 0.5)), 0,
                                    m.lod_dims[a] - 1);
  return voxel_value(view, n[0], n[1], n[2], float(f.window.lo), float(f.window.hi));
}

// The premultiplied (r, g, b, a) of contract §11's table at scalars (s_f, s_b), bilinear.
inline __m128 table_lookup(const MarchContext& m, float s_front, float s_back) {
  int i0, j0;
  float wi, wj;
  table_cell(s_front, m.table_n, i0, wi);
  table_cell(s_back, m.table_n, j0, wj);
  const float* e00 = m.table + 4 * (std::size_t(i0) * m.table_n + std::size_t(j0));
  const float* e10 = e00 + 4 * std::size_t(m.table_n);
  auto lerp = [](__m128 x, __m128 y, float t) { return _mm_add_ps(x, _mm_mul_ps(_mm_set1_ps(t), _mm_sub_ps(y, x))); };
  return lerp(lerp(_mm_loadu_ps(e00), _mm_loadu_ps(e00 + 4), wj), lerp(_mm_loadu_ps(e10), _mm_loadu_ps(e10 + 4), wj),
              wi);
}

// Nearest-neighbour sampling, one ray at a time: positions in double, as the reference takes them.
template <typename T, AlphaMode Mode>
MarchCount march_rows_nearest(const MarchContext& m, int row_begin, int row_end, float* out) {
  const FrameSetup& f = m.frame;
  const VoxelView<T> view(m.brick.voxels.data(), m.brick.points);
  const float lo = float(f.window.lo), hi = float(f.window.hi);
  const float exponent = float(f.opacity_exponent);
  const bool terminate = f.render.tau < 1;
  const double one_minus_tau = 1 - f.render.tau;
  const Index3& dims = m.lod_dims;
  const TileRect& rect = m.job.rect;
  const bool shade = m.gradients, preint = m.table;
  std::uint64_t samples = 0;

  for (int ty = row_begin; ty < row_end; ++ty) {
    for (int tx = 0; tx < rect.width; ++tx) {
      const std::int64_t pix = std::int64_t(ty) * rect.width + tx;
      const GridRay ray = m.ray(rect.x + tx, rect.y + ty);
      const auto range = owned_samples(ray, m.box, f.dt);
      float dir[3];
      m.world_direction(ray, dir);
      // Accumulated in double as transmittance: a ray composites hundreds of samples, and
      // float sums drift past the 1e-5 the reference comparison allows.
      double C[3] = {0, 0, 0}, trans = 1;
      const double T_in = m.job.alpha_in.empty() ? 1.0 : 1.0 - m.job.alpha_in[pix];
      float previous = range.first <= range.last && preint ? front_value_nearest(m, view, ray, range.first) : 0.0f;
      for (std::int64_t k = range.first; k <= range.last; ++k) {
        ++samples;
        std::int64_t n[3];
        for (int a = 0; a < 3; ++a)
          n[a] = std::clamp<std::int64_t>(std::int64_t(std::floor(grid_position(ray, k, f.dt, a) * m.lod_scale + 0.5)),
                                          0, dims[a] - 1);
        const float value = voxel_value(view, n[0], n[1], n[2], lo, hi);
        const float front = previous;
        previous = value;
        if (std::isnan(value)) {
          // contract §1: a NaN voxel makes the sample transparent; §4: it is still taken, and the
          // termination test runs after it (a ray's first sample may end it on alpha_in alone).
          if (terminate && T_in * trans <= one_minus_tau) break;
          continue;
        }
        const float s = sampling::normalise(value, lo, hi);
        float cosine = -1;
        if (shade) {
          const float* g =
              m.gradients + 4 * ((n[0] - view.lo[0]) + view.nx * (n[1] - view.lo[1]) + view.nxy * (n[2] - view.lo[2]));
          cosine = shading::headlight_cosine(g, dir);
        }
        float c[3], alpha;  // premultiplied
        if (preint) {
          alignas(16) float e[4];
          _mm_store_ps(e, table_lookup(m, std::isnan(front) ? s : sampling::normalise(front, lo, hi), s));
          alpha = e[3];
          for (int ch = 0; ch < 3; ++ch) c[ch] = cosine < 0 ? e[ch] : m.light.premultiplied(e[ch], alpha, cosine);
        } else {
          const auto rgba = m.tf(s);
          alpha = corrected<Mode>(rgba[3], exponent);
          for (int ch = 0; ch < 3; ++ch) c[ch] = alpha * (cosine < 0 ? rgba[ch] : m.light.straight(rgba[ch], cosine));
        }
        for (int ch = 0; ch < 3; ++ch) C[ch] += trans * c[ch];
        trans -= trans * alpha;
        // contract §4: terminate on the accumulated alpha, counting what lies in front.
        if (terminate && T_in * trans <= one_minus_tau) break;
      }
      float* o = out + 4 * pix;
      o[0] = float(C[0]), o[1] = float(C[1]), o[2] = float(C[2]), o[3] = float(1 - trans);
    }
  }
  return {samples, 0};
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

// The parts of a trilinear sample across 4 lanes (march_rows_trilinear), each inlined into
// the march: helpers for the reader, the same instructions for the compiler.
#define BC_LANES [[gnu::always_inline]] inline

BC_LANES __m128 lerp4(__m128 x, __m128 y, __m128 t) { return _mm_add_ps(x, _mm_mul_ps(t, _mm_sub_ps(y, x))); }

// contract §10 headlight cosine x per lane at the sample with cell weights w and first point
// base: trilinear over the cell's 8 corner gradients, one lane at a time (a corner's gradient
// is one 4-float load), then across the lanes; -1 where the gradient is 0.
BC_LANES __m128 headlight_cosine4(const float* gradients, std::ptrdiff_t nx, std::ptrdiff_t nxy, const __m128 w[3],
                                  const std::ptrdiff_t base[4], const __m128 D[3]) {
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1), sign_bit = _mm_set1_ps(-0.0f);
  alignas(16) float wl[3][4];
  for (int a = 0; a < 3; ++a) _mm_store_ps(wl[a], w[a]);
  __m128 grad[4];
  for (int l = 0; l < 4; ++l) {
    const float* q = gradients + 4 * base[l];
    const std::ptrdiff_t oy = 4 * nx, oz = 4 * nxy;
    const __m128 wx = _mm_set1_ps(wl[0][l]), wy = _mm_set1_ps(wl[1][l]), wz = _mm_set1_ps(wl[2][l]);
    const __m128 y0 = lerp4(lerp4(_mm_loadu_ps(q), _mm_loadu_ps(q + 4), wx),
                            lerp4(_mm_loadu_ps(q + oy), _mm_loadu_ps(q + oy + 4), wx), wy);
    const __m128 y1 = lerp4(lerp4(_mm_loadu_ps(q + oz), _mm_loadu_ps(q + oz + 4), wx),
                            lerp4(_mm_loadu_ps(q + oz + oy), _mm_loadu_ps(q + oz + oy + 4), wx), wy);
    grad[l] = lerp4(y0, y1, wz);
  }
  _MM_TRANSPOSE4_PS(grad[0], grad[1], grad[2], grad[3]);
  // x = |n . d| with n = g / |g|, scaled by about the largest component first so the
  // length neither overflows nor underflows (x does not depend on the scale, so the
  // 12-bit reciprocal is enough); then |g . d| / |g| with a refined 1/sqrt.
  const __m128 m4 = _mm_max_ps(_mm_max_ps(_mm_andnot_ps(sign_bit, grad[0]), _mm_andnot_ps(sign_bit, grad[1])),
                               _mm_andnot_ps(sign_bit, grad[2]));
  const __m128 lit = _mm_cmpgt_ps(m4, zero);
  const __m128 inv = _mm_rcp_ps(_mm_max_ps(m4, _mm_set1_ps(1e-30f)));
  const __m128 gx = _mm_mul_ps(grad[0], inv), gy = _mm_mul_ps(grad[1], inv), gz = _mm_mul_ps(grad[2], inv);
  const __m128 len2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(gx, gx), _mm_mul_ps(gy, gy)), _mm_mul_ps(gz, gz));
  const __m128 dot = _mm_add_ps(_mm_add_ps(_mm_mul_ps(gx, D[0]), _mm_mul_ps(gy, D[1])), _mm_mul_ps(gz, D[2]));
  const __m128 x =
      _mm_min_ps(one, _mm_mul_ps(_mm_andnot_ps(sign_bit, dot), simd::rsqrt_ps(_mm_max_ps(len2, _mm_set1_ps(1e-30f)))));
  return _mm_or_ps(_mm_and_ps(lit, x), _mm_andnot_ps(lit, _mm_set1_ps(-1.0f)));
}

// contract §11: the premultiplied table entry of each lane at (s_f, s_b) = (sf4, s4), bilinear
// (table_cell's rule: s >= 0, so truncation is floor; the cell is at most N - 2).
BC_LANES void preintegrated_colour4(const MarchContext& m, __m128 sf4, __m128 s4, __m128 rgba[4]) {
  const __m128 table_scale = _mm_set1_ps(float(m.table_n - 1)), table_last = _mm_set1_ps(float(m.table_n - 2));
  const __m128 table_n4 = _mm_set1_ps(float(m.table_n));
  const std::size_t table_row = 4 * std::size_t(m.table_n);
  const __m128 xi = _mm_mul_ps(sf4, table_scale), xj = _mm_mul_ps(s4, table_scale);
  const __m128i i0 = _mm_cvttps_epi32(_mm_min_ps(xi, table_last)), j0 = _mm_cvttps_epi32(_mm_min_ps(xj, table_last));
  const __m128 fi = _mm_cvtepi32_ps(i0), fj = _mm_cvtepi32_ps(j0);
  alignas(16) float wi[4], wj[4];
  alignas(16) std::int32_t entry[4];
  _mm_store_ps(wi, _mm_sub_ps(xi, fi));
  _mm_store_ps(wj, _mm_sub_ps(xj, fj));
  // i0 N + j0 < 2^24: exact in float.
  _mm_store_si128(reinterpret_cast<__m128i*>(entry), _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(fi, table_n4), fj)));
  for (int l = 0; l < 4; ++l) {
    const float* e00 = m.table + 4 * std::size_t(entry[l]);
    const float* e10 = e00 + table_row;
    const __m128 b = _mm_set1_ps(wj[l]);
    const __m128 front0 = lerp4(_mm_loadu_ps(e00), _mm_loadu_ps(e00 + 4), b);
    const __m128 front1 = lerp4(_mm_loadu_ps(e10), _mm_loadu_ps(e10 + 4), b);
    rgba[l] = lerp4(front0, front1, _mm_set1_ps(wi[l]));
  }
  _MM_TRANSPOSE4_PS(rgba[0], rgba[1], rgba[2], rgba[3]);  // premultiplied
}

// contract §2: the straight colour and slab opacity of each lane at s4, from the float
// segments. With few points (tf_s holds the `points`) the segment is the number of points at
// or below s, counted across the lanes without a branch, where a scan per lane mispredicts.
BC_LANES void transfer4(const CpuFloatTf& tf, __m128 s4, const __m128* tf_s, std::size_t points, bool few_points,
                        __m128 rgba[4]) {
  alignas(16) float sv[4];
  alignas(16) std::int32_t seg[4];
  _mm_store_ps(sv, s4);
  if (few_points) {
    __m128i count = _mm_setzero_si128();
    for (std::size_t i = 0; i < points; ++i) count = _mm_sub_epi32(count, _mm_castps_si128(_mm_cmple_ps(tf_s[i], s4)));
    _mm_store_si128(reinterpret_cast<__m128i*>(seg), count);
  } else {
    for (int l = 0; l < 4; ++l) seg[l] = int(&tf.segment(sv[l]) - tf.segments.data());
  }
  for (int l = 0; l < 4; ++l) {
    const CpuFloatTf::Segment& g = tf.segments[std::size_t(seg[l])];
    const __m128 d = _mm_set1_ps(sv[l] - g.s0);
    rgba[l] = _mm_add_ps(_mm_load_ps(g.value), _mm_mul_ps(d, _mm_load_ps(g.slope)));
  }
  _MM_TRANSPOSE4_PS(rgba[0], rgba[1], rgba[2], rgba[3]);
}

// contract §2 opacity correction of each lane's slab opacity a, the exponent's case chosen
// per brick (Mode).
template <AlphaMode Mode>
BC_LANES __m128 corrected_alpha4(const MarchContext& m, __m128 a, __m128 exponent4) {
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1);
  if constexpr (Mode == AlphaMode::Exact) {
    return _mm_min_ps(_mm_max_ps(a, zero), one);
  } else if constexpr (Mode == AlphaMode::Half) {
    const __m128 inner = _mm_sub_ps(one, _mm_sqrt_ps(_mm_max_ps(_mm_sub_ps(one, a), zero)));
    const __m128 opaque = _mm_cmpge_ps(a, one);
    return _mm_or_ps(_mm_and_ps(opaque, one), _mm_andnot_ps(opaque, _mm_and_ps(_mm_cmpgt_ps(a, zero), inner)));
  } else {
    return m.opacity_table ? (*m.opacity_table)(a) : simd::corrected_alpha_ps(a, exponent4);
  }
}

// contract §10 headlight on each lane's colour (§11: on premultiplied entries, Preint);
// unshaded where the cosine is < 0. integer_shininess: the shininess when whole, else 0.
template <bool Preint>
BC_LANES void shade4(const shading::Headlight<float>& light, unsigned integer_shininess, __m128 cosine,
                     __m128 rgba[4]) {
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1);
  const __m128 lit = _mm_cmpge_ps(cosine, zero);
  const __m128 factor = _mm_add_ps(_mm_set1_ps(light.ambient), _mm_mul_ps(_mm_set1_ps(light.diffuse), cosine));
  const __m128 xp = _mm_max_ps(cosine, zero);
  const __m128 highlight =
      _mm_mul_ps(_mm_set1_ps(light.specular), integer_shininess ? simd::pow_int_ps(xp, integer_shininess)
                                                                : simd::pow_unit_ps(xp, _mm_set1_ps(light.shininess)));
  const __m128 cap = Preint ? rgba[3] : one;
  const __m128 add = Preint ? _mm_mul_ps(rgba[3], highlight) : highlight;
  for (int ch = 0; ch < 3; ++ch) {
    const __m128 shaded = _mm_min_ps(cap, _mm_add_ps(_mm_mul_ps(rgba[ch], factor), add));
    rgba[ch] = _mm_or_ps(_mm_and_ps(lit, shaded), _mm_andnot_ps(lit, rgba[ch]));
  }
}

#undef BC_LANES

// Trilinear sampling, 4 x-adjacent rays marched in lockstep, SIMD across the rays: one ray's
// samples form a long dependency chain, four give the core independent work. Each lane keeps
// its own exact run [first, last]; lane j-th samples are first + j. Shade (contract §10) and
// Preint (§11) are template switches, so the plain path compiles exactly as without them.
template <typename T, AlphaMode Mode, bool Shade, bool Preint>
MarchCount march_rows_trilinear(const MarchContext& m, int row_begin, int row_end, float* out) {
  constexpr bool kFloat = std::is_same_v<T, float>;
  const FrameSetup& f = m.frame;
  const VoxelView<T> view(m.brick.voxels.data(), m.brick.points);
  const float lo = float(f.window.lo), hi = float(f.window.hi);
  const __m128 exponent4 = _mm_set1_ps(float(f.opacity_exponent));
  const bool terminate = f.render.tau < 1;
  const __m128d one_minus_tau = _mm_set1_pd(1 - f.render.tau);
  // The brick's cells relative to its first grid point, as floats: clamping g to them before
  // truncating gives the same cell as clamping the truncated index.
  __m128 cell_lo[3], cell_hi[3];
  for (int a = 0; a < 3; ++a) {
    cell_lo[a] = _mm_set1_ps(float(m.cells.lo[a] - view.lo[a]));
    cell_hi[a] = _mm_set1_ps(float(m.cells.hi[a] - 1 - view.lo[a]));
  }
  // Pre-integration's p_{k-1} may lie in the ghost layers: any cell of the view.
  __m128 view_lo[3], view_hi[3];
  for (int a = 0; a < 3; ++a) {
    view_lo[a] = _mm_setzero_ps();
    view_hi[a] = _mm_set1_ps(float(m.brick.points.extent(a) - 2));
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
  // contract §10 allows any shininess in [1, 1e4]; whole ones (the default 32) take binary powering.
  const unsigned integer_shininess =
      m.light.shininess == std::floor(m.light.shininess) ? static_cast<unsigned>(m.light.shininess) : 0u;
  const TileRect& rect = m.job.rect;
  MarchCount samples;
  // contract §1 normalisation; max(s, 0) also turns a NaN value into 0 for the lookup.
  auto normalise4 = [&](__m128 x) {
    return flat ? _mm_and_ps(_mm_cmpge_ps(x, lo4), one)
                : _mm_min_ps(_mm_max_ps(_mm_div_ps(_mm_sub_ps(x, lo4), range4), zero), one);
  };

  // contract §1 trilinear value of each lane at step fj (positions G0 + fj S relative to the view),
  // its cell clamped to [clamp_lo, clamp_hi]; the weights and the cell's first point come back.
  auto interpolate = [&](__m128 fj, const __m128 G0[3], const __m128 S[3], const __m128 clamp_lo[3],
                         const __m128 clamp_hi[3], __m128 w[3], std::ptrdiff_t base[4]) {
    alignas(16) std::int32_t c[3][4];
    for (int a = 0; a < 3; ++a) {
      const __m128 g = _mm_add_ps(G0[a], _mm_mul_ps(fj, S[a]));
      // The cell is clamped (to the brick): float rounding may put g a hair outside it.
      // Truncation equals floor there (clamp_lo >= 0).
      const __m128i ci = _mm_cvttps_epi32(_mm_min_ps(_mm_max_ps(g, clamp_lo[a]), clamp_hi[a]));
      w[a] = _mm_sub_ps(g, _mm_cvtepi32_ps(ci));
      _mm_store_si128(reinterpret_cast<__m128i*>(c[a]), ci);
    }
    const T* p[4][4];  // the rows (y, z) = (0, 0), (1, 0), (0, 1), (1, 1), then the lane
    for (int l = 0; l < 4; ++l) {
      base[l] = c[0][l] + nx * c[1][l] + nxy * c[2][l];
      p[0][l] = view.data + base[l];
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
        // contract §1: +-Inf become hi and lo; NaN stays and makes the value NaN.
        const __m128 pos = _mm_cmpeq_ps(q, inf), neg = _mm_cmpeq_ps(q, minus_inf);
        q = _mm_or_ps(_mm_andnot_ps(_mm_or_ps(pos, neg), q), _mm_or_ps(_mm_and_ps(pos, hi4), _mm_and_ps(neg, lo4)));
      }
    const __m128 x00 = lerp4(v[0], v[1], w[0]), x10 = lerp4(v[2], v[3], w[0]);
    const __m128 x01 = lerp4(v[4], v[5], w[0]), x11 = lerp4(v[6], v[7], w[0]);
    return lerp4(lerp4(x00, x10, w[1]), lerp4(x01, x11, w[1]), w[2]);
  };

  for (int ty = row_begin; ty < row_end; ++ty) {
    for (int tx0 = 0; tx0 < rect.width; tx0 += 4) {
      Lanes<4> lanes = start_lanes<4, Shade, Preint>(m, view.lo, tx0, ty);
      const int steps = lanes.steps;
      int* end = lanes.end;
      if (steps == 0) {  // no lane takes a sample; some may have skipped all theirs (contract §7.3)
        for (int l = 0; l < 4; ++l) samples.skipped += std::uint64_t(lanes.total[l]);
        continue;
      }
      __m128 G0[3], S[3], D[3];
      for (int a = 0; a < 3; ++a)
        G0[a] = _mm_load_ps(lanes.g0[a]), S[a] = _mm_load_ps(lanes.step[a]), D[a] = _mm_load_ps(lanes.dir[a]);
      const __m128 count4 = _mm_load_ps(lanes.count);
      const __m128d T_in01 = _mm_load_pd(lanes.T_in), T_in23 = _mm_load_pd(lanes.T_in + 2);
      // Accumulated in double as transmittance: a ray composites hundreds of samples, and
      // float sums drift past the 1e-5 the reference comparison allows. Lanes 0-1 and 2-3.
      __m128d trans[2] = {_mm_set1_pd(1), _mm_set1_pd(1)};
      __m128d C[3][2] = {};
      __m128 done = zero;      // lanes stopped early
      __m128 previous = zero;  // Preint: the value before this chunk's first step; NaN: none
      if constexpr (Preint) {
        // The step before each lane's first, in the ghost layers: its cell clamped to the view.
        __m128 w[3];
        std::ptrdiff_t base[4];
        const __m128 v = interpolate(_mm_set1_ps(-1.0f), G0, S, view_lo, view_hi, w, base);
        const __m128 has = _mm_cmpgt_ps(_mm_load_ps(lanes.front), zero);
        previous =
            _mm_or_ps(_mm_and_ps(has, v), _mm_andnot_ps(has, _mm_set1_ps(std::numeric_limits<float>::quiet_NaN())));
      }

      RunCursor<4> cursor(lanes);
      __m128i shift4 = _mm_load_si128(reinterpret_cast<const __m128i*>(cursor.shift));

      // Three passes over chunks of steps: values, then colour and opacity, then compositing.
      // One pass per sample would be a dependency chain longer than the core's reorder window;
      // split, each pass's steps overlap. Steps past a lane's termination are computed, not taken.
      for (int j0 = 0; j0 < steps; j0 += kChunk) {
        const int n = std::min(kChunk, steps - j0);
        __m128 value[kChunk];
        __m128 cosine[kChunk];  // Shade: contract §10 x per lane, < 0 where the gradient is 0
        for (int jj = 0; jj < n; ++jj) {
          __m128 w[3];
          std::ptrdiff_t base[4];
          if (j0 + jj == cursor.next_switch) {
            cursor.settle(lanes, j0 + jj);
            shift4 = _mm_load_si128(reinterpret_cast<const __m128i*>(cursor.shift));
          }
          // Whole steps below 2^24: exact in float, as the position's factor without skipping.
          const __m128 fj = _mm_cvtepi32_ps(_mm_add_epi32(_mm_set1_epi32(j0 + jj), shift4));
          value[jj] = interpolate(fj, G0, S, cell_lo, cell_hi, w, base);
          if constexpr (Shade) cosine[jj] = headlight_cosine4(m.gradients, nx, nxy, w, base, D);
        }

        __m128 colour[kChunk][4];  // r, g, b, alpha across the lanes; alpha 0 where transparent
        for (int jj = 0; jj < n; ++jj) {
          const __m128 x = value[jj];
          const __m128 s4 = normalise4(x);
          __m128* rgba = colour[jj];
          if constexpr (Preint) {
            // contract §11: s_f from the step before (NaN: none, or a NaN corner: s_f = s_b).
            const __m128 fx = jj == 0 ? previous : value[jj - 1];
            const __m128 has_front = _mm_cmpord_ps(fx, fx);
            const __m128 sf4 = _mm_or_ps(_mm_and_ps(has_front, normalise4(fx)), _mm_andnot_ps(has_front, s4));
            preintegrated_colour4(m, sf4, s4, rgba);
          } else {
            transfer4(m.tf, s4, tf_s, tf_points, few_points, rgba);
            rgba[3] = corrected_alpha4<Mode>(m, rgba[3], exponent4);
          }
          if constexpr (Shade) shade4<Preint>(m.light, integer_shininess, cosine[jj], rgba);
          // contract §1: a NaN value (a NaN corner) makes the sample transparent.
          if constexpr (kFloat) {
            const __m128 valid = _mm_cmpord_ps(x, x);
            rgba[3] = _mm_and_ps(rgba[3], valid);
            if constexpr (Preint)
              for (int ch = 0; ch < 3; ++ch) rgba[ch] = _mm_and_ps(rgba[ch], valid);
          }
        }
        if constexpr (Preint) previous = value[n - 1];

        // Compositing stays written out here: as a function taking the accumulators by pointer,
        // inlined, it cost 0.9 % of the ml256 frame (5-run A/B).
        for (int jj = 0; jj < n; ++jj) {
          const int j = j0 + jj;
          const __m128 active = _mm_andnot_ps(done, _mm_cmplt_ps(_mm_set1_ps(float(j)), count4));
          const __m128* rgba = colour[jj];
          const __m128 alpha = _mm_and_ps(rgba[3], active);
          const __m128d alpha2[2] = {_mm_cvtps_pd(alpha), _mm_cvtps_pd(_mm_movehl_ps(alpha, alpha))};
          __m128d weight[2], colour_weight[2];
          for (int h = 0; h < 2; ++h) {
            weight[h] = _mm_mul_pd(trans[h], alpha2[h]);
            // Premultiplied entries (§11) are weighted by the transmittance alone.
            colour_weight[h] = Preint ? trans[h] : weight[h];
            trans[h] = _mm_sub_pd(trans[h], weight[h]);
          }
          for (int ch = 0; ch < 3; ++ch) {
            const __m128 cv = Preint ? _mm_and_ps(rgba[ch], active) : rgba[ch];
            C[ch][0] = _mm_add_pd(C[ch][0], _mm_mul_pd(colour_weight[0], _mm_cvtps_pd(cv)));
            C[ch][1] = _mm_add_pd(C[ch][1], _mm_mul_pd(colour_weight[1], _mm_cvtps_pd(_mm_movehl_ps(cv, cv))));
          }
          // contract §4: terminate on the accumulated alpha, counting what lies in front.
          if (terminate) {
            const int stop01 = _mm_movemask_pd(_mm_cmple_pd(_mm_mul_pd(T_in01, trans[0]), one_minus_tau));
            const int stop23 = _mm_movemask_pd(_mm_cmple_pd(_mm_mul_pd(T_in23, trans[1]), one_minus_tau));
            const int stop = (stop01 | stop23 << 2) & _mm_movemask_ps(active);
            if (stop) {
              for (int l = 0; l < 4; ++l)
                if (stop >> l & 1) end[l] = j + 1;
              done = _mm_or_ps(done, _mm_castsi128_ps(_mm_setr_epi32(-(stop & 1), -(stop >> 1 & 1), -(stop >> 2 & 1),
                                                                     -(stop >> 3 & 1))));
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
      finish_lanes(lanes, out_c, out_t, _mm_movemask_ps(done), tx0, ty, rect.width, out, samples);
    }
  }
  return samples;
}

// contract §10 gradients of the grid points the brick's samples interpolate (its cells' corners),
// 4 floats a point over the brick's whole buffer (the rest unused), from the ghost layer.
template <typename T>
void brick_gradients(const FrameSetup& f, const BrickData& brick, const GridBox& cells, std::vector<float>& out,
                     tbb::task_arena& arena) {
  const VoxelView<T> view(brick.voxels.data(), brick.points);
  // Only the cells' corners are written and read: a kept buffer is not cleared.
  if (out.size() < std::size_t(brick.points.count()) * 4) out.resize(std::size_t(brick.points.count()) * 4);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(cells.lo[2], cells.hi[2] + 1),
                      [&](const auto& zs) { grid_point_gradients(f, view, cells, zs.begin(), zs.end(), out.data()); });
  });
}

}  // namespace

namespace {
// BRICKCAST_CPU_SIMD=sse2 forces the SSE2 path (an A/B, or a machine to compare with); avx2
// or unset: AVX2 where the CPU runs it.
bool use_avx2(CpuSimd simd) {
  const char* env = std::getenv("BRICKCAST_CPU_SIMD");
  const std::string_view value = env ? env : "";
  if (!value.empty() && value != "sse2" && value != "avx2")
    throw Error("BRICKCAST_CPU_SIMD: unknown value '" + std::string(value) + "' (sse2 or avx2)");
  return simd == CpuSimd::Auto && value != "sse2" && avx2_supported();
}
}  // namespace

CpuBrickRenderer::CpuBrickRenderer(int threads, CpuSimd simd)
    : threads_(threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()))),
      avx2_(use_avx2(simd)),
      arena_(std::make_unique<tbb::task_arena>(threads_)) {}

CpuBrickRenderer::~CpuBrickRenderer() = default;

std::string CpuBrickRenderer::device() const {
  return "cpu (" + std::to_string(threads_) + " threads, " + (avx2_ ? "avx2" : "sse2") + ")";
}

void CpuBrickRenderer::begin_frame(const FrameSetup& frame, const BrickGrid& grid) {
  frame_.emplace(frame);
  grid_.emplace(grid);
  tf_ = std::make_shared<CpuFloatTf>(frame.transfer_function);
  // contract §11 table: built once per frame unless the previous frame's has the same inputs
  // (transfer function, dt / d_ref, N), as for a series of frames of one scene.
  const PreintegrationInputs inputs{frame.transfer_function.points(), frame.opacity_exponent,
                                    frame.render.preintegration_table};
  const bool same_table = frame.render.preintegrated && !table_.empty() && table_inputs_ == inputs;
  if (!same_table) table_.clear();
  // The trilinear packets' opacity for exponents other than 1 and 1/2 (as render() picks them).
  const float exponent = float(frame.opacity_exponent);
  opacity_table_.reset();
  if (exponent != 1.0f && exponent != 0.5f)
    if (auto t = OpacityTable::build(double(exponent)))
      opacity_table_ = std::make_shared<const OpacityTable>(std::move(*t));
  if (frame.render.preintegrated && !same_table) {
    table_ = PreintegrationTable(frame.transfer_function, frame.opacity_exponent, frame.render.preintegration_table)
                 .float_entries();
    table_inputs_ = inputs;
  }
  restrict_rows(0, frame.image.height);
}

void CpuBrickRenderer::restrict_rows(int y0, int rows) {
  rays_y0_ = y0;
  rays_rows_ = rows;
  rays_pending_ = true;
}

void CpuBrickRenderer::prepare_rays() {
  // Every brick a pixel's ray meets would build the same ray again (4-7 bricks a pixel here):
  // each is built once per frame, exactly as render() would, while the image is not huge.
  rays_pending_ = false;
  const std::int64_t n = std::int64_t(frame_->image.width) * rays_rows_;
  if (n > kMaxCachedRays) {
    rays_.clear();
    ray_built_.clear();
    return;
  }
  rays_.resize(std::size_t(n));  // kept across frames of one size: no per-frame clearing of the rays
  ray_built_.assign(std::size_t(n), 0);
}

void CpuBrickRenderer::ensure_rays(const TileRect& rect) {
  const int w = frame_->image.width;
  arena_->execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(rect.y, rect.y + rect.height, 8),
                      [&](const tbb::blocked_range<int>& rows) {
                        for (int y = rows.begin(); y < rows.end(); ++y) {
                          const std::size_t row = std::size_t(y - rays_y0_) * w;
                          for (int x = rect.x; x < rect.x + rect.width; ++x) {
                            if (ray_built_[row + x]) continue;
                            rays_[row + x] = frame_->grid_ray(x, y);
                            ray_built_[row + x] = 1;
                          }
                        }
                      });
  });
}

BrickResult CpuBrickRenderer::render(const BrickData& brick, const BrickJob& job) {
  if (!frame_) throw Error("CpuBrickRenderer: render() before begin_frame()");
  require_points(brick, *grid_, job.brick, frame_->ghost);
  const TileRect& rect = job.rect;
  if (rays_pending_) prepare_rays();
  // A rect outside the cached rows generates its rays (never read past the cache).
  static const std::vector<GridRay> no_rays;
  const bool cached = !rays_.empty() && rect.y >= rays_y0_ && rect.y + rect.height <= rays_y0_ + rays_rows_ &&
                      rect.x >= 0 && rect.x + rect.width <= frame_->image.width;
  if (cached) ensure_rays(rect);
  std::vector<float> rgba(static_cast<std::size_t>(rect.pixel_count()) * 4, 0.0f);
  // contract §13: the cells and grid of the brick's level (level 0: the brick's own).
  const int level = brick.level;
  if (level > frame_->render.lod_max_level)
    throw Error("CpuBrickRenderer: brick of level " + std::to_string(level) + " beyond render.lod_max_level " +
                std::to_string(frame_->render.lod_max_level));
  const GridBox cells = grid_->level_cells(job.brick, level);
  MarchContext m{*frame_, cached ? rays_ : no_rays,     *tf_,  brick,
                 job,     owned_box(*grid_, job.brick), cells, domain_box(frame_->volume)};
  m.rays_y0 = rays_y0_;
  m.lod_scale = std::ldexp(1.0, -level);
  m.lod_dims = level_dims(frame_->volume.dims, level);
  const bool shade = frame_->shading.enabled, preint = !table_.empty();
  if (shade) {
    // contract §13: gradients on the level's grid, with its spacing 2^l times the volume's.
    std::optional<FrameSetup> on_level;
    if (level > 0) on_level.emplace(level_frame(*frame_, level));
    const FrameSetup& gf = on_level ? *on_level : *frame_;
    dispatch_voxel_type(brick.type,
                        [&](auto tag) { brick_gradients<decltype(tag)>(gf, brick, cells, gradients_, *arena_); });
    m.gradients = gradients_.data();
    const ShadingSettings& l = frame_->shading;
    m.light = {float(l.ambient), float(l.diffuse), float(l.specular), float(l.shininess)};
  }
  if (preint) m.table = table_.data(), m.table_n = frame_->render.preintegration_table;
  m.opacity_table = opacity_table_.get();
  const bool nearest = frame_->render.interpolation == Interpolation::Nearest;
  const float exponent = float(frame_->opacity_exponent);
  const AlphaMode mode = exponent == 1.0f ? AlphaMode::Exact : exponent == 0.5f ? AlphaMode::Half : AlphaMode::General;
  // contract §7.3: nearest and pre-integrated frames skip no macrocell (the trilinear packets
  // alone skip; §11's segments reach into the macrocell before), nor bricks of a coarser level
  // (§13: their cells are not level 0's, which kept_runs classifies).
  std::shared_ptr<const MacrocellRanges> macrocells;
  std::vector<std::uint8_t> empty;
  if (frame_->render.skip_macrocells && !nearest && !preint && level == 0) {
    macrocells = macrocell_ranges(brick, cells);
    empty = empty_macrocells(*macrocells, *frame_);
    if (std::find(empty.begin(), empty.end(), 1) != empty.end())
      m.macrocells = macrocells.get(), m.empty_macrocells = empty.data();
  }
  const bool avx2 = avx2_ && !nearest && avx2_march_takes(m);
  std::atomic<std::uint64_t> samples{0}, skipped{0};
  arena_->execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, rect.height, 2), [&](const tbb::blocked_range<int>& rows) {
      if (avx2) {
        const MarchCount n = march_rows_trilinear_avx2(m, brick.type, mode, rows.begin(), rows.end(), rgba.data());
        samples += n.taken;
        skipped += n.skipped;
        return;
      }
      const MarchCount n = dispatch_voxel_type(brick.type, [&](auto tag) {
        using T = decltype(tag);
        auto trilinear = [&]<AlphaMode M, bool S>() {
          // Pre-integration's table already holds the corrected opacity: one alpha mode.
          if (preint)
            return march_rows_trilinear<T, AlphaMode::Exact, S, true>(m, rows.begin(), rows.end(), rgba.data());
          return march_rows_trilinear<T, M, S, false>(m, rows.begin(), rows.end(), rgba.data());
        };
        auto march = [&]<AlphaMode M>() {
          if (nearest) return march_rows_nearest<T, M>(m, rows.begin(), rows.end(), rgba.data());
          return shade ? trilinear.template operator()<M, true>() : trilinear.template operator()<M, false>();
        };
        switch (mode) {
          case AlphaMode::Exact:
            return march.template operator()<AlphaMode::Exact>();
          case AlphaMode::Half:
            return march.template operator()<AlphaMode::Half>();
          case AlphaMode::General:
            break;
        }
        return march.template operator()<AlphaMode::General>();
      });
      samples += n.taken;
      skipped += n.skipped;
    });
  });
  return BrickResult{Tile::encode(rect, frame_->render.tile_format, rgba), samples.load(), skipped.load()};
}

}  // namespace bc
