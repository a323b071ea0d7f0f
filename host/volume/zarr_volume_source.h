#pragma once
// Zarr v2 directory stores and OME-Zarr (NGFF 0.4) multiscale groups (the scene's
// {"zarr": DIR, "level": N}), read chunk by chunk: a box decodes only the chunks it overlaps,
// and a small LRU keeps the last decoded chunks for the neighbouring bricks (ghost layers).
// Arrays are C order, numpy's (z, y, x): the last axis is x; leading axes (OME's t, c) must
// have size 1. dtypes |u1 <u2 <i2 <f4 and their big-endian forms; compressors none, zlib,
// gzip, zstd and blosc; a missing chunk file holds fill_value.
#include <array>
#include <bit>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"

namespace bc {

// A `.zarray` document, checked: what the reader needs and nothing it cannot honour.
struct ZarrArrayMeta {
  enum class Compressor { None, Zlib, Gzip, Zstd, Blosc };
  std::vector<std::int64_t> shape;   // numpy order, slowest first
  std::vector<std::int64_t> chunks;  // the same length
  VoxelType type = VoxelType::UInt8;
  std::endian endian = std::endian::little;
  Compressor compressor = Compressor::None;
  std::array<std::byte, 4> fill{};  // one voxel of fill_value, native byte order
  char separator = '.';             // dimension_separator

  std::int64_t chunk_points() const;  // product of chunks
};

// Parses and checks `.zarray` text; throws bc::Error starting with `label` and naming the key.
// Bounds: every axis of shape <= 2^31 (contract §1), a chunk of at most 1 GiB decoded.
ZarrArrayMeta parse_zarray(std::string_view text, const std::string& label);

// Opens spec.path (spec.kind == Zarr): an array folder (with `.zarray`), or an OME-Zarr group
// (`.zattrs` with "multiscales") whose level spec.level is read, its spacing and origin from the
// level's and the group's coordinateTransformations (scale, translation). Throws bc::Error
// naming the folder or file and the problem.
std::unique_ptr<VolumeSource> open_zarr_volume(const VolumeSpec& spec);

}  // namespace bc
