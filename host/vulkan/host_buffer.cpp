#include "host/vulkan/host_buffer.h"

#include "host/vulkan/vulkan_context.h"

namespace bc {

namespace {

vk::raii::DeviceMemory allocate(const VulkanContext& context, const vk::raii::Buffer& buffer, HostBuffer::Use use) {
  const vk::MemoryRequirements req = buffer.getMemoryRequirements();
  const vk::MemoryPropertyFlags required =
      vk::MemoryPropertyFlagBits::eHostVisible | vk::MemoryPropertyFlagBits::eHostCoherent;
  const vk::MemoryPropertyFlags preferred = use == HostBuffer::Use::Upload ? vk::MemoryPropertyFlagBits::eDeviceLocal
                                                                           : vk::MemoryPropertyFlagBits::eHostCached;
  return vk::raii::DeviceMemory(
      context.device(), vk::MemoryAllocateInfo(req.size, context.memory_type(req.memoryTypeBits, required, preferred)));
}

}  // namespace

HostBuffer::HostBuffer(const VulkanContext& context, vk::DeviceSize size, vk::BufferUsageFlags usage, Use use)
    : size_(size),
      buffer_(context.device(), vk::BufferCreateInfo({}, size, usage, vk::SharingMode::eExclusive)),
      memory_(allocate(context, buffer_, use)) {
  buffer_.bindMemory(*memory_, 0);
  mapped_ = static_cast<std::byte*>(memory_.mapMemory(0, VK_WHOLE_SIZE));
}

}  // namespace bc
