#include "host/render/frame_setup.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "host/error.h"
#include "host/render/ghost_layers.h"

namespace bc {

FrameSetup::FrameSetup(const Scene& scene, const VolumeInfo& info, ValueRange default_window)
    : volume(info),
      window(scene.window ? ValueRange{(*scene.window)[0], (*scene.window)[1]} : default_window),
      transfer_function(scene.transfer_function),
      render(scene.render),
      shading(scene.shading),
      image(scene.image),
      rays(scene.camera, scene.image.width, scene.image.height) {
  const double min_spacing = std::min({info.spacing.x, info.spacing.y, info.spacing.z});
  dt = render.step * min_spacing;
  opacity_exponent = dt / (render.reference_distance * min_spacing);
  ghost = ghost_layers(shading, render);
  check_frame_work(*this);
}

void check_frame_work(const FrameSetup& f) {
  // Before any work: a scene whose figures are absurd is refused with them, not run for days.
  const VolumeInfo& v = f.volume;
  double diagonal = 0;
  for (int a = 0; a < 3; ++a) {
    const double extent = double(v.dims[a] - 1) * v.spacing[a];
    diagonal += extent * extent;
  }
  diagonal = std::sqrt(diagonal);
  const double per_ray = diagonal / f.dt;
  if (!(per_ray <= kMaxSamplesPerRay))
    throw Error("render.step = " + std::to_string(f.render.step) + ": up to " + std::to_string(per_ray) +
                " samples per ray across the volume (at most " + std::to_string(kMaxSamplesPerRay) +
                "); raise the step");
  const double pixels = double(f.image.width) * double(f.image.height);
  if (pixels > double(kMaxImagePixels))
    throw Error("image: " + std::to_string(f.image.width) + " x " + std::to_string(f.image.height) + " = " +
                std::to_string(std::int64_t(pixels)) + " pixels (at most " + std::to_string(kMaxImagePixels) + ")");
  double bricks = 1;
  for (int a = 0; a < 3; ++a) bricks *= std::ceil(double(v.dims[a] - 1) / double(f.render.brick_size));
  if (bricks > double(kMaxBricks))
    throw Error("render.brick_size = " + std::to_string(f.render.brick_size) + ": " +
                std::to_string(std::int64_t(bricks)) + " bricks (at most " + std::to_string(kMaxBricks) +
                "); raise the brick size");
}

}  // namespace bc
