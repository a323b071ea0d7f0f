#pragma once
// The viewer's speed/accuracy choice for a coarse frame (docs/viewer.md, "The coarse cost
// model"): t(s, k) = t0 + (t_exact - t0) / (s² k), with the image scaled down by s and the step
// multiplied by k, measured on the session's own frames.
#include <optional>
#include <vector>

namespace bc {

struct CoarseChoice {
  int scale = 1;           // the image is 1/scale of the scene's on each axis
  int step_factor = 1;     // the step is this many times the scene's
  double predicted_s = 0;  // modelled frame time
};

class CoarseModel {
 public:
  explicit CoarseModel(double budget_s) : budget_s_(budget_s) {}

  // A finished exact frame took `seconds`; a coarse one with (scale, step_factor) took `seconds`.
  void exact_frame(double seconds);
  void coarse_frame(const CoarseChoice& choice, double seconds);

  // The finest (s, k) predicted within the budget; empty when the exact frame fits it already.
  std::optional<CoarseChoice> choose() const;
  double predict(int scale, int step_factor) const;
  double budget_s() const { return budget_s_; }
  std::optional<double> exact_s() const { return exact_s_; }

 private:
  double budget_s_;
  std::optional<double> exact_s_;
  std::vector<double> fixed_samples_;  // t0 estimates of the last coarse frames
  double fixed_s_ = 0;                 // t0: their median
};

}  // namespace bc
