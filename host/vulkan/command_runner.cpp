#include "host/vulkan/command_runner.h"

#include <cstdint>
#include <limits>

#include "host/vulkan/vulkan_context.h"

namespace bc {

namespace {

vk::raii::CommandBuffer first_buffer(const vk::raii::Device& device, const vk::raii::CommandPool& pool) {
  vk::raii::CommandBuffers buffers(device, vk::CommandBufferAllocateInfo(*pool, vk::CommandBufferLevel::ePrimary, 1));
  return std::move(buffers.front());
}

}  // namespace

CommandRunner::CommandRunner(const VulkanContext& context)
    : context_(context),
      pool_(context.device(),
            vk::CommandPoolCreateInfo(vk::CommandPoolCreateFlagBits::eResetCommandBuffer, context.queue_family())),
      commands_(first_buffer(context.device(), pool_)),
      fence_(context.device(), vk::FenceCreateInfo()) {}

void CommandRunner::run(const std::function<void(const vk::raii::CommandBuffer&)>& record) {
  commands_.reset();
  commands_.begin(vk::CommandBufferBeginInfo(vk::CommandBufferUsageFlagBits::eOneTimeSubmit));
  record(commands_);
  commands_.end();
  context_.device().resetFences(*fence_);
  context_.submit(commands_, fence_);
  const vk::Result r = context_.device().waitForFences(*fence_, VK_TRUE, std::numeric_limits<std::uint64_t>::max());
  if (r != vk::Result::eSuccess) throw vk::SystemError(vk::make_error_code(r), "waitForFences");
}

}  // namespace bc
