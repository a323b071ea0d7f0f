#include "host/vulkan/vulkan_compositor.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <optional>
#include <stdexcept>

#include "host/error.h"
#include "host/vulkan/command_runner.h"
#include "host/vulkan/compute_program.h"
#include "host/vulkan/host_buffer.h"
#include "host/vulkan/shader_numbers.h"
#include "host/vulkan/vulkan_context.h"
#include "host/vulkan/vulkan_frame.h"
#include "shaders/embedded_spirv.h"

namespace bc {

namespace {

enum Binding : std::uint32_t { kImage = shader::kCompositeBindingImage, kTile = shader::kCompositeBindingTile };
constexpr std::array<vk::DescriptorType, shader::kCompositeBindingCount> kBindingTypes = {
    vk::DescriptorType::eStorageBuffer, vk::DescriptorType::eStorageBuffer};

using JobConstants = shader::CompositeJob;

constexpr auto kStorage = vk::BufferUsageFlagBits::eStorageBuffer;

class VulkanCompositor final : public Compositor, public VulkanFrameCompositor {
 public:
  explicit VulkanCompositor(std::shared_ptr<VulkanContext> context)
      : context_(std::move(context)),
        commands_(*context_),
        program_(*context_, shaders::composite_tile(), kBindingTypes, sizeof(JobConstants)) {}

  std::string name() const override { return "vulkan"; }

  void begin(int width, int height) override {
    width_ = width;
    height_ = height;
    const std::size_t bytes = std::max<std::size_t>(16, std::size_t(width) * height * 16);
    grow(image_, kImage, bytes, HostBuffer::Use::Readback);
    std::memset(image_->data(), 0, bytes);
  }

  void composite(const TileView& tile) override {
    if (!image_) throw Error("VulkanCompositor: composite() before begin()");
    const TileRect& r = tile.rect;
    if (r.x < 0 || r.y < 0 || r.x + r.width > width_ || r.y + r.height > height_)
      throw std::invalid_argument("VulkanCompositor: tile outside the image");
    if (r.empty()) return;
    const std::size_t bytes = static_cast<std::size_t>(r.pixel_count()) * bytes_per_pixel(tile.format);
    if (tile.pixels.size() != bytes) throw std::invalid_argument("VulkanCompositor: tile size does not match its rect");
    grow(tile_, kTile, bytes, HostBuffer::Use::Upload);
    std::memcpy(tile_->data(), tile.pixels.data(), bytes);
    commands_.run([&](const vk::raii::CommandBuffer& cmd) {
      record_dispatch(cmd, r, tile.format);
      const vk::MemoryBarrier to_host(vk::AccessFlagBits::eShaderWrite, vk::AccessFlagBits::eHostRead);
      cmd.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eHost, {}, to_host,
                          nullptr, nullptr);
    });
  }

  const VulkanContext& vulkan_context() const override { return *context_; }
  vk::Buffer accumulated() const override {
    if (!image_) throw Error("VulkanCompositor: accumulated() before begin()");
    return image_->buffer();
  }
  int image_width() const override { return width_; }

  // The image buffer is host-visible and coherent, and every composite() waits for the device,
  // so reading it is reading the result.
  void read_alpha(const TileRect& r, std::span<float> alpha) override {
    if (!image_) throw Error("VulkanCompositor: read_alpha() before begin()");
    const float* px = reinterpret_cast<const float*>(image_->data());
    for (int y = 0; y < r.height; ++y)
      for (int x = 0; x < r.width; ++x)
        alpha[std::size_t(y) * r.width + x] = px[(std::size_t(r.y + y) * width_ + (r.x + x)) * 4 + 3];
  }

  Image finish() override {
    if (!image_) throw Error("VulkanCompositor: finish() before begin()");
    Image out(width_, height_);
    std::memcpy(out.rgba.data(), image_->data(), out.rgba.size() * sizeof(float));
    return out;
  }

 private:
  void grow(std::optional<HostBuffer>& buffer, Binding binding, std::size_t bytes, HostBuffer::Use use) {
    if (buffer && buffer->size() >= bytes) return;
    buffer.reset();
    buffer.emplace(*context_, std::max<std::size_t>(bytes, 256), kStorage, use);
    program_.bind_buffer(binding, buffer->buffer());
  }

  void record_dispatch(const vk::raii::CommandBuffer& cmd, const TileRect& r, TileFormat format) {
    const JobConstants jc{{r.x, r.y, r.width, r.height}, width_};
    const vk::raii::Pipeline& pipeline = program_.pipeline({shader_number(format)});
    cmd.bindPipeline(vk::PipelineBindPoint::eCompute, *pipeline);
    cmd.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *program_.layout(), 0, program_.descriptor_set(), nullptr);
    cmd.pushConstants<JobConstants>(*program_.layout(), vk::ShaderStageFlagBits::eCompute, 0, jc);
    cmd.dispatch(static_cast<std::uint32_t>((r.width + 7) / 8), static_cast<std::uint32_t>((r.height + 7) / 8), 1);
  }

  std::shared_ptr<VulkanContext> context_;  // first: outlives every object below
  CommandRunner commands_;
  ComputeProgram program_;
  std::optional<HostBuffer> image_, tile_;
  int width_ = 0, height_ = 0;
};

}  // namespace

std::unique_ptr<Compositor> make_vulkan_compositor(std::shared_ptr<VulkanContext> context) {
  if (!context) throw Error("make_vulkan_compositor: no Vulkan context");
  return std::make_unique<VulkanCompositor>(std::move(context));
}

}  // namespace bc
