#pragma once
// The exact histogram of a volume's finite values (contract §2.1): every grid point counted once,
// in kHistogramBins equal bins over the volume's finite range. Computed in the survey with the
// brick ranges and cached with them (brick_ranges.h); the default transfer function's opacity
// ramp is placed at two of its percentiles.
#include <array>
#include <cstdint>
#include <string>

namespace bc {

constexpr int kHistogramBins = 256;

struct ValueHistogram {
  double lo = 0, hi = 0;  // the finite range the bins span (lo = hi = 0: no finite value)
  std::array<std::uint64_t, kHistogramBins> counts{};

  // Bin of a finite value in [lo, hi]: floor((v - lo) / (hi - lo) * bins), the top value in the
  // last bin; every value in bin 0 when lo == hi.
  int bin_of(double v) const;
  std::uint64_t total() const;
  // The value below which a fraction p (in [0, 1]) of the counted values lie, linear within its
  // bin (contract §2.1); lo when nothing is counted.
  double percentile(double p) const;
  bool operator==(const ValueHistogram&) const = default;
};

// Why `h` cannot be the histogram of a volume of `points` grid points (empty: it can): it needs a
// finite lo <= hi, counts summing to at most `points`, and with lo == hi every count in bin 0.
std::string histogram_problem(const ValueHistogram& h, std::uint64_t points);

}  // namespace bc
