#include "agent/renderers.h"

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/vulkan/vulkan_brick_renderer.h"
#include "host/error.h"

namespace bc {

const std::vector<std::string>& brick_renderer_names() {
  static const std::vector<std::string> names = {"cpu", "vulkan"};
  return names;
}

std::unique_ptr<BrickRenderer> make_brick_renderer(const std::string& name, int threads,
                                                   std::shared_ptr<VulkanContext>& vulkan, const std::string& device) {
  if (name == "cpu") return std::make_unique<CpuBrickRenderer>(threads);
  if (name == "vulkan") {
    if (!vulkan) vulkan = VulkanContext::create(device);
    return make_vulkan_brick_renderer(vulkan);
  }
  std::string known;
  for (const std::string& n : brick_renderer_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown brick renderer \"" + name + "\" (known: " + known + ")");
}

}  // namespace bc
