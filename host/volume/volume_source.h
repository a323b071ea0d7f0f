#pragma once
// A volume that hands out any box of its grid points on demand, in its own voxel type.
// Implementations: files (NIfTI, NRRD, MetaImage, raw) and procedural phantoms. Renderers ask
// for bricks only (see brick_data.h) and never need the whole volume in memory.
#include <cstddef>
#include <memory>
#include <span>
#include <string>

#include "host/volume/volume_info.h"

namespace bc {

struct VolumeSpec;

class VolumeSource {
 public:
  virtual ~VolumeSource() = default;

  virtual const VolumeInfo& info() const = 0;

  // Copies the grid points of `box` (which lies inside the dims) into `dst`, x fastest, then y,
  // then z, in the volume's own voxel type; dst.size() == box.count() * voxel_size(type).
  virtual void read(const GridBox& box, std::span<std::byte> dst) const = 0;

  // contract §1 default window. May scan the whole volume once (brick by brick); cached after.
  virtual ValueRange default_window() const = 0;

  // A short human description ("ch2better.nii.gz", "marschner-lobb 256^3 uint8") for logs.
  virtual std::string describe() const = 0;
};

// Opens what a scene's `volume` key describes. Throws bc::Error naming the file and problem.
std::unique_ptr<VolumeSource> open_volume(const VolumeSpec& spec);

// What open_volume(spec).info() gives, from the header alone: no voxel is read or decoded (a
// compressed file's header is inflated, its data is not). The manager knows a volume by this.
VolumeInfo read_volume_info(const VolumeSpec& spec);

// "ch2better.nii.gz 301x370x316 uint8", as VolumeSource::describe() says it.
std::string describe_volume(const VolumeSpec& spec, const VolumeInfo& info);

}  // namespace bc
