#pragma once
// The contract §1 default window of a file volume: min and max of its finite values, found by
// reading it box by box (never the whole volume in one buffer) and computed at most once.
#include <cstdint>
#include <mutex>
#include <vector>

#include "host/volume/volume_info.h"

namespace bc {

class VolumeSource;

// Scans `volume` in boxes of at most `max_box_bytes`. A volume with no finite value gives
// lo = hi = 0.
ValueRange scan_value_range(const VolumeSource& volume, std::int64_t max_box_bytes = std::int64_t{32} << 20);

// `bins` counts of the volume's finite values in [range.lo, range.hi] (values outside are not
// counted), from whole z-slices evenly spaced so that at most about `max_points` grid points are
// read: what the viewer draws under its transfer function, not an exact census.
std::vector<std::uint64_t> value_histogram(const VolumeSource& volume, ValueRange range, int bins,
                                           std::int64_t max_points = std::int64_t{1} << 24);

// The cache a file source keeps: the first call scans, later ones (from any thread) reuse it.
class CachedValueRange {
 public:
  const ValueRange& get(const VolumeSource& volume) const {
    std::call_once(once_, [&] { range_ = scan_value_range(volume); });
    return range_;
  }

 private:
  mutable std::once_flag once_;
  mutable ValueRange range_;
};

}  // namespace bc
