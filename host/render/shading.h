#pragma once
// contract §10 gradient shading, written once for the C++ renderers (the reference in double, the
// CPU caster in float); shaders/ mirrors it for Vulkan.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace bc::shading {

// The gradient of a grid point along one axis: central difference inside, one-sided at the
// two ends; a difference involving a NaN is 0. `f(i)` is the value at index i on that axis
// (after the §1 +-Inf replacement, not normalised); n = dims on the axis, h = the spacing.
template <typename Real, typename F>
inline Real axis_gradient(F&& f, std::int64_t i, std::int64_t n, Real h) {
  Real d;
  if (i == 0) {
    d = f(1) - f(0);
  } else if (i == n - 1) {
    d = f(n - 1) - f(n - 2);
  } else {
    d = f(i + 1) - f(i - 1);
    h = Real(2) * h;
  }
  return std::isnan(d) ? Real(0) : d / h;
}

// The headlight cosine x = |n . d| for a gradient g and a unit ray direction d, or -1 when
// |g| = 0 (the sample stays unshaded). Scaled by the largest component first, so neither a
// huge gradient nor a tiny one overflows or underflows the length.
template <typename Real>
inline Real headlight_cosine(const Real g[3], const Real d[3]) {
  const Real m = std::max({std::abs(g[0]), std::abs(g[1]), std::abs(g[2])});
  if (!(m > 0)) return Real(-1);
  const Real x = g[0] / m, y = g[1] / m, z = g[2] / m;
  const Real len = std::sqrt(x * x + y * y + z * z);
  return std::min(Real(1), std::abs(x * d[0] + y * d[1] + z * d[2]) / len);
}

template <typename Real>
struct Headlight {
  Real ambient, diffuse, specular, shininess;

  // Straight colour (point sampling): c' = min(1, c (ambient + diffuse x) + specular x^shininess).
  Real straight(Real c, Real x) const {
    return std::min(Real(1), c * (ambient + diffuse * x) + specular * std::pow(x, shininess));
  }
  // Premultiplied segment colour (pre-integration, §11): C' = min(A, C (...) + A specular x^shininess).
  Real premultiplied(Real c, Real a, Real x) const {
    return std::min(a, c * (ambient + diffuse * x) + a * specular * std::pow(x, shininess));
  }
};

}  // namespace bc::shading
