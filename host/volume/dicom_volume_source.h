#pragma once
// DICOM series (the scene's {"dicom": DIR, "series": UID}) through GDCM: the single-frame
// greyscale images of one SeriesInstanceUID in a folder (or listed by a DICOMDIR: DIR names
// the DICOMDIR file, or a folder holding one, whose images then may lie in subfolders), ordered by ImagePositionPatient
// along the slice normal; x, y spacing from PixelSpacing, z spacing from the positions (never SliceThickness); origin
// the first slice's position. Rescale slope/intercept are applied: without one the stored type is kept (uint8, uint16,
// int16); with slope 1 and an integral intercept the result is int16 when every value BitsStored allows fits it (CT in
// HU); else float32. Slices are decoded once, whole, into memory (a series is one scan: small next to the chunked
// formats). GDCM stays inside dicom_volume_source.cpp.
#include <filesystem>
#include <memory>

#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"

namespace bc {

// Throws bc::Error naming the folder (and file) and the problem: no DICOM image, several series
// without "series" (their UIDs listed), a missing or duplicate slice (uneven positions),
// slices of different size, spacing or orientation, multi-frame or colour images.
std::unique_ptr<VolumeSource> open_dicom_volume(const VolumeSpec& spec);

// A file named DICOMDIR (any case): the media directory of PS3.10, which lists a disc's images.
bool is_dicomdir_name(const std::filesystem::path& p);

// What open_dicom_volume(spec).info() gives, from the headers alone (no pixel data decoded).
VolumeInfo read_dicom_volume_info(const VolumeSpec& spec);

}  // namespace bc
