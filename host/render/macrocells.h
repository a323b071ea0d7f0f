#pragma once
// contract §7.3: empty space inside a brick. The brick's cells are split into macrocells of
// kMacrocellSize cells a side, each with the value range (§7.1's) of the grid points a sample in
// it may read, widened to its neighbours' so that a caster's float cell, a rounding away from
// the exact one, still reads inside it. Each frame, a macrocell whose range meets only zero
// opacity holds only samples of alpha exactly 0, which a ray may skip: the image is unchanged.
#include <cstdint>
#include <memory>
#include <vector>

#include "host/render/frame_setup.h"
#include "host/render/grid_ray.h"
#include "host/volume/brick_data.h"
#include "host/volume/brick_ranges.h"

namespace bc {

// Cells a side of a macrocell, a power of two. 8, issue #15's suggestion: on Colin27 it takes
// 3.5x fewer samples than no macrocells (README); 4 and 16 are not measured yet.
inline constexpr int kMacrocellSize = 8;

struct MacrocellRanges {
  GridBox cells;  // the brick's cells
  int size = kMacrocellSize;
  Index3 count{0, 0, 0};  // macrocells per axis
  // Per macrocell, x fastest: the range over the points of its own cells and of its 26
  // neighbours' (clipped to the brick), which holds every point a float cell off by one reads.
  std::vector<BrickValueRange> ranges;
};

// The macrocell ranges of the brick's voxels for its `cells`, computed on first use and kept
// with the brick (BrickData::macrocells), so a cached brick pays once, not every frame.
std::shared_ptr<const MacrocellRanges> macrocell_ranges(const BrickData& data, const GridBox& cells,
                                                        int size = kMacrocellSize);

// Per macrocell, 1 where the frame's transfer function gives every value of its range zero
// opacity (§7.1's test on a range widened by a rounding margin of the float samples).
std::vector<std::uint8_t> empty_macrocells(const MacrocellRanges& m, const FrameSetup& frame);

// Runs of a ray's owned samples [first, last] (contract §4) that lie outside empty macrocells,
// by the exact double position of each sample: what a caster must take. `begin` is the first
// sample of a run, relative to `first`, `taken_end` the number of samples taken up to its end.
struct KeptRun {
  std::int32_t begin = 0, taken_end = 0;
};
// Writes at most `capacity` runs to `out` and returns how many; past the capacity the rest of
// the ray is one run (nothing more skipped). `empty` from empty_macrocells.
// The capacity both casters use (the Vulkan caster's kRunCapacity), so they skip the same samples.
inline constexpr int kKeptRunCapacity = 16;
int kept_runs(const MacrocellRanges& m, const std::uint8_t* empty, const GridRay& ray, double dt, std::int64_t first,
              std::int64_t last, KeptRun* out, int capacity);

}  // namespace bc
