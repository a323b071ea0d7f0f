#include "host/scene/transfer_function.h"

#include <algorithm>

namespace bc {

TransferFunction::TransferFunction(std::vector<TfPoint> points) : points_(std::move(points)) {}

double TransferFunction::max_alpha(double s0, double s1) const {
  double m = std::max(evaluate<double>(s0)[3], evaluate<double>(s1)[3]);
  for (const TfPoint& p : points_)
    if (p.s >= s0 && p.s <= s1) m = std::max(m, p.a);
  return m;
}

}  // namespace bc
