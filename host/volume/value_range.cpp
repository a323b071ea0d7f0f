#include "host/volume/value_range.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <vector>

#include "host/volume/volume_source.h"

namespace bc {
namespace {

// Calls f(value) for every voxel of `bytes`, read as `type` (unaligned, as files store them).
template <typename F>
void for_each_value(VoxelType type, std::span<const std::byte> bytes, F&& f) {
  auto each = [&]<typename T>(T) {
    const std::size_t n = bytes.size() / sizeof(T);
    for (std::size_t i = 0; i < n; ++i) {
      T v;
      std::memcpy(&v, bytes.data() + i * sizeof(T), sizeof(T));
      f(static_cast<double>(v));
    }
  };
  switch (type) {
    case VoxelType::UInt8:
      return each(std::uint8_t{});
    case VoxelType::UInt16:
      return each(std::uint16_t{});
    case VoxelType::Int16:
      return each(std::int16_t{});
    case VoxelType::Float32:
      return each(float{});
  }
}

// Boxes that cover the volume in x-fastest order: whole z-slabs when they fit the budget
// (contiguous in a raw file), else rows split along y, then x.
std::vector<GridBox> cover(const Index3& dims, std::int64_t voxel_bytes, std::int64_t max_box_bytes) {
  const std::int64_t budget = std::max<std::int64_t>(1, max_box_bytes / voxel_bytes);
  const std::int64_t bx = std::min(dims[0], budget);
  const std::int64_t by = std::clamp<std::int64_t>(budget / bx, 1, dims[1]);
  const std::int64_t bz = by == dims[1] ? std::clamp<std::int64_t>(budget / (bx * by), 1, dims[2]) : 1;
  std::vector<GridBox> boxes;
  for (std::int64_t z = 0; z < dims[2]; z += bz)
    for (std::int64_t y = 0; y < dims[1]; y += by)
      for (std::int64_t x = 0; x < dims[0]; x += bx)
        boxes.push_back({{x, y, z}, {std::min(x + bx, dims[0]), std::min(y + by, dims[1]), std::min(z + bz, dims[2])}});
  return boxes;
}

}  // namespace

std::vector<std::uint64_t> value_histogram(const VolumeSource& volume, ValueRange range, int bins,
                                           std::int64_t max_points) {
  std::vector<std::uint64_t> out(static_cast<std::size_t>(std::max(1, bins)), 0);
  const double scale = range.hi > range.lo ? double(out.size()) / (range.hi - range.lo) : 0.0;
  const VolumeInfo& info = volume.info();
  const std::int64_t slice = info.dims[0] * info.dims[1];
  const std::int64_t slices = std::clamp<std::int64_t>(max_points / std::max<std::int64_t>(1, slice), 1, info.dims[2]);
  const auto vs = static_cast<std::int64_t>(voxel_size(info.type));
  std::vector<std::byte> buffer(static_cast<std::size_t>(slice * vs));
  for (std::int64_t i = 0; i < slices; ++i) {
    const std::int64_t z = slices == 1 ? info.dims[2] / 2 : i * (info.dims[2] - 1) / (slices - 1);
    volume.read({{0, 0, z}, {info.dims[0], info.dims[1], z + 1}}, buffer);
    for_each_value(info.type, buffer, [&](double d) {
      if (!(d >= range.lo && d <= range.hi)) return;  // NaN falls out here too
      ++out[std::min(static_cast<std::size_t>((d - range.lo) * scale), out.size() - 1)];
    });
  }
  return out;
}

ValueRange scan_value_range(const VolumeSource& volume, std::int64_t max_box_bytes) {
  const VolumeInfo& info = volume.info();
  const auto vs = static_cast<std::int64_t>(voxel_size(info.type));
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  std::vector<std::byte> buffer;
  for (const GridBox& box : cover(info.dims, vs, max_box_bytes)) {
    buffer.resize(static_cast<std::size_t>(box.count() * vs));
    volume.read(box, buffer);
    for_each_value(info.type, buffer, [&](double d) {
      if (!std::isfinite(d)) return;  // contract §1: the window covers finite values only
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    });
  }
  if (lo > hi) return {0.0, 0.0};
  return {lo, hi};
}

}  // namespace bc
