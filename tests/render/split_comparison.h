#pragma once
// The one comparison the split tests make (contract §4): the bricked CPU caster, composited in
// obstacle-flag order, against the double-precision reference on the same frame; the sample
// counts must be equal, the images equal but for rounding.
#include <optional>
#include <utility>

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

// `window` stands in for the volume's default one (contract §1) when the test needs another.
inline SplitComparison bricked_vs_reference(const Scene& scene, const VolumeSource& volume,
                                            std::optional<ValueRange> window = std::nullopt) {
  const FrameSetup frame(scene, volume.info(), window ? *window : volume.default_window());
  ReferenceResult ref = render_reference(frame, volume);
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  FrameOutput out = render_local_frame(frame, volume, renderer, compositor);
  // contract §7.3: the samples skipped in empty macrocells are the reference's transparent ones.
  EXPECT_EQ(out.stats.samples + out.stats.samples_skipped, ref.samples)
      << "the split must take (or skip as transparent) exactly the reference's samples";
  const double e = max_abs_difference(out.image, ref.image);
  return {e, std::move(out.image), std::move(ref.image), out.stats};
}

}  // namespace bc::test
