#pragma once
// Camera paths (contract §16): an orbit about the target, or an animation of keyframes of camera
// and transfer function; each gives one plain scene per frame (the §3 camera, §2 points), which
// is what a pool of agents renders frame after frame with its bricks kept.
#include <optional>
#include <vector>

#include "host/scene/scene.h"

namespace bc {

enum class OrbitAxis { Up, X, Y, Z };

// `frames` scenes, frame i with the eye turned 360 i / frames degrees about the axis through the
// target (the camera's up, or a grid axis), counter-clockwise seen from the axis' tip; with
// `elevation`, the eye first set that many degrees above the plane normal to the axis, at the
// same distance. Throws bc::Error on frames < 1 or an eye on the axis with an elevation.
std::vector<Scene> orbit_scenes(const Scene& scene, int frames, OrbitAxis axis, std::optional<double> elevation);

// The scene's animation frame by frame (contract §16): target, eye distance, fov_y, height and
// transfer-function values linear in time, the view direction and up slerped.
std::vector<Scene> animation_scenes(const Scene& scene);

// The camera between two keyframes at w in [0, 1].
Camera interpolate_camera(const Camera& a, const Camera& b, double w);
// Two transfer functions' points blended at w: exact, both being piecewise linear (the union of
// their knots; a jump in either kept as two points at one s).
std::vector<TfPoint> interpolate_points(const std::vector<TfPoint>& a, const std::vector<TfPoint>& b, double w);

}  // namespace bc
