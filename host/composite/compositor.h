#pragma once
// Accumulates tiles front to back into one image (contract §5): C = C + (1 - A) C_tile,
// A = A + (1 - A) A_tile. Callers composite only combinable bricks (contract §6); the compositor
// itself does not order. Implementations: CPU (cpu_compositor.h) and Vulkan.
#include <span>
#include <string>

#include "host/render/image.h"
#include "host/render/tile.h"

namespace bc {

class Compositor {
 public:
  virtual ~Compositor() = default;
  // Starts a new frame: every pixel transparent (C = 0, A = 0).
  virtual void begin(int width, int height) = 0;
  virtual void composite(const TileView& tile) = 0;
  // The accumulated alpha over `rect`, row-major: what a brick's rays start from when it is
  // rendered after everything in front of it has been composited (contract §4).
  virtual void read_alpha(const TileRect& rect, std::span<float> alpha) = 0;
  // The accumulated premultiplied image, before the background.
  virtual Image finish() = 0;
  virtual std::string name() const = 0;
};

}  // namespace bc
