#include "host/render/image.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace bc {

double max_abs_difference(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) throw std::invalid_argument("max_abs_difference: sizes differ");
  double m = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) {
    const double d = std::abs(double(a.rgba[i]) - double(b.rgba[i]));
    if (std::isnan(d)) return std::numeric_limits<double>::infinity();
    m = std::max(m, d);
  }
  return m;
}

}  // namespace bc
