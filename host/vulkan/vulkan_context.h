#pragma once
// One Vulkan device and its compute queue, shared by the brick renderer and the compositor.
// Every Vulkan object is held by a Vulkan-Hpp RAII handle, so nothing leaks on an exception.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include <vulkan/vulkan_raii.hpp>

namespace bc {

class VulkanContext {
 public:
  // Empty name: the first discrete GPU, else an integrated one, else a CPU device (lavapipe).
  // Otherwise the first device whose name contains `device_name`. Throws bc::Error when there is
  // no device, no match, or the device lacks what the shaders need (shaderFloat64).
  static std::shared_ptr<VulkanContext> create(const std::string& device_name = "");

  VulkanContext(const VulkanContext&) = delete;
  VulkanContext& operator=(const VulkanContext&) = delete;

  const std::string& device_name() const { return device_name_; }
  const vk::raii::PhysicalDevice& physical_device() const { return physical_device_; }
  const vk::raii::Device& device() const { return device_; }
  std::uint32_t queue_family() const { return queue_family_; }

  // Submits one recorded command buffer to the compute queue; `fence` signals its completion.
  // Safe from several threads (the queue is externally synchronised in Vulkan).
  void submit(const vk::raii::CommandBuffer& commands, const vk::raii::Fence& fence) const;

  // A memory type allowed by `type_bits` with every `required` property, preferring one that
  // also has the `preferred` ones. Throws bc::Error when none fits.
  std::uint32_t memory_type(std::uint32_t type_bits, vk::MemoryPropertyFlags required,
                            vk::MemoryPropertyFlags preferred = {}) const;

  // Whether optimal-tiling images of `format` can be sampled with a linear filter.
  bool supports_linear_filter(vk::Format format) const;

 private:
  explicit VulkanContext(const std::string& device_name);

  vk::raii::Context context_;
  vk::raii::Instance instance_;
  vk::raii::PhysicalDevice physical_device_;
  std::string device_name_;
  std::uint32_t queue_family_;
  vk::raii::Device device_;
  vk::raii::Queue queue_;
  vk::PhysicalDeviceMemoryProperties memory_;
  mutable std::mutex queue_mutex_;
};

}  // namespace bc
