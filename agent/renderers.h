#pragma once
// Choosing a brick renderer by name, in one place for every program that assembles one (the
// agent, `render`, the study, the benchmarks): "cpu" is the CPU caster, "vulkan" the Vulkan
// compute caster on `device` ("" for the first device).
#include <memory>
#include <string>
#include <vector>

#include "host/render/brick_renderer.h"
#include "host/vulkan/vulkan_context.h"

namespace bc {

// The names make_brick_renderer takes.
const std::vector<std::string>& brick_renderer_names();

// `vulkan` is the context the caller shares with its compositor: created on `device` when
// null and needed, else reused. An unknown name throws bc::Error listing the known ones.
// threads: the CPU caster's (0: all cores).
std::unique_ptr<BrickRenderer> make_brick_renderer(const std::string& name, int threads,
                                                   std::shared_ptr<VulkanContext>& vulkan,
                                                   const std::string& device = {});

}  // namespace bc
