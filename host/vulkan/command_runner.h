#pragma once
// One-shot command submission: record, submit to the context's compute queue, wait on a fence.
// Each owner (renderer, compositor) has its own, since command pools are single-threaded.
#include <functional>

#include <vulkan/vulkan_raii.hpp>

namespace bc {

class VulkanContext;

class CommandRunner {
 public:
  explicit CommandRunner(const VulkanContext& context);

  // Records commands with `record`, submits them and blocks until the device has run them.
  void run(const std::function<void(const vk::raii::CommandBuffer&)>& record);

 private:
  const VulkanContext& context_;
  vk::raii::CommandPool pool_;
  vk::raii::CommandBuffer commands_;
  vk::raii::Fence fence_;
};

}  // namespace bc
