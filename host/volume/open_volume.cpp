#include <filesystem>

#include "host/error.h"
#include "host/volume/dicom_volume_source.h"
#include "host/volume/hdf5_volume_source.h"
#include "host/volume/itk_volume_source.h"
#include "host/volume/procedural_volume_source.h"
#include "host/volume/raw_volume_source.h"
#include "host/volume/reversed_axes.h"
#include "host/volume/volume_checks.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "host/volume/zarr_volume_source.h"

namespace bc {
namespace {

std::unique_ptr<VolumeSource> open_procedural(const VolumeSpec& spec) {
  UnitField field = nullptr;
  if (spec.procedural == "marschner-lobb")
    field = marschner_lobb;
  else if (spec.procedural == "shepp-logan")
    field = shepp_logan;
  else
    throw Error("volume.procedural: unknown source '" + spec.procedural + "' (expected shepp-logan or marschner-lobb)");
  VolumeInfo info;  // contract §9: spacing 1, origin 0 unless the scene says otherwise
  info.dims = spec.dims;
  info.type = spec.type;
  apply_overrides(info, spec);
  return std::make_unique<ProceduralVolumeSource>(info, spec.procedural, field);
}

void require_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error("file " + path.string() + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw Error("file " + path.string() + ": not a regular file");
}

// Hdf5 and Zarr, with "axes": "xyz" honoured: the file is opened as stored, its axes then
// reversed, and the scene's spacing/origin (in the scene's x, y, z) applied last.
std::unique_ptr<VolumeSource> open_chunked(const VolumeSpec& spec) {
  const auto open = spec.kind == VolumeSpec::Kind::Hdf5 ? open_hdf5_volume : open_zarr_volume;
  if (!spec.axes_xyz) return open(spec);
  VolumeSpec stored = spec;
  stored.axes_xyz = false;
  stored.spacing.reset();
  stored.origin.reset();
  return reverse_axes(open(stored), spec);
}

}  // namespace

std::unique_ptr<VolumeSource> open_volume(const VolumeSpec& spec) {
  switch (spec.kind) {
    case VolumeSpec::Kind::Procedural:
      return open_procedural(spec);
    case VolumeSpec::Kind::Raw:
      require_file(spec.path);
      return open_raw_volume(spec);
    case VolumeSpec::Kind::File:
      require_file(spec.path);
      return open_file_volume(spec);
    case VolumeSpec::Kind::Hdf5:
      require_file(spec.path);
      return open_chunked(spec);
    case VolumeSpec::Kind::Zarr:
      return open_chunked(spec);
    case VolumeSpec::Kind::Dicom:
      return open_dicom_volume(spec);
  }
  throw Error("volume: unknown kind");
}

VolumeInfo read_volume_info(const VolumeSpec& spec) {
  switch (spec.kind) {
    // Opening a procedural or raw source reads no voxel.
    case VolumeSpec::Kind::Procedural:
      return open_procedural(spec)->info();
    case VolumeSpec::Kind::Raw:
      require_file(spec.path);
      return open_raw_volume(spec)->info();
    case VolumeSpec::Kind::File:
      require_file(spec.path);
      return read_file_volume_info(spec);
    // Opening reads metadata only: HDF5's header, Zarr's .zarray/.zattrs (no chunk).
    case VolumeSpec::Kind::Hdf5:
      require_file(spec.path);
      return open_chunked(spec)->info();
    case VolumeSpec::Kind::Zarr:
      return open_chunked(spec)->info();
    case VolumeSpec::Kind::Dicom:
      return read_dicom_volume_info(spec);
  }
  throw Error("volume: unknown kind");
}

std::string describe_volume(const VolumeSpec& spec, const VolumeInfo& info) {
  const std::string name = spec.kind == VolumeSpec::Kind::Procedural ? spec.procedural : spec.path.filename().string();
  return name + " " + dims_string(info.dims) + " " + std::string(to_string(info.type));
}

}  // namespace bc
