#pragma once
// A Vulkan buffer in host-visible, coherent memory, mapped for its whole life: the host writes
// inputs and reads results through data() with no staging copies (on lavapipe all memory is
// host memory anyway).
#include <cstddef>
#include <span>

#include <vulkan/vulkan_raii.hpp>

namespace bc {

class VulkanContext;

class HostBuffer {
 public:
  // Which host-visible memory to prefer: device-local for what shaders read (resizable BAR on
  // discrete GPUs), host-cached for what the host reads back.
  enum class Use { Upload, Readback };

  HostBuffer(const VulkanContext& context, vk::DeviceSize size, vk::BufferUsageFlags usage, Use use);

  vk::Buffer buffer() const { return *buffer_; }
  vk::DeviceSize size() const { return size_; }
  std::byte* data() const { return mapped_; }
  std::span<std::byte> bytes() const { return {mapped_, static_cast<std::size_t>(size_)}; }

 private:
  vk::DeviceSize size_;
  vk::raii::Buffer buffer_;
  vk::raii::DeviceMemory memory_;  // freeing it unmaps it
  std::byte* mapped_ = nullptr;
};

}  // namespace bc
