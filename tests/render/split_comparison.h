#pragma once
// The one comparison the split tests make (contract §4): the bricked CPU caster, composited in
// obstacle-flag order, against the double-precision reference on the same frame; the sample
// counts must be equal, the images equal but for rounding. On a CPU with AVX2 both of the
// caster's SIMD paths are compared (the same sample counts, images within the same bound).
#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/reference/reference_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/render/image.h"
#include "host/volume/volume_source.h"

namespace bc::test {

struct SplitComparison {
  double max_error = 0;  // max abs difference over every channel
  Image bricked, reference;
  FrameStats stats;  // of the bricked frame
};

// The CPU caster's SIMD paths this machine runs: the default (AVX2 where the CPU has it) and,
// when that is AVX2, the SSE2 path it replaces.
inline std::vector<CpuSimd> cpu_simd_paths() {
  if (CpuBrickRenderer(1).avx2()) return {CpuSimd::Auto, CpuSimd::Sse2};
  return {CpuSimd::Auto};
}

inline std::string simd_name(CpuSimd simd) { return CpuBrickRenderer(1, simd).avx2() ? "avx2" : "sse2"; }

// `window` stands in for the volume's default one (contract §1) when the test needs another.
// max_error is the larger of the SIMD paths'; the images and stats are the default path's.
inline SplitComparison bricked_vs_reference(const Scene& scene, const VolumeSource& volume,
                                            std::optional<ValueRange> window = std::nullopt) {
  const FrameSetup frame(scene, volume.info(), window ? *window : volume.default_window());
  ReferenceResult ref = render_reference(frame, volume);
  std::optional<FrameOutput> first;
  double e = 0;
  for (const CpuSimd simd : cpu_simd_paths()) {
    SCOPED_TRACE("cpu simd path " + simd_name(simd));
    CpuBrickRenderer renderer(2, simd);
    CpuCompositor compositor;
    FrameOutput out = render_local_frame(frame, volume, renderer, compositor);
    // contract §7.3: the samples skipped in empty macrocells are the reference's transparent ones.
    EXPECT_EQ(out.stats.samples + out.stats.samples_skipped, ref.samples)
        << "the split must take (or skip as transparent) exactly the reference's samples";
    e = std::max(e, max_abs_difference(out.image, ref.image));
    if (!first) {
      first = std::move(out);
      continue;
    }
    EXPECT_LE(max_abs_difference(out.image, first->image), 1e-5) << "the SIMD paths' images differ";
    EXPECT_EQ(out.stats.samples, first->stats.samples);
    EXPECT_EQ(out.stats.samples_skipped, first->stats.samples_skipped);
  }
  return {e, std::move(first->image), std::move(ref.image), first->stats};
}

}  // namespace bc::test
