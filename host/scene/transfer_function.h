#pragma once
// The piecewise-linear transfer function of contract §2, evaluated exactly (no lookup table).
#include <array>
#include <vector>

namespace bc {

struct TfPoint {
  double s = 0, r = 0, g = 0, b = 0, a = 0;
  bool operator==(const TfPoint&) const = default;
};

class TransferFunction {
 public:
  TransferFunction() = default;
  // Points must be sorted by s (ties allowed) with every value in [0, 1]; checked by the parser.
  explicit TransferFunction(std::vector<TfPoint> points);

  const std::vector<TfPoint>& points() const { return points_; }

  // Straight (not premultiplied) colour and slab opacity at normalised scalar s (contract §2):
  // linear between points, the end values outside, right-continuous where two points share s.
  template <typename Real>
  std::array<Real, 4> evaluate(Real s) const;

  // The largest opacity over [s0, s1] (piecewise linear: at an end or at a control point).
  double max_alpha(double s0, double s1) const;

 private:
  std::vector<TfPoint> points_;
};

template <typename Real>
std::array<Real, 4> TransferFunction::evaluate(Real s) const {
  const auto& p = points_;
  if (p.empty()) return {0, 0, 0, 0};
  auto value = [](const TfPoint& q) { return std::array<Real, 4>{Real(q.r), Real(q.g), Real(q.b), Real(q.a)}; };
  if (s < Real(p.front().s)) return value(p.front());
  // The last point with p.s <= s holds from its s on; interpolate towards the next one.
  std::size_t i = 0;
  while (i + 1 < p.size() && Real(p[i + 1].s) <= s) ++i;
  if (i + 1 == p.size()) return value(p[i]);
  const Real s0 = Real(p[i].s), s1 = Real(p[i + 1].s);
  const Real w = (s - s0) / (s1 - s0);
  const auto v0 = value(p[i]), v1 = value(p[i + 1]);
  return {v0[0] + w * (v1[0] - v0[0]), v0[1] + w * (v1[1] - v0[1]), v0[2] + w * (v1[2] - v0[2]),
          v0[3] + w * (v1[3] - v0[3])};
}

}  // namespace bc
