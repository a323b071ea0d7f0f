#pragma once
// A compute shader from embedded SPIR-V with its resource layout (one descriptor set, one
// push-constant block) and its pipelines, one per set of specialisation constants, each
// created the first time it is asked for and kept.
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include <vulkan/vulkan_raii.hpp>

namespace bc {

class VulkanContext;

class ComputeProgram {
 public:
  // bindings[i] is the descriptor type of binding i of set 0.
  ComputeProgram(const VulkanContext& context, std::span<const std::uint32_t> spirv,
                 std::span<const vk::DescriptorType> bindings, std::uint32_t push_constant_bytes);

  // The pipeline whose specialisation constant i (constant_id = i) is constants[i]. Asking for
  // a new one when kMaxPipelines are kept drops them all (and the references to them).
  static constexpr std::size_t kMaxPipelines = 32;
  const vk::raii::Pipeline& pipeline(const std::vector<std::int32_t>& constants);
  const vk::raii::PipelineLayout& layout() const { return layout_; }
  vk::DescriptorSet descriptor_set() const { return *set_; }

  // Points a binding at a resource. Only while no submitted work uses the set.
  void bind_buffer(std::uint32_t binding, vk::Buffer buffer);
  void bind_image(std::uint32_t binding, vk::ImageView view, vk::Sampler sampler);

 private:
  const VulkanContext& context_;
  std::vector<vk::DescriptorType> types_;
  vk::raii::ShaderModule module_;
  vk::raii::DescriptorSetLayout set_layout_;
  vk::raii::PipelineLayout layout_;
  vk::raii::DescriptorPool pool_;
  vk::raii::DescriptorSet set_;
  std::map<std::vector<std::int32_t>, vk::raii::Pipeline> pipelines_;
};

}  // namespace bc
