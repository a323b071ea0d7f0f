#include "host/render/brick_lod.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace bc {

int brick_lod_level(const FrameSetup& frame, const BrickGrid& grid, const Index3& brick) {
  const int max_level = frame.render.lod_max_level;
  if (max_level <= 0) return 0;
  const Camera& cam = frame.rays.camera();
  const double H = double(frame.image.height);
  double pixel = 0;  // world units per pixel at the brick's nearest point
  if (cam.projection == Camera::Projection::Orthographic) {
    pixel = cam.height / H;
  } else {
    // z: the smallest (c - eye) . forward over the 8 corners of the §5 box.
    const GridBox cells = grid.cells(brick);
    const glm::dvec3& forward = frame.rays.frame().forward;
    double z = std::numeric_limits<double>::infinity();
    for (int c = 0; c < 8; ++c) {
      glm::dvec3 g;
      for (int a = 0; a < 3; ++a) g[a] = double((c >> a) & 1 ? cells.hi[a] : cells.lo[a]);
      const glm::dvec3 p = frame.volume.origin + g * frame.volume.spacing;
      z = std::min(z, glm::dot(p - cam.eye, forward));
    }
    if (z <= 0) return 0;
    pixel = 2 * z * std::tan(cam.fov_y * 0.5 * M_PI / 180.0) / H;
  }
  const double voxel = std::min({frame.volume.spacing.x, frame.volume.spacing.y, frame.volume.spacing.z});
  const double budget = frame.render.lod_pixel_ratio * pixel;
  int level = 0;
  for (int l = 1; l <= max_level; ++l)
    if (std::ldexp(voxel, l) <= budget) level = l;
  return level;
}

FrameSetup level_frame(const FrameSetup& frame, int level) {
  FrameSetup f = frame;
  if (level == 0) return f;
  f.volume.dims = level_dims(frame.volume.dims, level);
  f.volume.spacing *= std::ldexp(1.0, level);
  return f;
}

}  // namespace bc
