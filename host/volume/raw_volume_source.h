#pragma once
// A volume whose voxels lie uncompressed in one file at a known offset: the scene's raw
// volumes, and raw-encoded NIfTI, NRRD and MetaImage data. Boxes are read straight from the
// file (pread of rows, safe from any number of threads), so the volume need not fit in memory.
#include <bit>
#include <cstdint>
#include <filesystem>

#include "host/volume/value_range.h"
#include "host/volume/volume_source.h"

namespace bc {

struct RawLayout {
  std::filesystem::path data_file;
  std::int64_t offset = 0;  // bytes before voxel (0, 0, 0)
  std::endian endian = std::endian::little;
};

class RawVolumeSource final : public VolumeSource {
 public:
  // `source_file` is what the scene named (the header for .nhdr/.mhd, else the data file
  // itself); errors name it. Throws bc::Error if the data file is missing or shorter than
  // offset + voxel bytes.
  RawVolumeSource(const VolumeInfo& info, const RawLayout& layout, const std::filesystem::path& source_file);

  const VolumeInfo& info() const override { return info_; }
  void read(const GridBox& box, std::span<std::byte> dst) const override;
  ValueRange default_window() const override { return window_.get(*this); }
  std::string describe() const override;

 private:
  // Owns the descriptor, so a constructor that throws after opening still closes it.
  struct FileHandle {
    int fd = -1;
    FileHandle() = default;
    FileHandle(const FileHandle&) = delete;
    FileHandle& operator=(const FileHandle&) = delete;
    ~FileHandle();
  };

  void read_exact(std::byte* dst, std::int64_t bytes, std::int64_t offset) const;

  VolumeInfo info_;
  RawLayout layout_;
  std::filesystem::path source_file_;
  std::string label_;  // "file PATH", for errors
  FileHandle file_;
  CachedValueRange window_;
};

// The scene's {"raw": PATH, "dims", "type", "endian", "header_bytes"}: the file must hold
// exactly header_bytes + dims * voxel size bytes, so wrong dims are caught.
std::unique_ptr<VolumeSource> open_raw_volume(const VolumeSpec& spec);

// Swaps the bytes of each `size`-byte voxel in place (big-endian files on a little-endian host).
void byte_swap(std::span<std::byte> voxels, std::size_t size);

}  // namespace bc
