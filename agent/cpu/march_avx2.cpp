// The CPU caster's 8-wide trilinear march (agent/cpu/march_avx2.h). Only the functions below the
// target pragma use AVX2: everything included above it (the shared inline code of
// agent/cpu/cpu_march.h, the standard library) compiles for the baseline, so the linker never
// picks an AVX2 copy of a shared inline function for the SSE2 path, as a whole TU built with
// -mavx2 could. The march is march_rows_trilinear<T, Mode, false, false> of
// cpu_brick_renderer.cpp with 8 lanes: the same operations in the same order but for fused
// multiply-adds in the lerps and float positions, so the images equal the SSE2 path's within
// rounding and the samples are the same (tests/render/simd_paths_test.cpp).
#include "agent/cpu/march_avx2.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include <immintrin.h>

#include "agent/cpu/cpu_march.h"
#include "agent/cpu/opacity_table.h"
#include "agent/cpu/simd_math.h"
#include "host/render/voxel_access.h"

namespace bc::cpu_march {

bool avx2_supported() {
  // GCC's cpu model sets avx2 only when the OS saves the ymm state (XGETBV), as it must.
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

bool avx2_march_takes(const MarchContext& m) {
  // The corners' byte offsets are 32-bit.
  return !m.gradients && !m.table && m.brick.voxels.size() < std::size_t(std::numeric_limits<std::int32_t>::max());
}

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,fma"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#endif

namespace {

#define BC_LANES [[gnu::always_inline]] inline

// Fused multiply-adds in the lerps and the float positions (never in the exact double run ends,
// contract §4): 0.92x the ml256 frame time; values within a float rounding of the SSE2 path's.
BC_LANES __m256 lerp8(__m256 x, __m256 y, __m256 t) { return _mm256_fmadd_ps(t, _mm256_sub_ps(y, x), x); }

// The 32-bit word at bytes + at[l] + offset of each lane, from 8 ordinary loads: on the AMD EPYC
// this was measured on, 8 loads and a vector load run 1.7 times as fast as vpgatherdd
// (tools/bench/gather_ceiling.cpp: 848 against 499 M lane-steps/s on one core).
BC_LANES __m256i words8(const std::byte* bytes, const std::int32_t at[8], std::ptrdiff_t offset) {
  alignas(32) std::int32_t w[8];
  for (int l = 0; l < 8; ++l) std::memcpy(&w[l], bytes + at[l] + offset, 4);
  return _mm256_load_si256(reinterpret_cast<const __m256i*>(w));
}

// The 8 corners of each lane, rows (y, z) = (0, 0), (1, 0), (0, 1), (1, 1) of the cell whose first
// point is element base: each row's x-pair from one 32-bit word (two for float).
template <typename T>
BC_LANES void corners8(const T* data, __m256i base, std::int32_t nx, std::int32_t nxy, __m256 v[8]) {
  const std::byte* bytes = reinterpret_cast<const std::byte*>(data);
  alignas(32) std::int32_t at[8];  // byte offsets of the lanes' first corners
  _mm256_store_si256(reinterpret_cast<__m256i*>(at), _mm256_mullo_epi32(base, _mm256_set1_epi32(sizeof(T))));
  const std::ptrdiff_t row[4] = {0, std::ptrdiff_t(nx) * std::ptrdiff_t(sizeof(T)),
                                 std::ptrdiff_t(nxy) * std::ptrdiff_t(sizeof(T)),
                                 std::ptrdiff_t(nx + nxy) * std::ptrdiff_t(sizeof(T))};
  if constexpr (std::is_same_v<T, std::uint8_t>) {
    // Row (0, 0): the 4 bytes from the corner on (x, x+1 the low two). The other rows: the 4
    // bytes ending at their x+1 (the high two), so no load reads past the buffer: base + 3 is in
    // it (nx >= 2), and each row's x+1 is a corner.
    const __m256i mask = _mm256_set1_epi32(0xff);
    const __m256i d0 = words8(bytes, at, 0);
    v[0] = _mm256_cvtepi32_ps(_mm256_and_si256(d0, mask));
    v[1] = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(d0, 8), mask));
    for (int r = 1; r < 4; ++r) {
      const __m256i d = words8(bytes, at, row[r] - 2);
      v[2 * r] = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(d, 16), mask));
      v[2 * r + 1] = _mm256_cvtepi32_ps(_mm256_srli_epi32(d, 24));
    }
  } else if constexpr (std::is_same_v<T, float>) {
    for (int r = 0; r < 4; ++r) {
      v[2 * r] = _mm256_castsi256_ps(words8(bytes, at, row[r]));
      v[2 * r + 1] = _mm256_castsi256_ps(words8(bytes, at, row[r] + 4));
    }
  } else {
    // 16-bit: the x-pair is one 32-bit word, x in the low half.
    for (int r = 0; r < 4; ++r) {
      const __m256i d = words8(bytes, at, row[r]);
      if constexpr (std::is_signed_v<T>) {
        v[2 * r] = _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(d, 16), 16));
        v[2 * r + 1] = _mm256_cvtepi32_ps(_mm256_srai_epi32(d, 16));
      } else {
        v[2 * r] = _mm256_cvtepi32_ps(_mm256_and_si256(d, _mm256_set1_epi32(0xffff)));
        v[2 * r + 1] = _mm256_cvtepi32_ps(_mm256_srli_epi32(d, 16));
      }
    }
  }
}

