#pragma once
// A volume decoded once into memory in its own voxel type: compressed files (gzip NIfTI and
// NRRD, compressed MetaImage), whose boxes cannot be read from the file directly.
#include <vector>

#include "host/volume/value_range.h"
#include "host/volume/volume_source.h"

namespace bc {

class MemoryVolumeSource final : public VolumeSource {
 public:
  // `voxels` holds the whole grid, x fastest; its size must match info. `name` is the file's
  // name, for describe() and errors.
  MemoryVolumeSource(const VolumeInfo& info, std::vector<std::byte> voxels, std::string name);

  const VolumeInfo& info() const override { return info_; }
  void read(const GridBox& box, std::span<std::byte> dst) const override;
  ValueRange default_window() const override { return window_.get(*this); }
  std::string describe() const override;

 private:
  VolumeInfo info_;
  std::vector<std::byte> voxels_;
  std::string name_;
  CachedValueRange window_;
};

}  // namespace bc
