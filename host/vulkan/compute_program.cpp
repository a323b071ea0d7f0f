#include "host/vulkan/compute_program.h"

#include "host/vulkan/vulkan_context.h"

namespace bc {

namespace {

vk::raii::DescriptorSetLayout make_set_layout(const vk::raii::Device& device,
                                              std::span<const vk::DescriptorType> types) {
  std::vector<vk::DescriptorSetLayoutBinding> bindings;
  for (std::uint32_t i = 0; i < types.size(); ++i)
    bindings.emplace_back(i, types[i], 1, vk::ShaderStageFlagBits::eCompute);
  return vk::raii::DescriptorSetLayout(device, vk::DescriptorSetLayoutCreateInfo({}, bindings));
}

vk::raii::PipelineLayout make_layout(const vk::raii::Device& device, const vk::raii::DescriptorSetLayout& set,
                                     std::uint32_t push_bytes) {
  const vk::DescriptorSetLayout sets[] = {*set};
  const vk::PushConstantRange push(vk::ShaderStageFlagBits::eCompute, 0, push_bytes);
  vk::PipelineLayoutCreateInfo info({}, sets);
  if (push_bytes) info.setPushConstantRanges(push);
  return vk::raii::PipelineLayout(device, info);
}

vk::raii::DescriptorPool make_pool(const vk::raii::Device& device, std::span<const vk::DescriptorType> types,
                                   std::uint32_t sets = 1) {
  std::vector<vk::DescriptorPoolSize> sizes;
  for (const auto t : types) sizes.emplace_back(t, sets);
  return vk::raii::DescriptorPool(
      device, vk::DescriptorPoolCreateInfo(vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet, sets, sizes));
}

vk::raii::DescriptorSet make_set(const vk::raii::Device& device, const vk::raii::DescriptorPool& pool,
                                 const vk::raii::DescriptorSetLayout& layout) {
  const vk::DescriptorSetLayout layouts[] = {*layout};
  vk::raii::DescriptorSets sets(device, vk::DescriptorSetAllocateInfo(*pool, layouts));
  return std::move(sets.front());
}

}  // namespace

ComputeProgram::ComputeProgram(const VulkanContext& context, std::span<const std::uint32_t> spirv,
                               std::span<const vk::DescriptorType> bindings, std::uint32_t push_constant_bytes)
    : context_(context),
      types_(bindings.begin(), bindings.end()),
      module_(context.device(), vk::ShaderModuleCreateInfo({}, spirv.size_bytes(), spirv.data())),
      set_layout_(make_set_layout(context.device(), bindings)),
      layout_(make_layout(context.device(), set_layout_, push_constant_bytes)),
      pool_(make_pool(context.device(), bindings)),
      set_(make_set(context.device(), pool_, set_layout_)) {}

const vk::raii::Pipeline& ComputeProgram::pipeline(const std::vector<std::int32_t>& constants) {
  if (const auto it = pipelines_.find(constants); it != pipelines_.end()) return it->second;
  // Constants may hold data that changes between frames (a transfer function): keep a bounded
  // number. Callers ask for a pipeline only while none of theirs is in flight.
  if (pipelines_.size() >= kMaxPipelines) pipelines_.clear();
  std::vector<vk::SpecializationMapEntry> entries;
  for (std::uint32_t i = 0; i < constants.size(); ++i)
    entries.emplace_back(i, static_cast<std::uint32_t>(i * sizeof(std::int32_t)), sizeof(std::int32_t));
  const vk::SpecializationInfo spec(entries, vk::ArrayProxyNoTemporaries<const std::int32_t>(constants));
  const vk::PipelineShaderStageCreateInfo stage({}, vk::ShaderStageFlagBits::eCompute, *module_, "main", &spec);
  vk::raii::Pipeline p(context_.device(), nullptr, vk::ComputePipelineCreateInfo({}, stage, *layout_));
  return pipelines_.emplace(constants, std::move(p)).first->second;
}

ComputeProgram::SetBatch ComputeProgram::allocate_sets(std::uint32_t count) const {
  vk::raii::DescriptorPool pool = make_pool(context_.device(), types_, count);
  const std::vector<vk::DescriptorSetLayout> layouts(count, *set_layout_);
  vk::raii::DescriptorSets sets(context_.device(), vk::DescriptorSetAllocateInfo(*pool, layouts));
  return SetBatch{std::move(pool), std::move(sets)};
}

void ComputeProgram::bind_buffer(std::uint32_t binding, vk::Buffer buffer) { bind_buffer(*set_, binding, buffer); }

void ComputeProgram::bind_image(std::uint32_t binding, vk::ImageView view, vk::Sampler sampler) {
  bind_image(*set_, binding, view, sampler);
}

void ComputeProgram::bind_buffer(vk::DescriptorSet set, std::uint32_t binding, vk::Buffer buffer, vk::DeviceSize offset,
                                 vk::DeviceSize range) const {
  const vk::DescriptorBufferInfo info(buffer, offset, range);
  const vk::WriteDescriptorSet write(set, binding, 0, types_.at(binding), nullptr, info);
  context_.device().updateDescriptorSets(write, nullptr);
}

void ComputeProgram::bind_image(vk::DescriptorSet set, std::uint32_t binding, vk::ImageView view,
                                vk::Sampler sampler) const {
  // Storage images are read in the General layout, sampled ones in ShaderReadOnlyOptimal.
  const vk::ImageLayout layout = types_.at(binding) == vk::DescriptorType::eStorageImage
                                     ? vk::ImageLayout::eGeneral
                                     : vk::ImageLayout::eShaderReadOnlyOptimal;
  const vk::DescriptorImageInfo info(sampler, view, layout);
  const vk::WriteDescriptorSet write(set, binding, 0, types_.at(binding), info);
  context_.device().updateDescriptorSets(write, nullptr);
}

}  // namespace bc
