#pragma once
// The default transfer function from the data (contract §2.1): a preset's colours over the
// window, opacity a ramp between two percentiles of the volume's value histogram. A scene that
// gives no transfer function gets it; it is resolved into plain points once the histogram is
// known (in-process from the volume, distributed from the agents' survey).
#include <string>
#include <vector>

#include "host/scene/transfer_function.h"
#include "host/volume/value_histogram.h"
#include "host/volume/volume_info.h"

namespace bc {

struct HistogramTf {
  std::string preset = "grey";
  // contract §2.1: nothing at or below the median (a scan's box is mostly air or background),
  // the full opacity from the 99th percentile up (a few bright outliers do not stretch the ramp).
  double low = 50, high = 99;               // percent (kept as the scene gives them, so they round-trip)
  static constexpr double kOpacity = 0.05;  // per reference slab, as the presets' ramps
  bool operator==(const HistogramTf&) const = default;
};

// contract §2.1's points over `window` (the scene's, or the §1.1 default).
std::vector<TfPoint> histogram_tf_points(const HistogramTf& tf, const ValueHistogram& histogram, ValueRange window);

}  // namespace bc
