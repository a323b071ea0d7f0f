#include "host/vulkan/sampled_image_3d.h"

#include "host/vulkan/vulkan_context.h"

namespace bc {

namespace {

vk::raii::Image make_image(const VulkanContext& context, vk::Format format, std::array<std::uint32_t, 3> e,
                           bool storage) {
  vk::ImageUsageFlags usage = vk::ImageUsageFlagBits::eSampled | vk::ImageUsageFlagBits::eTransferDst;
  if (storage) usage |= vk::ImageUsageFlagBits::eStorage;
  const vk::ImageCreateInfo info({}, vk::ImageType::e3D, format, vk::Extent3D(e[0], e[1], e[2]), 1, 1,
                                 vk::SampleCountFlagBits::e1, vk::ImageTiling::eOptimal, usage,
                                 vk::SharingMode::eExclusive, {}, vk::ImageLayout::eUndefined);
  return vk::raii::Image(context.device(), info);
}

vk::raii::DeviceMemory allocate(const VulkanContext& context, const vk::raii::Image& image) {
  const vk::MemoryRequirements req = image.getMemoryRequirements();
  const std::uint32_t type = context.memory_type(req.memoryTypeBits, {}, vk::MemoryPropertyFlagBits::eDeviceLocal);
  return vk::raii::DeviceMemory(context.device(), vk::MemoryAllocateInfo(req.size, type));
}

vk::raii::ImageView make_view(const VulkanContext& context, const vk::raii::Image& image, vk::Format format) {
  const vk::ImageViewCreateInfo info({}, *image, vk::ImageViewType::e3D, format, {},
                                     vk::ImageSubresourceRange(vk::ImageAspectFlagBits::eColor, 0, 1, 0, 1));
  return vk::raii::ImageView(context.device(), info);
}

vk::raii::Sampler make_sampler(const VulkanContext& context, vk::Filter filter) {
  const auto clamp = vk::SamplerAddressMode::eClampToEdge;
  const vk::SamplerCreateInfo info({}, filter, filter, vk::SamplerMipmapMode::eNearest, clamp, clamp, clamp);
  return vk::raii::Sampler(context.device(), info);
}

}  // namespace

SampledImage3D::SampledImage3D(const VulkanContext& context, vk::Format format, std::array<std::uint32_t, 3> extent,
                               vk::Filter filter, bool storage)
    : format_(format),
      filter_(filter),
      extent_(extent),
      image_(make_image(context, format, extent, storage)),
      memory_(allocate(context, image_)),
      view_((image_.bindMemory(*memory_, 0), make_view(context, image_, format))),
      sampler_(make_sampler(context, filter)) {}

void SampledImage3D::transition(const vk::raii::CommandBuffer& commands, vk::ImageLayout layout,
                                vk::PipelineStageFlags stage, vk::AccessFlags access) {
  const vk::ImageMemoryBarrier barrier(access_, access, layout_, layout, VK_QUEUE_FAMILY_IGNORED,
                                       VK_QUEUE_FAMILY_IGNORED, *image_,
                                       vk::ImageSubresourceRange(vk::ImageAspectFlagBits::eColor, 0, 1, 0, 1));
  commands.pipelineBarrier(stage_, stage, {}, nullptr, nullptr, barrier);
  layout_ = layout;
  stage_ = stage;
  access_ = access;
}

}  // namespace bc
