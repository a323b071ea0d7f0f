#include "host/volume/memory_volume_source.h"

#include <cstring>

#include "host/error.h"
#include "host/volume/volume_checks.h"

namespace bc {

MemoryVolumeSource::MemoryVolumeSource(const VolumeInfo& info, std::vector<std::byte> voxels, std::string name)
    : info_(info), voxels_(std::move(voxels)), name_(std::move(name)) {
  validate_info(info_, name_);
  if (static_cast<std::int64_t>(voxels_.size()) != grid_bytes(info_.dims, info_.type, name_))
    throw Error(name_ + ": decoded " + std::to_string(voxels_.size()) + " bytes, expected " +
                std::to_string(grid_bytes(info_.dims, info_.type, name_)));
}

void MemoryVolumeSource::read(const GridBox& box, std::span<std::byte> dst) const {
  const auto vs = static_cast<std::int64_t>(voxel_size(info_.type));
  const Index3& d = info_.dims;
  if (box.empty() || dst.size() != static_cast<std::size_t>(box.count() * vs))
    throw Error(name_ + ": read buffer does not match the box");
  for (int a = 0; a < 3; ++a)
    if (box.lo[a] < 0 || box.hi[a] > d[a]) throw Error(name_ + ": read box outside the volume");
  const std::int64_t row = box.extent(0) * vs;
  std::byte* out = dst.data();
  for (std::int64_t k = box.lo[2]; k < box.hi[2]; ++k)
    for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j) {
      std::memcpy(out, voxels_.data() + ((k * d[1] + j) * d[0] + box.lo[0]) * vs, static_cast<std::size_t>(row));
      out += row;
    }
}

std::string MemoryVolumeSource::describe() const {
  return name_ + " " + dims_string(info_.dims) + " " + std::string(to_string(info_.type));
}

}  // namespace bc
