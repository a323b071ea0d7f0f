#include "host/scene/volume_file_scene.h"

#include <nlohmann/json.hpp>

#include "host/scene/scene_parser.h"

namespace bc {

namespace {

// Only what the volume file cannot say: the camera is left to the scene parser's framing
// (contract §14: the iso view, its bounding box filling the image with the default margin), so
// a scene file without a camera and a volume file frame alike; so is the transfer function, which
// comes from the volume's histogram (contract §2.1).
nlohmann::json volume_file_scene_document(const std::filesystem::path& file) {
  return {{"volume", {{"file", std::filesystem::absolute(file).string()}}},
          {"camera", {{"projection", "perspective"}, {"fov_y", 30}}},
          {"image", {{"width", 512}, {"height", 512}, {"background", {0, 0, 0}}}},
          {"render", {{"step", 0.5}, {"tau", 0.99}}}};
}

}  // namespace

Scene load_scene_or_volume(const std::filesystem::path& input, std::span<const std::string> overrides) {
  if (input.extension() == ".json") return load_scene(input, overrides);
  nlohmann::json doc = volume_file_scene_document(input);
  for (const std::string& assignment : overrides) apply_override(doc, assignment);
  return parse_scene(doc, input.string() + " (the default scene of a volume file)", input.parent_path());
}

}  // namespace bc
