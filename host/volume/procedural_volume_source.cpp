#include "host/volume/procedural_volume_source.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <vector>

#include "host/error.h"
#include "host/volume/volume_checks.h"

namespace bc {
namespace {

// contract §9: grid index i of n maps to -1 + 2i/(n-1).
double unit_coordinate(std::int64_t i, std::int64_t n) {
  return -1.0 + 2.0 * static_cast<double>(i) / static_cast<double>(n - 1);
}

template <typename T>
void store_as(T v, std::byte* dst) {
  std::memcpy(dst, &v, sizeof(T));
}

}  // namespace

void store_unit_value(double f, VoxelType type, std::byte* dst) {
  f = std::clamp(f, 0.0, 1.0);
  switch (type) {
    case VoxelType::UInt8:
      store_as(static_cast<std::uint8_t>(std::round(255.0 * f)), dst);
      break;
    case VoxelType::UInt16:
      store_as(static_cast<std::uint16_t>(std::round(65535.0 * f)), dst);
      break;
    case VoxelType::Int16:
      store_as(static_cast<std::int16_t>(std::round(32767.0 * f)), dst);
      break;
    case VoxelType::Float32:
      store_as(static_cast<float>(f), dst);
      break;
  }
}

ValueRange unit_value_range(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return {0.0, 255.0};
    case VoxelType::UInt16:
      return {0.0, 65535.0};
    case VoxelType::Int16:
      return {0.0, 32767.0};
    case VoxelType::Float32:
      return {0.0, 1.0};
  }
  return {};
}

ProceduralVolumeSource::ProceduralVolumeSource(const VolumeInfo& info, std::string name, UnitField field)
    : info_(info), name_(std::move(name)), field_(field) {
  validate_info(info_, "procedural volume " + name_);
}

void ProceduralVolumeSource::read(const GridBox& box, std::span<std::byte> dst) const {
  const std::size_t vs = voxel_size(info_.type);
  if (box.empty() || dst.size() != static_cast<std::size_t>(box.count()) * vs)
    throw Error("procedural volume " + name_ + ": read buffer does not match the box");
  for (int a = 0; a < 3; ++a)
    if (box.lo[a] < 0 || box.hi[a] > info_.dims[a])
      throw Error("procedural volume " + name_ + ": read box outside the volume");
  // The x coordinates repeat for every row: compute them once per call.
  std::vector<double> xs(static_cast<std::size_t>(box.extent(0)));
  for (std::size_t i = 0; i < xs.size(); ++i)
    xs[i] = unit_coordinate(box.lo[0] + static_cast<std::int64_t>(i), info_.dims[0]);
  std::byte* out = dst.data();
  for (std::int64_t k = box.lo[2]; k < box.hi[2]; ++k) {
    const double z = unit_coordinate(k, info_.dims[2]);
    for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j) {
      const double y = unit_coordinate(j, info_.dims[1]);
      for (const double x : xs) {
        store_unit_value(field_(x, y, z), info_.type, out);
        out += vs;
      }
    }
  }
}

std::string ProceduralVolumeSource::describe() const {
  return name_ + " " + dims_string(info_.dims) + " " + std::string(to_string(info_.type));
}

// --- Marschner–Lobb

// Written as contract §9 writes it, so tests can compare bit for bit.
double marschner_lobb(double x, double y, double z) {
  constexpr double pi = std::numbers::pi;
  const double r = std::sqrt(x * x + y * y);
  return (1.0 - std::sin(pi * z / 2.0) + 0.25 * (1.0 + std::cos(2.0 * pi * 6.0 * std::cos(pi * r / 2.0)))) / 2.5;
}

// --- Shepp–Logan

namespace {

struct Ellipsoid {
  double intensity;
  double a, b, c;          // half axes
  double x0, y0, z0;       // centre, in the rotated frame (as phantom3d applies it)
  double phi, theta, psi;  // Euler angles, degrees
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
    out[n].rot = {cpsi * cphi - cth * sphi * spsi,
                  cpsi * sphi + cth * cphi * spsi,
                  spsi * sth,
                  -spsi * cphi - cth * sphi * cpsi,
                  -spsi * sphi + cth * cphi * cpsi,
                  cpsi * sth,
                  sth * sphi,
                  -sth * cphi,
                  cth};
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