// contract §2 opacity correction of each lane's slab opacity a (corrected_alpha4 of the SSE2 path).
template <AlphaMode Mode>
BC_LANES __m256 corrected_alpha8(const MarchContext& m, __m256 a, __m128 exponent4) {
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1);
  if constexpr (Mode == AlphaMode::Exact) {
    return _mm256_min_ps(_mm256_max_ps(a, zero), one);
  } else if constexpr (Mode == AlphaMode::Half) {
    const __m256 inner = _mm256_sub_ps(one, _mm256_sqrt_ps(_mm256_max_ps(_mm256_sub_ps(one, a), zero)));
    const __m256 opaque = _mm256_cmp_ps(a, one, _CMP_GE_OS);
    return _mm256_or_ps(_mm256_and_ps(opaque, one),
                        _mm256_andnot_ps(opaque, _mm256_and_ps(_mm256_cmp_ps(a, zero, _CMP_GT_OS), inner)));
  } else {
    // Rare (steps other than 1 and 1/2 voxels): the SSE2 path's functions on each half.
    auto half = [&](__m128 x) {
      return m.opacity_table ? (*m.opacity_table)(x) : simd::corrected_alpha_ps(x, exponent4);
    };
    return _mm256_set_m128(half(_mm256_extractf128_ps(a, 1)), half(_mm256_castps256_ps128(a)));
  }
}

