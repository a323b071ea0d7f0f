#include "host/volume/procedural_volume_source.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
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
    case VoxelType::UInt8: store_as(static_cast<std::uint8_t>(std::round(255.0 * f)), dst); break;
    case VoxelType::UInt16: store_as(static_cast<std::uint16_t>(std::round(65535.0 * f)), dst); break;
    case VoxelType::Int16: store_as(static_cast<std::int16_t>(std::round(32767.0 * f)), dst); break;
    case VoxelType::Float32: store_as(static_cast<float>(f), dst); break;
  }
}

ValueRange unit_value_range(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8: return {0.0, 255.0};
    case VoxelType::UInt16: return {0.0, 65535.0};
    case VoxelType::Int16: return {0.0, 32767.0};
    case VoxelType::Float32: return {0.0, 1.0};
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
    if (box.lo[a] < 0 || box.hi[a] > info_.dims[a]) throw Error("procedural volume " + name_ + ": read box outside the volume");
  // The x coordinates repeat for every row: compute them once per call.
  std::vector<double> xs(static_cast<std::size_t>(box.extent(0)));
  for (std::size_t i = 0; i < xs.size(); ++i) xs[i] = unit_coordinate(box.lo[0] + static_cast<std::int64_t>(i), info_.dims[0]);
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

}  // namespace bc
