#pragma once
// Camera framing in scene terms (contract §14): a named view, azimuth / elevation / roll about
// the volume's centre, and a fit that makes the volume's bounding box (its 8 corners) fill the
// image up to a margin, for either projection. Resolved once, when the scene is loaded, into the
// plain eye / target / up (and orthographic height) of contract §3, so nothing downstream (the
// renderers, the manager, the scene message) knows framing exists.
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>

#include "host/scene/camera.h"
#include "host/volume/volume_info.h"

namespace bc {

struct Framing {
  enum class Fit { Box, Sphere };
  std::string view = "iso";
  double azimuth = 0, elevation = 0, roll = 0;  // degrees, added to the view's own
  double zoom = 1;                              // > 0: the fill fraction is zoom * (1 - margin)
  double margin = 0.1;                          // [0, 1): the fraction of the half-image left free
  Fit fit = Fit::Box;
};

// What the scene's camera object gave; whatever it left out is computed (contract §14).
struct CameraRequest {
  Camera::Projection projection = Camera::Projection::Perspective;
  double fov_y = 30;
  std::optional<glm::dvec3> eye, target, up;
  std::optional<double> height;
  Framing framing;
};

// The named views of contract §14's table.
struct NamedView {
  const char* name;
  glm::dvec3 eye_side;   // e0: from the target towards the eye
  glm::dvec3 up;         // u0
  double azimuth = 0;    // base azimuth, degrees
  double elevation = 0;  // base elevation, degrees
};
std::span<const NamedView> named_views();
const NamedView* find_view(std::string_view name);
std::string view_names();  // "iso, front, back, left, right, top, bottom"

// The closed box D (contract §1) in world units.
struct WorldBox {
  glm::dvec3 lo, hi;
};
WorldBox world_domain_box(const VolumeInfo& info);

// Does the request need the volume's box (anything left to compute)?
bool needs_framing(const CameraRequest& request);

// The contract §3 camera: explicit eye / target / up / height win, the rest from the framing,
// fitted to `box` for an image of width x height. Throws bc::Error naming the camera key.
Camera resolve_camera(const CameraRequest& request, const WorldBox& box, int width, int height);

// eye, target, up, projection and fov_y or height: what --stats reports so a view can be pinned.
nlohmann::json camera_json(const Camera& camera);

}  // namespace bc
