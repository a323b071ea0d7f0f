#pragma once
// Everything a brick renderer needs for one frame, fixed for the whole frame: the volume's
// geometry, the window, the transfer function, the sampling settings and the camera. Built
// once from a scene and a volume; the same object feeds the reference, CPU and Vulkan renderers.
#include "host/scene/camera.h"
#include "host/scene/scene.h"
#include "host/volume/volume_info.h"

namespace bc {

struct FrameSetup {
  VolumeInfo volume;
  ValueRange window;  // [lo, hi] of SPEC §1 (the scene's, or the volume's default)
  TransferFunction transfer_function;
  RenderSettings render;
  ShadingSettings shading;
  ImageSpec image;
  RayGenerator rays;
  double dt = 0;                // world units between samples: step * min(spacing) (SPEC §4)
  double opacity_exponent = 1;  // dt / d_ref (SPEC §2)
  int ghost = 0;                // grid-point layers a brick reads beyond its own (SPEC §5, ghost_layers.h)

  FrameSetup(const Scene& scene, const VolumeInfo& info, ValueRange default_window);
};

}  // namespace bc
