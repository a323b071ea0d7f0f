#pragma once
// A 3D image in device memory with a view and a clamp-to-edge sampler (linear for hardware
// trilinear filtering, nearest for texel fetches): the voxels of a brick. Its layout is tracked
// so the owner can write its barriers.
#include <array>
#include <cstdint>

#include <vulkan/vulkan_raii.hpp>

namespace bc {

class VulkanContext;

class SampledImage3D {
 public:
  // `storage`: also bindable as a storage image (read with imageLoad, in the General layout).
  SampledImage3D(const VulkanContext& context, vk::Format format, std::array<std::uint32_t, 3> extent,
                 vk::Filter filter, bool storage = false);

  vk::Image image() const { return *image_; }
  vk::ImageView view() const { return *view_; }
  vk::Sampler sampler() const { return *sampler_; }
  vk::Format format() const { return format_; }
  vk::Filter filter() const { return filter_; }
  const std::array<std::uint32_t, 3>& extent() const { return extent_; }

  // Records a barrier that moves the whole image to `layout` for the given stage and access.
  void transition(const vk::raii::CommandBuffer& commands, vk::ImageLayout layout, vk::PipelineStageFlags stage,
                  vk::AccessFlags access);

 private:
  vk::Format format_;
  vk::Filter filter_;
  std::array<std::uint32_t, 3> extent_;
  vk::raii::Image image_;
  vk::raii::DeviceMemory memory_;
  vk::raii::ImageView view_;
  vk::raii::Sampler sampler_;
  vk::ImageLayout layout_ = vk::ImageLayout::eUndefined;
  vk::PipelineStageFlags stage_ = vk::PipelineStageFlagBits::eTopOfPipe;
  vk::AccessFlags access_ = {};
};

}  // namespace bc
