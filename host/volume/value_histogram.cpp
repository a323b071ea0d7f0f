#include "host/volume/value_histogram.h"

#include <algorithm>
#include <cmath>

namespace bc {

int ValueHistogram::bin_of(double v) const {
  if (!(hi > lo)) return 0;
  // Halves first, so that a range wider than the largest double does not overflow.
  const double x = std::floor((v / 2 - lo / 2) / (hi / 2 - lo / 2) * kHistogramBins);
  return int(std::clamp(x, 0.0, double(kHistogramBins - 1)));
}

std::uint64_t ValueHistogram::total() const {
  std::uint64_t n = 0;
  for (std::uint64_t c : counts) n += c;
  return n;
}

double ValueHistogram::percentile(double p) const {
  const std::uint64_t n = total();
  if (n == 0) return lo;
  const double target = std::clamp(p, 0.0, 1.0) * double(n);
  double before = 0;
  const double width = hi / kHistogramBins - lo / kHistogramBins;
  for (int i = 0; i < kHistogramBins; ++i) {
    const double c = double(counts[std::size_t(i)]);
    if (c > 0 && before + c >= target) {
      const double frac = std::clamp((target - before) / c, 0.0, 1.0);
      return std::min(hi, lo + (i + frac) * width);
    }
    before += c;
  }
  return hi;
}

std::string histogram_problem(const ValueHistogram& h, std::uint64_t points) {
  if (!(std::isfinite(h.lo) && std::isfinite(h.hi) && h.lo <= h.hi)) return "histogram range is not finite lo <= hi";
  std::uint64_t sum = 0;
  for (std::uint64_t c : h.counts) {
    // Checked before adding, so a sum past 2^64 cannot wrap round into range.
    if (c > points - sum) return "histogram counts more values than the volume's grid points";
    sum += c;
  }
  if (h.lo == h.hi && h.counts[0] != sum) return "histogram of one value has counts outside bin 0";
  return {};
}

}  // namespace bc