template <typename T, AlphaMode Mode>
MarchCount march8(const MarchContext& m, int row_begin, int row_end, float* out) {
  constexpr int W = 8;
  constexpr bool kFloat = std::is_same_v<T, float>;
  const FrameSetup& f = m.frame;
  const VoxelView<T> view(m.brick.voxels.data(), m.brick.points);
  const float lo = float(f.window.lo), hi = float(f.window.hi);
  const __m128 exponent4 = _mm_set1_ps(float(f.opacity_exponent));
  const bool terminate = f.render.tau < 1;
  const __m256d one_minus_tau = _mm256_set1_pd(1 - f.render.tau);
  __m256 cell_lo[3], cell_hi[3];
  for (int a = 0; a < 3; ++a) {
    cell_lo[a] = _mm256_set1_ps(float(m.cells.lo[a] - view.lo[a]));
    cell_hi[a] = _mm256_set1_ps(float(m.cells.hi[a] - 1 - view.lo[a]));
  }
  const std::int32_t nx = std::int32_t(view.nx), nxy = std::int32_t(view.nxy);
  const __m256i nx8 = _mm256_set1_epi32(nx), nxy8 = _mm256_set1_epi32(nxy);
  const __m256 lo8 = _mm256_set1_ps(lo), hi8 = _mm256_set1_ps(hi), range8 = _mm256_set1_ps(hi - lo);
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1);
  const __m256 inf = _mm256_set1_ps(std::numeric_limits<float>::infinity()), minus_inf = _mm256_sub_ps(zero, inf);
  const bool flat = hi == lo;
  constexpr int kChunk = 16;
  // contract §2 segments: with few points the segment is the count of points at or below s
  // (as transfer4); up to 8 segments the tables sit in registers (a permute a field), beyond
  // that each field is a gather from the segment array.
  const std::size_t tf_points = m.tf.s.size();
  constexpr std::size_t kFewPoints = 16;
  const bool few_points = tf_points <= kFewPoints;
  __m256 tf_s[kFewPoints];
  for (std::size_t i = 0; i < tf_points && few_points; ++i) tf_s[i] = _mm256_set1_ps(m.tf.s[i]);
  const std::size_t segment_count = m.tf.segments.size();
  const bool segments_in_registers = segment_count <= 8;
  static_assert(sizeof(TfSegment) % sizeof(float) == 0);
  constexpr int kSegmentFloats = int(sizeof(TfSegment) / sizeof(float));
  const float* segment_floats = reinterpret_cast<const float*>(m.tf.segments.data());
  __m256 seg_value[4], seg_slope[4], seg_s0 = zero;
  if (segments_in_registers) {
    alignas(32) float field[9][8] = {};
    for (std::size_t i = 0; i < segment_count; ++i) {
      const TfSegment& g = m.tf.segments[i];
      for (int ch = 0; ch < 4; ++ch) field[ch][i] = g.value[ch], field[4 + ch][i] = g.slope[ch];
      field[8][i] = g.s0;
    }
    for (int ch = 0; ch < 4; ++ch)
      seg_value[ch] = _mm256_load_ps(field[ch]), seg_slope[ch] = _mm256_load_ps(field[4 + ch]);
    seg_s0 = _mm256_load_ps(field[8]);
  }
  const TileRect& rect = m.job.rect;
  MarchCount samples;
  auto normalise8 = [&](__m256 x) {
    return flat ? _mm256_and_ps(_mm256_cmp_ps(x, lo8, _CMP_GE_OS), one)
                : _mm256_min_ps(_mm256_max_ps(_mm256_div_ps(_mm256_sub_ps(x, lo8), range8), zero), one);
  };
  // contract §2: straight colour and slab opacity per lane (transfer4 of the SSE2 path).
  auto transfer8 = [&](__m256 s8, __m256 rgba[4]) {
    __m256i seg;
    if (few_points) {
      seg = _mm256_setzero_si256();
      for (std::size_t i = 0; i < tf_points; ++i)
        seg = _mm256_sub_epi32(seg, _mm256_castps_si256(_mm256_cmp_ps(tf_s[i], s8, _CMP_LE_OS)));
    } else {
      alignas(32) float sv[8];
      alignas(32) std::int32_t si[8];
      _mm256_store_ps(sv, s8);
      for (int l = 0; l < 8; ++l) si[l] = int(&m.tf.segment(sv[l]) - m.tf.segments.data());
      seg = _mm256_load_si256(reinterpret_cast<const __m256i*>(si));
    }
    if (segments_in_registers) {
      const __m256 d = _mm256_sub_ps(s8, _mm256_permutevar8x32_ps(seg_s0, seg));
      for (int ch = 0; ch < 4; ++ch)
        rgba[ch] = _mm256_add_ps(_mm256_permutevar8x32_ps(seg_value[ch], seg),
                                 _mm256_mul_ps(d, _mm256_permutevar8x32_ps(seg_slope[ch], seg)));
    } else {
      const __m256i at = _mm256_mullo_epi32(seg, _mm256_set1_epi32(kSegmentFloats));
      const __m256 d = _mm256_sub_ps(s8, _mm256_i32gather_ps(segment_floats + offsetof(TfSegment, s0) / 4, at, 4));
      for (int ch = 0; ch < 4; ++ch)
        rgba[ch] = _mm256_add_ps(
            _mm256_i32gather_ps(segment_floats + offsetof(TfSegment, value) / 4 + ch, at, 4),
            _mm256_mul_ps(d, _mm256_i32gather_ps(segment_floats + offsetof(TfSegment, slope) / 4 + ch, at, 4)));
    }
  };
  // contract §1 trilinear value of each lane at step fj (interpolate of the SSE2 path).
  auto interpolate = [&](__m256 fj, const __m256 G0[3], const __m256 S[3]) {
    __m256 w[3];
    __m256i c[3];
    for (int a = 0; a < 3; ++a) {
      const __m256 g = _mm256_fmadd_ps(fj, S[a], G0[a]);
      c[a] = _mm256_cvttps_epi32(_mm256_min_ps(_mm256_max_ps(g, cell_lo[a]), cell_hi[a]));
      w[a] = _mm256_sub_ps(g, _mm256_cvtepi32_ps(c[a]));
    }
    const __m256i base =
        _mm256_add_epi32(c[0], _mm256_add_epi32(_mm256_mullo_epi32(nx8, c[1]), _mm256_mullo_epi32(nxy8, c[2])));
    __m256 v[8];
    corners8<T>(view.data, base, nx, nxy, v);
    if constexpr (kFloat)
      for (__m256& q : v) {
        // contract §1: +-Inf become hi and lo; NaN stays and makes the value NaN.
        const __m256 pos = _mm256_cmp_ps(q, inf, _CMP_EQ_OQ), neg = _mm256_cmp_ps(q, minus_inf, _CMP_EQ_OQ);
        q = _mm256_or_ps(_mm256_andnot_ps(_mm256_or_ps(pos, neg), q),
                         _mm256_or_ps(_mm256_and_ps(pos, hi8), _mm256_and_ps(neg, lo8)));
      }
    const __m256 x00 = lerp8(v[0], v[1], w[0]), x10 = lerp8(v[2], v[3], w[0]);
    const __m256 x01 = lerp8(v[4], v[5], w[0]), x11 = lerp8(v[6], v[7], w[0]);
    return lerp8(lerp8(x00, x10, w[1]), lerp8(x01, x11, w[1]), w[2]);
  };
  const __m256i lane_bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);

  for (int ty = row_begin; ty < row_end; ++ty) {
    for (int tx0 = 0; tx0 < rect.width; tx0 += W) {
      Lanes<W> lanes = start_lanes<W, false, false>(m, view.lo, tx0, ty);
      const int steps = lanes.steps;
      int* end = lanes.end;
      if (steps == 0) {  // no lane takes a sample; some may have skipped all theirs (contract §7.3)
        for (int l = 0; l < W; ++l) samples.skipped += std::uint64_t(lanes.total[l]);
        continue;
      }
      __m256 G0[3], S[3];
      for (int a = 0; a < 3; ++a) G0[a] = _mm256_load_ps(lanes.g0[a]), S[a] = _mm256_load_ps(lanes.step[a]);
      const __m256 count8 = _mm256_load_ps(lanes.count);
      const __m256d T_in[2] = {_mm256_load_pd(lanes.T_in), _mm256_load_pd(lanes.T_in + 4)};
      // In double as transmittance, lanes 0-3 and 4-7 (the SSE2 path's reason).
      __m256d trans[2] = {_mm256_set1_pd(1), _mm256_set1_pd(1)};
      __m256d C[3][2] = {};
      __m256 done = zero;

      // contract §7.3: the lanes' runs outside empty macrocells.
      RunCursor<W> cursor(lanes);
      __m256i shift8 = _mm256_load_si256(reinterpret_cast<const __m256i*>(cursor.shift));

      for (int j0 = 0; j0 < steps; j0 += kChunk) {
        const int n = std::min(kChunk, steps - j0);
        __m256 value[kChunk];
        for (int jj = 0; jj < n; ++jj) {
          if (j0 + jj == cursor.next_switch) {
            cursor.settle(lanes, j0 + jj);
            shift8 = _mm256_load_si256(reinterpret_cast<const __m256i*>(cursor.shift));
          }
          const __m256 fj = _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_set1_epi32(j0 + jj), shift8));
          value[jj] = interpolate(fj, G0, S);
        }

        __m256 colour[kChunk][4];
        for (int jj = 0; jj < n; ++jj) {
          const __m256 x = value[jj];
          __m256* rgba = colour[jj];
          transfer8(normalise8(x), rgba);
          rgba[3] = corrected_alpha8<Mode>(m, rgba[3], exponent4);
          if constexpr (kFloat) rgba[3] = _mm256_and_ps(rgba[3], _mm256_cmp_ps(x, x, _CMP_ORD_Q));
        }

        for (int jj = 0; jj < n; ++jj) {
          const int j = j0 + jj;
          const __m256 active = _mm256_andnot_ps(done, _mm256_cmp_ps(_mm256_set1_ps(float(j)), count8, _CMP_LT_OS));
          const __m256* rgba = colour[jj];
          const __m256 alpha = _mm256_and_ps(rgba[3], active);
          const __m256d alpha2[2] = {_mm256_cvtps_pd(_mm256_castps256_ps128(alpha)),
                                     _mm256_cvtps_pd(_mm256_extractf128_ps(alpha, 1))};
          __m256d weight[2];
          for (int h = 0; h < 2; ++h) {
            weight[h] = _mm256_mul_pd(trans[h], alpha2[h]);
            trans[h] = _mm256_sub_pd(trans[h], weight[h]);
          }
          for (int ch = 0; ch < 3; ++ch) {
            C[ch][0] =
                _mm256_add_pd(C[ch][0], _mm256_mul_pd(weight[0], _mm256_cvtps_pd(_mm256_castps256_ps128(rgba[ch]))));
            C[ch][1] =
                _mm256_add_pd(C[ch][1], _mm256_mul_pd(weight[1], _mm256_cvtps_pd(_mm256_extractf128_ps(rgba[ch], 1))));
          }
          // contract §4: terminate on the accumulated alpha, counting what lies in front.
          if (terminate) {
            const int stop_lo =
                _mm256_movemask_pd(_mm256_cmp_pd(_mm256_mul_pd(T_in[0], trans[0]), one_minus_tau, _CMP_LE_OS));
            const int stop_hi =
                _mm256_movemask_pd(_mm256_cmp_pd(_mm256_mul_pd(T_in[1], trans[1]), one_minus_tau, _CMP_LE_OS));
            const int stop = (stop_lo | stop_hi << 4) & _mm256_movemask_ps(active);
            if (stop) {
              for (int l = 0; l < W; ++l)
                if (stop >> l & 1) end[l] = j + 1;
              const __m256i bits = _mm256_and_si256(_mm256_set1_epi32(stop), lane_bits);
              done = _mm256_or_ps(done, _mm256_castsi256_ps(_mm256_cmpeq_epi32(bits, lane_bits)));
            }
          }
        }
        if (_mm256_movemask_ps(
                _mm256_andnot_ps(done, _mm256_cmp_ps(_mm256_set1_ps(float(j0 + n)), count8, _CMP_LT_OS))) == 0)
          break;
      }
      alignas(32) double out_c[3][W], out_t[W];
      for (int h = 0; h < 2; ++h) {
        for (int ch = 0; ch < 3; ++ch) _mm256_store_pd(&out_c[ch][4 * h], C[ch][h]);
        _mm256_store_pd(&out_t[4 * h], trans[h]);
      }
      finish_lanes(lanes, out_c, out_t, _mm256_movemask_ps(done), tx0, ty, rect.width, out, samples);
    }
  }
  return samples;
}

#undef BC_LANES

template <typename T>
MarchCount march8_mode(const MarchContext& m, AlphaMode mode, int row_begin, int row_end, float* out) {
  switch (mode) {
    case AlphaMode::Exact:
      return march8<T, AlphaMode::Exact>(m, row_begin, row_end, out);
    case AlphaMode::Half:
      return march8<T, AlphaMode::Half>(m, row_begin, row_end, out);
    case AlphaMode::General:
      break;
  }
  return march8<T, AlphaMode::General>(m, row_begin, row_end, out);
}

}  // namespace

MarchCount march_rows_trilinear_avx2(const MarchContext& m, VoxelType type, AlphaMode mode, int row_begin, int row_end,
                                     float* out) {
  switch (type) {
    case VoxelType::UInt8:
      return march8_mode<std::uint8_t>(m, mode, row_begin, row_end, out);
    case VoxelType::UInt16:
      return march8_mode<std::uint16_t>(m, mode, row_begin, row_end, out);
    case VoxelType::Int16:
      return march8_mode<std::int16_t>(m, mode, row_begin, row_end, out);
    case VoxelType::Float32:
      break;
  }
  return march8_mode<float>(m, mode, row_begin, row_end, out);
}

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

}  // namespace bc::cpu_march
