#pragma once
// The Vulkan compositor: the accumulated image lives in a GPU buffer and each tile is
// composited under it by shaders/composite_tile.comp (contract §5), with CpuCompositor's results.
#include <memory>

#include "host/composite/compositor.h"

namespace bc {

class VulkanContext;

std::unique_ptr<Compositor> make_vulkan_compositor(std::shared_ptr<VulkanContext> context);

}  // namespace bc
