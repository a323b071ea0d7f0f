#pragma once
// The CPU caster's 8-wide AVX2 trilinear march (agent/cpu/march_avx2.cpp), beside the 4-wide
// SSE2 one of cpu_brick_renderer.cpp. The same arithmetic in the same order but for fused
// multiply-adds in the lerps and float positions (never in contract §4's exact run ends): the
// SSE2 path's samples, its image within rounding.
#include <cstdint>

#include "agent/cpu/cpu_march.h"
#include "host/volume/voxel_type.h"

namespace bc::cpu_march {

// Whether this CPU (and its OS, which must save the ymm registers) runs AVX2 and FMA.
bool avx2_supported();

// Whether the AVX2 march takes this brick: unshaded, not pre-integrated trilinear (contract §10
// and §11 stay on the SSE2 path), and a voxel buffer whose byte offsets fit 32 bits.
bool avx2_march_takes(const MarchContext& m);

// Rows [row_begin, row_end) of the brick's tile into out, as march_rows_trilinear<T, mode,
// false, false> does; only where avx2_supported() and avx2_march_takes(m).
MarchCount march_rows_trilinear_avx2(const MarchContext& m, VoxelType type, AlphaMode mode, int row_begin, int row_end,
                                     float* out);

}  // namespace bc::cpu_march
