#include "host/scene/volume_file_scene.h"

#include <cmath>
#include <numbers>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "host/scene/scene_parser.h"
#include "host/volume/volume_source.h"

namespace bc {

namespace {

nlohmann::json volume_file_scene_document(const std::filesystem::path& file) {
  VolumeSpec spec;
  spec.kind = VolumeSpec::Kind::File;
  spec.path = std::filesystem::absolute(file);
  const VolumeInfo info = read_volume_info(spec);
  const glm::dvec3 lo = info.origin;
  const glm::dvec3 hi = info.origin + glm::dvec3(info.dims[0] - 1, info.dims[1] - 1, info.dims[2] - 1) * info.spacing;
  const glm::dvec3 centre = (lo + hi) * 0.5;
  const double radius = 0.5 * glm::length(hi - lo);
  const double fov_y = 30;
  const double distance = radius / std::tan(fov_y / 2 * std::numbers::pi / 180.0) * 1.1;
  const glm::dvec3 eye = centre + glm::normalize(glm::dvec3(1, -1, 0.8)) * distance;
  return {{"volume", {{"file", spec.path.string()}}},
          {"transfer_function", {{"points", {{0, 0, 0, 0, 0}, {0.1, 0, 0, 0, 0}, {1, 1, 1, 1, 0.05}}}}},
          {"camera",
           {{"projection", "perspective"},
            {"eye", {eye.x, eye.y, eye.z}},
            {"target", {centre.x, centre.y, centre.z}},
            {"up", {0, 0, 1}},
            {"fov_y", fov_y}}},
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
