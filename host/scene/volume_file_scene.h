#pragma once
// A file is a scene (issue #13): `render`, `serve`, `study` and `manager` take a volume file
// (NIfTI, NRRD, MetaImage; since #14 also a Zarr/OME-Zarr folder, an HDF5 file or FILE.h5:/dataset,
// a DICOM series folder) where they take a scene, and see it whole: the iso view framed to its
// bounding box (contract §14) and a grey ramp over its value range.
#include <filesystem>
#include <span>
#include <string>

#include "host/scene/scene.h"

namespace bc {

// A scene file (.json) loaded as load_scene does, or a volume file's default scene; then the
// `overrides` (path.to.key=JSON), either way. The default scene is built as a document, so the
// scene parser checks it and overrides apply to it: the iso view of contract §14 with the box
// fit (perspective, 30 degrees, 10 % margin), a grey ramp over the window.
// "" when `input` names something load_scene_or_volume can try (an existing file or folder, or
// FILE.h5:/dataset with FILE existing); else the message for the command line.
std::string scene_input_error(const std::string& input);

Scene load_scene_or_volume(const std::filesystem::path& input, std::span<const std::string> overrides = {});

}  // namespace bc
