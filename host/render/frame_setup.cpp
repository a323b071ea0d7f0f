#include "host/render/frame_setup.h"

#include <algorithm>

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
}

}  // namespace bc
