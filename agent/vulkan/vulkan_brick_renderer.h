#pragma once
// The Vulkan brick caster: one compute dispatch of shaders/render_brick.comp renders one
// brick's tile, taking exactly the CPU caster's samples (contract §4). Runs on lavapipe and GPUs.
#include <memory>

#include "host/render/brick_renderer.h"

namespace bc {

class VulkanContext;

struct VulkanBrickRendererOptions {
  // Interleave the tile's 8x8 workgroups over the dispatch so both halves of it (lavapipe's
  // two threads) get equal work; off only to measure what it gains.
  bool balance_workgroups = true;
};

std::unique_ptr<BrickRenderer> make_vulkan_brick_renderer(std::shared_ptr<VulkanContext> context,
                                                          VulkanBrickRendererOptions options = {});

}  // namespace bc
