#pragma once
// contract §5: how many grid-point layers beyond its own a..a+b a brick reads on each side. The one
// place that decides it: the local frame, the agents (shared and inline bricks) and the manager
// (inline bricks) all ask here, through FrameSetup::ghost.
#include <algorithm>
#include <cmath>

#include "host/scene/scene.h"

namespace bc {

// G = 1 with gradient shading (central differences, §10), ceil(step) with pre-integration (the
// previous sample p_{k-1} lies up to `step` voxels outside the brick, §11), the larger when
// both, else 0. BrickGrid::points clips the layers to the grid.
inline int ghost_layers(const ShadingSettings& shading, const RenderSettings& render) {
  int g = 0;
  if (shading.enabled) g = 1;
  if (render.preintegrated) g = std::max(g, static_cast<int>(std::ceil(render.step)));
  return g;
}

}  // namespace bc
