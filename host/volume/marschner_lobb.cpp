#include "host/volume/marschner_lobb.h"

#include <cmath>
#include <numbers>

namespace bc {

// Written as contract §9 writes it, so tests can compare bit for bit.
double marschner_lobb(double x, double y, double z) {
  constexpr double pi = std::numbers::pi;
  const double r = std::sqrt(x * x + y * y);
  return (1.0 - std::sin(pi * z / 2.0) + 0.25 * (1.0 + std::cos(2.0 * pi * 6.0 * std::cos(pi * r / 2.0)))) / 2.5;
}

}  // namespace bc
