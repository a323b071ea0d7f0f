#include "host/scene/histogram_tf.h"

#include <algorithm>

#include "host/error.h"
#include "host/scene/tf_sources.h"

namespace bc {

std::vector<TfPoint> histogram_tf_points(const HistogramTf& tf, const ValueHistogram& histogram, ValueRange window) {
  const TfPreset* preset = find_tf_preset(tf.preset);
  if (!preset) throw Error("transfer_function.auto: unknown preset \"" + tf.preset + "\"");
  // contract §1's s of a data value, clamped to the window.
  auto s_of = [&](double v) {
    if (window.hi == window.lo) return v < window.lo ? 0.0 : 1.0;
    // Halves first: a window wider than the largest double must not give inf / inf.
    const double s = (v / 2 - window.lo / 2) / (window.hi / 2 - window.lo / 2);
    return s >= 0 ? std::min(s, 1.0) : 0.0;
  };
  const double s0 = s_of(histogram.percentile(tf.low / 100)), s1 = s_of(histogram.percentile(tf.high / 100));
  const TransferFunction colours(preset->points);
  std::vector<double> knots{0.0, s0, s1, 1.0};
  for (const TfPoint& p : preset->points) knots.push_back(p.s);
  std::sort(knots.begin(), knots.end());
  knots.erase(std::unique(knots.begin(), knots.end()), knots.end());
  std::vector<TfPoint> out;
  for (double s : knots) {
    const auto c = colours.evaluate(s);
    if (s1 <= s0) {
      // No room for a ramp (a constant volume, or both percentiles clamped to one end): a step
      // at s0, right-continuous as contract §2 reads repeated points.
      if (s == s0) out.push_back({s, c[0], c[1], c[2], 0.0});
      out.push_back({s, c[0], c[1], c[2], s < s0 ? 0.0 : HistogramTf::kOpacity});
      continue;
    }
    const double a = s <= s0 ? 0.0 : s >= s1 ? HistogramTf::kOpacity : HistogramTf::kOpacity * (s - s0) / (s1 - s0);
    out.push_back({s, c[0], c[1], c[2], a});
  }
  return out;
}

}  // namespace bc
