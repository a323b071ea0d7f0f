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

  // More sets of this program's layout, from a pool of their own, freed together: several
  // dispatches with different resources recorded into one command buffer each need their own
  // (a set may not change once a recorded command uses it).
  struct SetBatch {
    vk::raii::DescriptorPool pool;
    vk::raii::DescriptorSets sets;  // after pool: freed before it
  };
  SetBatch allocate_sets(std::uint32_t count) const;
  // `range` bytes of `buffer` from `offset` (a multiple of minStorageBufferOffsetAlignment).
  void bind_buffer(vk::DescriptorSet set, std::uint32_t binding, vk::Buffer buffer, vk::DeviceSize offset = 0,
                   vk::DeviceSize range = VK_WHOLE_SIZE) const;
  void bind_image(vk::DescriptorSet set, std::uint32_t binding, vk::ImageView view, vk::Sampler sampler) const;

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
