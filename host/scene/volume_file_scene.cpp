#include "host/scene/volume_file_scene.h"

#include <nlohmann/json.hpp>

#include "host/scene/scene_parser.h"
#include "host/volume/dicom_volume_source.h"

namespace bc {

namespace {

namespace fs = std::filesystem;

bool is_hdf5_name(const fs::path& p) {
  const std::string e = p.extension().string();
  return e == ".h5" || e == ".hdf5" || e == ".he5";
}

// The scene's `volume` key for a path given where a scene goes: a Zarr folder (.zarray, or an
// OME-Zarr group's .zattrs/.zgroup), any other folder a DICOM series, an HDF5 file (its only 3-D
// dataset, or FILE.h5:/path/in/file), a DICOMDIR, else a volume file (NIfTI, NRRD, MetaImage).
nlohmann::json volume_key(const fs::path& input) {
  std::error_code ec;
  const std::string text = input.string();
  for (std::size_t colon = text.find(':'); colon != std::string::npos; colon = text.find(':', colon + 1)) {
    const fs::path file = text.substr(0, colon);
    if (is_hdf5_name(file) && fs::is_regular_file(file, ec))
      return {{"hdf5", fs::absolute(file).string()}, {"dataset", text.substr(colon + 1)}};
  }
  const fs::path abs = fs::absolute(input).lexically_normal();
  if (is_hdf5_name(input)) return {{"hdf5", abs.string()}};
  if (fs::is_directory(input, ec)) {
    const fs::path dir = abs.has_filename() ? abs : abs.parent_path();
    for (const char* marker : {".zarray", ".zattrs", ".zgroup"})
      if (fs::exists(dir / marker, ec)) return {{"zarr", dir.string()}};
    return {{"dicom", dir.string()}};
  }
  if (is_dicomdir_name(input)) return {{"dicom", abs.string()}};
  return {{"file", abs.string()}};
}

// Only what the volume file cannot say: the camera is left to the scene parser's framing
// (contract §14: the iso view, its bounding box filling the image with the default margin), so
// a scene file without a camera and a volume file frame alike; so is the transfer function, which
// comes from the volume's histogram (contract §2.1).
nlohmann::json volume_file_scene_document(const std::filesystem::path& file) {
  return {{"volume", volume_key(file)},
          {"camera", {{"projection", "perspective"}, {"fov_y", 30}}},
          {"image", {{"width", 512}, {"height", 512}, {"background", {0, 0, 0}}}},
          {"render", {{"step", 0.5}, {"tau", 0.99}}}};
}

}  // namespace

std::string scene_input_error(const std::string& input) {
  std::error_code ec;
  if (fs::exists(input, ec)) return "";
  for (std::size_t colon = input.find(':'); colon != std::string::npos; colon = input.find(':', colon + 1)) {
    const fs::path file = input.substr(0, colon);
    if (is_hdf5_name(file) && fs::is_regular_file(file, ec)) return "";
  }
  return "no such file or folder: " + input;
}

Scene load_scene_or_volume(const std::filesystem::path& input, std::span<const std::string> overrides) {
  if (input.extension() == ".json") return load_scene(input, overrides);
  nlohmann::json doc = volume_file_scene_document(input);
  for (const std::string& assignment : overrides) apply_override(doc, assignment);
  return parse_scene(doc, input.string() + " (the default scene of a volume file)", input.parent_path());
}

}  // namespace bc
