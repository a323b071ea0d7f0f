#include "host/volume/shepp_logan.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace bc {
namespace {

struct Ellipsoid {
  double intensity;
  double a, b, c;             // half axes
  double x0, y0, z0;          // centre, in the rotated frame (as phantom3d applies it)
  double phi, theta, psi;     // Euler angles, degrees
};

// Schabel's modified_shepp_logan table, row for row.
constexpr std::array<Ellipsoid, 10> kTable{{
    {1.0, .6900, .920, .810, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {-.8, .6624, .874, .780, 0.0, -.0184, 0.0, 0.0, 0.0, 0.0},
    {-.2, .1100, .310, .220, .22, 0.0, 0.0, -18.0, 0.0, 10.0},
    {-.2, .1600, .410, .280, -.22, 0.0, 0.0, 18.0, 0.0, 10.0},
    {.1, .2100, .250, .410, 0.0, .35, -.15, 0.0, 0.0, 0.0},
    {.1, .0460, .046, .050, 0.0, .1, .25, 0.0, 0.0, 0.0},
    {.1, .0460, .046, .050, 0.0, -.1, .25, 0.0, 0.0, 0.0},
    {.1, .0460, .023, .050, -.08, -.605, 0.0, 0.0, 0.0, 0.0},
    {.1, .0230, .023, .020, 0.0, -.606, 0.0, 0.0, 0.0, 0.0},
    {.1, .0230, .046, .020, .06, -.605, 0.0, 0.0, 0.0, 0.0},
}};

// What one point needs per ellipsoid: the Euler rotation and the inverse squared half axes,
// computed once instead of per voxel.
struct Prepared {
  double intensity;
  std::array<double, 9> rot;  // row-major
  double x0, y0, z0;
  double ia2, ib2, ic2;
};

std::array<Prepared, 10> prepare() {
  std::array<Prepared, 10> out{};
  for (std::size_t n = 0; n < kTable.size(); ++n) {
    const Ellipsoid& e = kTable[n];
    const double d = std::numbers::pi / 180.0;
    const double cphi = std::cos(e.phi * d), sphi = std::sin(e.phi * d);
    const double cth = std::cos(e.theta * d), sth = std::sin(e.theta * d);
    const double cpsi = std::cos(e.psi * d), spsi = std::sin(e.psi * d);
    out[n].intensity = e.intensity;
    out[n].rot = {cpsi * cphi - cth * sphi * spsi,  cpsi * sphi + cth * cphi * spsi,  spsi * sth,
                  -spsi * cphi - cth * sphi * cpsi, -spsi * sphi + cth * cphi * cpsi, cpsi * sth,
                  sth * sphi,                       -sth * cphi,                      cth};
    out[n].x0 = e.x0;
    out[n].y0 = e.y0;
    out[n].z0 = e.z0;
    out[n].ia2 = 1.0 / (e.a * e.a);
    out[n].ib2 = 1.0 / (e.b * e.b);
    out[n].ic2 = 1.0 / (e.c * e.c);
  }
  return out;
}

}  // namespace

double shepp_logan(double x, double y, double z) {
  static const std::array<Prepared, 10> ellipsoids = prepare();
  double f = 0.0;
  for (const Prepared& e : ellipsoids) {
    // phantom3d rotates the point, then subtracts the centre.
    const double u = e.rot[0] * x + e.rot[1] * y + e.rot[2] * z - e.x0;
    const double v = e.rot[3] * x + e.rot[4] * y + e.rot[5] * z - e.y0;
    const double w = e.rot[6] * x + e.rot[7] * y + e.rot[8] * z - e.z0;
    if (u * u * e.ia2 + v * v * e.ib2 + w * w * e.ic2 <= 1.0) f += e.intensity;
  }
  return std::clamp(f, 0.0, 1.0);
}

}  // namespace bc
