#include "host/volume/volume_checks.h"

#include <cmath>

#include "host/error.h"

namespace bc {

std::int64_t checked_mul(std::int64_t a, std::int64_t b, const std::string& what) {
  std::int64_t r = 0;
  if (a < 0 || b < 0 || __builtin_mul_overflow(a, b, &r)) throw Error(what + ": size overflows 64-bit arithmetic");
  return r;
}

std::int64_t checked_add(std::int64_t a, std::int64_t b, const std::string& what) {
  std::int64_t r = 0;
  if (a < 0 || b < 0 || __builtin_add_overflow(a, b, &r)) throw Error(what + ": size overflows 64-bit arithmetic");
  return r;
}

std::int64_t grid_bytes(const Index3& dims, VoxelType type, const std::string& what) {
  std::int64_t n = checked_mul(checked_mul(dims[0], dims[1], what), dims[2], what);
  return checked_mul(n, static_cast<std::int64_t>(voxel_size(type)), what);
}

std::string dims_string(const Index3& dims) {
  return std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]);
}

void validate_info(const VolumeInfo& info, const std::string& what) {
  static constexpr const char* kAxis = "xyz";
  for (int a = 0; a < 3; ++a) {
    if (info.dims[a] < 2)
      throw Error(what + ": dims " + dims_string(info.dims) + ": axis " + kAxis[a] +
                  " has fewer than 2 grid points (a size-1 axis has no cells)");
    if (!std::isfinite(info.spacing[a]) || info.spacing[a] <= 0.0)
      throw Error(what + ": spacing along " + kAxis[a] + " must be finite and > 0, got " +
                  std::to_string(info.spacing[a]));
    if (!std::isfinite(info.origin[a])) throw Error(what + ": origin along " + kAxis[a] + " must be finite");
  }
  grid_bytes(info.dims, info.type, what);
}

void apply_overrides(VolumeInfo& info, const VolumeSpec& spec) {
  if (spec.spacing) info.spacing = *spec.spacing;
  if (spec.origin) info.origin = *spec.origin;
}

}  // namespace bc
