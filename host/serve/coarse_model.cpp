#include "host/serve/coarse_model.h"

#include <algorithm>
#include <array>

namespace bc {

namespace {
constexpr std::array<int, 6> kScales{1, 2, 3, 4, 6, 8};
constexpr std::array<int, 3> kStepFactors{1, 2, 4};
}  // namespace

void CoarseModel::exact_frame(double seconds) {
  exact_s_ = seconds;
  fixed_s_ = std::min(fixed_s_, seconds);
}

void CoarseModel::coarse_frame(const CoarseChoice& c, double seconds) {
  if (!exact_s_) return;
  // t = t0 + (T - t0) / w with w = s² k  ⇒  t0 = (t w - T) / (w - 1): what the frame cost beyond
  // its share of the exact frame's work. The median of the last few is kept, so one frame slowed
  // by a busy machine does not make every later coarse frame coarser.
  const double w = double(c.scale) * c.scale * c.step_factor;
  if (w <= 1) return;
  fixed_samples_.push_back(std::clamp((seconds * w - *exact_s_) / (w - 1), 0.0, *exact_s_));
  if (fixed_samples_.size() > 8) fixed_samples_.erase(fixed_samples_.begin());
  std::vector<double> sorted = fixed_samples_;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  fixed_s_ = sorted[sorted.size() / 2];
}

double CoarseModel::predict(int scale, int step_factor) const {
  if (!exact_s_) return 0;
  const double w = double(scale) * scale * step_factor;
  return fixed_s_ + (*exact_s_ - fixed_s_) / w;
}

std::optional<CoarseChoice> CoarseModel::choose() const {
  if (!exact_s_) return CoarseChoice{4, 2, 0};  // nothing measured yet
  if (*exact_s_ <= budget_s_) return std::nullopt;
  // The finest first: the least work reduction whose prediction fits, scale before step.
  std::optional<CoarseChoice> best;
  for (int s : kScales)
    for (int k : kStepFactors) {
      if (s == 1 && k == 1) continue;
      const double t = predict(s, k);
      if (t > budget_s_) continue;
      const double work = double(s) * s * k;
      if (!best || work < double(best->scale) * best->scale * best->step_factor) best = CoarseChoice{s, k, t};
    }
  if (best) return best;
  return CoarseChoice{kScales.back(), kStepFactors.back(), predict(kScales.back(), kStepFactors.back())};
}

}  // namespace bc
