#pragma once
// Everything a brick renderer needs for one frame, fixed for the whole frame: the volume's
// geometry, the window, the transfer function, the sampling settings and the camera. Built
// once from a scene and a volume; the same object feeds the reference, CPU and Vulkan renderers.
#include "host/render/grid_ray.h"
#include "host/scene/camera.h"
#include "host/scene/scene.h"
#include "host/volume/volume_info.h"

namespace bc {

struct FrameSetup {
  VolumeInfo volume;
  ValueRange window;  // [lo, hi] of contract §1 (the scene's, or the volume's default)
  TransferFunction transfer_function;
  RenderSettings render;
  ShadingSettings shading;
  ImageSpec image;
  RayGenerator rays;
  double dt = 0;                // world units between samples: step * min(spacing) (contract §4)
  double opacity_exponent = 1;  // dt / d_ref (contract §2)
  int ghost = 0;                // grid-point layers a brick reads beyond its own (contract §5, ghost_layers.h)

  // Throws bc::Error (check_frame_work) when the frame's work is absurd.
  FrameSetup(const Scene& scene, const VolumeInfo& info, ValueRange default_window);

  // The ray of pixel (x, y) of the full image in grid units, with its contract §12 jitter when
  // render.jitter is on: every renderer and every count of samples takes its rays from here.
  GridRay grid_ray(int x, int y) const {
    const double j = render.jitter ? sampling::jitter(std::uint64_t(x), std::uint64_t(y), std::uint64_t(image.width),
                                                      render.jitter_seed)
                                   : 0.0;
    return to_grid(rays.ray(x, y), volume, j);
  }
};

// What one frame may ask for. Samples per ray: 4096^3 at step 1/64 stays below; bricks: the
// scheduler's ids are 32-bit and the manager keeps a few words per brick; pixels: 16384^2, so a
// job's alpha frame (4 bytes a pixel) stays within an agent's 1 GiB message limit.
constexpr double kMaxSamplesPerRay = 1e6;
constexpr std::int64_t kMaxBricks = std::int64_t(1) << 22;
constexpr std::int64_t kMaxImagePixels = std::int64_t(1) << 28;
void check_frame_work(const FrameSetup& frame);

}  // namespace bc
