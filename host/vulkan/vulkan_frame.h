#pragma once
// The whole-frame fast path: when the brick renderer and the compositor are both Vulkan on one
// VulkanContext, render_local_frame records every brick's render dispatch into one command
// buffer, with one submit and one wait, instead of ~2 round trips a brick. Each render reads
// the alpha in front of its brick straight from the compositor's accumulated image on the
// device and composites its pixels into it (as composite_tile.comp would the tile, through
// tile_encoding.glsl's bc_tile_round_trip and bc_composite_under): no tile is written.
#include <cstdint>
#include <span>

#include <vulkan/vulkan_raii.hpp>

#include "host/render/brick_renderer.h"

namespace bc {

class VulkanContext;

// What the Vulkan compositor offers the fast path (its Compositor interface still does the
// rest: begin() before, finish() after).
class VulkanFrameCompositor {
 public:
  virtual ~VulkanFrameCompositor() = default;
  virtual const VulkanContext& vulkan_context() const = 0;
  // The accumulated image of begin(): premultiplied rgba32f, row-major, `image_width()` wide.
  virtual vk::Buffer accumulated() const = 0;
  virtual int image_width() const = 0;
};

struct VulkanFrameBrick {
  const BrickData* data;
  BrickJob job;  // alpha_in unused: the alpha is read from the compositor's image
};

// The samples a whole frame took, and (contract §7.3) skipped in empty macrocells.
struct VulkanFrameSamples {
  std::uint64_t taken = 0, skipped = 0;
};

// What the Vulkan brick renderer offers the fast path.
class VulkanFrameRenderer {
 public:
  virtual ~VulkanFrameRenderer() = default;
  virtual const VulkanContext& vulkan_context() const = 0;
  // Renders and composites `bricks` in their order (each after everything in front of it) into
  // `compositor`'s image, in one submission, after begin_frame(); waits for it and returns the
  // samples taken and skipped. `alpha_in`: rays start from the accumulated alpha (contract §4), as
  // a BrickJob's alpha_in would give them.
  virtual VulkanFrameSamples render_frame(std::span<const VulkanFrameBrick> bricks, VulkanFrameCompositor& compositor,
                                          bool alpha_in) = 0;
};

}  // namespace bc
