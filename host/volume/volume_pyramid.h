#pragma once
// contract §13's pyramid: level l halves the cells of level l - 1 (level_dims, brick_grid.h),
// each point the NaN-aware tent filter of the level below. Levels are built box by box (never
// the whole volume in memory) into raw files in the cache folder (volume_cache.h's rules: keyed
// by the volume's stamp, locked so that N processes build once, trimmed least recently used),
// or taken from an OME-Zarr group's own multiscale levels when they are on §13's grid.
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"

namespace bc {

// contract §13's filter: the level-l points of `out` (a box of level_dims(finer dims, 1)) from
// `finer`, level l - 1, into `dst` (x fastest, the finer type). `window` replaces +-Inf first
// (float32 only). Reads only the finer points the box needs (2 lo - 1 .. 2 hi - 1, clipped).
void downsample_box(const VolumeSource& finer, const GridBox& out, ValueRange window, std::span<std::byte> dst);

class VolumePyramid {
 public:
  // Levels 1 .. max_level of `base` (level 0, kept by reference: it must outlive the pyramid),
  // each found or made at once. `spec` is base's scene volume (the cache's key; an OME-Zarr
  // group's levels); `window` the frame's (float32 volumes with infinities filter after §1's
  // replacement, so their levels are per window).
  VolumePyramid(const VolumeSpec& spec, const VolumeSource& base, int max_level, ValueRange window);
  ~VolumePyramid();
  VolumePyramid(const VolumePyramid&) = delete;
  VolumePyramid& operator=(const VolumePyramid&) = delete;

  int max_level() const { return int(levels_.size()); }
  const VolumeSource& level(int l) const { return l == 0 ? base_ : *levels_.at(std::size_t(l - 1)); }
  // Where each level came from ("cache FILE", "built FILE", "ome-zarr level N", "memory").
  const std::vector<std::string>& origins() const { return origins_; }

 private:
  const VolumeSource& base_;
  std::vector<std::unique_ptr<VolumeSource>> levels_;
  std::vector<std::string> origins_;
};

}  // namespace bc
