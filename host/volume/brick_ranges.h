#pragma once
// Per-brick value ranges: the min and max finite value over the grid points each brick reads,
// and whether it holds +Inf or -Inf. Computed once per volume and brick size by reading every
// brick once, and cached beside a file volume (NAME.brickcast-ranges-bN.json, checked against
// the file's size and modification time) or, where that folder is not writable, under
// $XDG_CACHE_HOME/brickcast (default ~/.cache/brickcast). Used to skip bricks that the transfer
// function makes empty (contract §7).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "host/volume/brick_grid.h"
#include "host/volume/value_histogram.h"
#include "host/volume/volume_info.h"

namespace bc {

class VolumeSource;
struct VolumeSpec;

struct BrickValueRange {
  double lo = 0, hi = 0;  // finite values only; lo > hi when the brick has none
  bool pos_inf = false, neg_inf = false;
};

std::vector<BrickValueRange> compute_brick_ranges(const VolumeSource& volume, const BrickGrid& grid);

// contract §13, §7.1: each brick's range over the points of pyramid level `level` it reads
// (BrickGrid::points(brick, 0, level)); `level_source` is that level (volume_pyramid.h).
std::vector<BrickValueRange> compute_level_ranges(const VolumeSource& level_source, const BrickGrid& grid, int level);

// compute_level_ranges of level `level` >= 1, cached beside the level-0 ranges as they are
// (NAME.brickcast-ranges-bN-levelL.json), keyed by the volume's stamp, the level and, for
// float32 `type`, the window (its infinities take the window's ends before filtering). Only a
// miss calls `level_source` (which may build the pyramid): a second survey reads no voxel.
std::vector<BrickValueRange> level_brick_ranges(const VolumeSpec& spec, const BrickGrid& grid, int level,
                                                VoxelType type, ValueRange window,
                                                const std::function<const VolumeSource&()>& level_source);

// What a survey learns from the voxels: every brick's range and the volume's value histogram
// (each grid point counted once, by the brick that owns it, contract §4), in one read of each
// brick; float32 reads each brick twice, since its bins need the range first.
struct BrickSurvey {
  std::vector<BrickValueRange> ranges;
  ValueHistogram histogram;
};
BrickSurvey compute_brick_survey(const VolumeSource& volume, const BrickGrid& grid);

// Ranges and histogram from the cache when it holds both for this volume, else computed (and
// cached when `spec` is a file), as brick_ranges() below.
BrickSurvey brick_survey(const VolumeSpec& spec, const VolumeSource& volume, const BrickGrid& grid);

// The ranges of every brick, from the cache when it matches the volume, else computed with the
// histogram (and both cached when `spec` is a file).
std::vector<BrickValueRange> brick_ranges(const VolumeSpec& spec, const VolumeSource& volume, const BrickGrid& grid);

// Where a valid ranges cache for this volume and grid lies, without computing anything (for
// `brickcast info`); nullopt when there is none that matches.
std::optional<std::filesystem::path> cached_brick_ranges_file(const VolumeSpec& spec, const BrickGrid& grid);

// The contract's §1.1 default window of a file volume from its bricks' ranges: every grid point
// lies in some brick, so their finite ranges together are the volume's (no finite value: 0, 0).
// Procedural sources use their type's stored range instead.
ValueRange window_of_ranges(const std::vector<BrickValueRange>& ranges);

// The default window of the spec's volume, the one rule for the manager and agents: from the
// brick ranges when they are known (no second pass over the file), else the source's own.
ValueRange default_window(const VolumeSpec& spec, const VolumeSource& volume,
                          const std::vector<BrickValueRange>* ranges);

}  // namespace bc
