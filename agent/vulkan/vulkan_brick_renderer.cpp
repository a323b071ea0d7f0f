#include "agent/vulkan/vulkan_brick_renderer.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <vector>

#include "agent/vulkan/cell_texels.h"
#include "agent/vulkan/gradient_texels.h"
#include "host/error.h"
#include "host/render/brick_lod.h"
#include "host/render/macrocells.h"
#include "host/render/preintegration_table.h"
#include "host/render/tf_segments.h"
#include "host/vulkan/command_runner.h"
#include "host/vulkan/compute_program.h"
#include "host/vulkan/host_buffer.h"
#include "host/vulkan/sampled_image_3d.h"
#include "host/vulkan/shader_numbers.h"
#include "host/vulkan/vulkan_context.h"
#include "host/vulkan/vulkan_frame.h"
#include "shaders/embedded_spirv.h"
#include "shaders/shader_interface.h"

namespace bc {

namespace {

// The shader's bindings (render_brick.comp, set 0), in binding order.
enum Binding : std::uint32_t {
  kFrame = shader::kBrickBindingFrame,
  kAlphaIn = shader::kBrickBindingAlphaIn,
  kTileOut = shader::kBrickBindingTileOut,
  kCounts = shader::kBrickBindingCounts,
  kTf = shader::kBrickBindingTf,
  kFilteredVoxels = shader::kBrickBindingFilteredVoxels,
  kCells16 = shader::kBrickBindingCells16,
  kCells32 = shader::kBrickBindingCells32,
  kGradients = shader::kBrickBindingGradients,
  kTable = shader::kBrickBindingTable,
  kMacrocells = shader::kBrickBindingMacrocells,
  kBindingCount = shader::kBrickBindingCount
};
constexpr std::array<vk::DescriptorType, kBindingCount> kBindingTypes = {
    vk::DescriptorType::eUniformBuffer, vk::DescriptorType::eStorageBuffer, vk::DescriptorType::eStorageBuffer,
    vk::DescriptorType::eStorageBuffer, vk::DescriptorType::eUniformBuffer, vk::DescriptorType::eCombinedImageSampler,
    vk::DescriptorType::eStorageImage,  vk::DescriptorType::eStorageImage,  vk::DescriptorType::eStorageImage,
    vk::DescriptorType::eStorageImage,  vk::DescriptorType::eStorageBuffer};

constexpr std::size_t kTfCapacity = shader::kTfCapacity;
constexpr std::size_t kTfSegments = kTfCapacity + 1;
constexpr std::size_t kTfUnrolled = shader::kTfUnrolled;               // up to this many points, constants
constexpr std::size_t kTfBytes = 3 * kTfSegments * 4 * sizeof(float);  // std140 block `Tf`

using FrameUniforms = shader::BrickFrame;
using JobConstants = shader::BrickJob;
constexpr std::size_t kCountBytes = 2 * sizeof(std::uint32_t);  // per pixel: samples taken, skipped

// The image format whose filtered value, scaled back, is the voxel value (trilinear-hw).
// SNORM maps -32768 to -1 like -32767: the one value the fast option cannot tell apart.
vk::Format filtered_format(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8:
      return vk::Format::eR8Unorm;
    case VoxelType::UInt16:
      return vk::Format::eR16Unorm;
    case VoxelType::Int16:
      return vk::Format::eR16Snorm;
    case VoxelType::Float32:
      break;
  }
  return vk::Format::eR32Sfloat;
}

// render_brick.comp's kAlphaMode: the exact shortcuts of sampling::corrected_alpha.
std::int32_t alpha_mode(double exponent) {
  const float e = float(exponent);  // compared in float, as the CPU caster does
  return e == 1.0f ? shader::kAlphaExponentOne : e == 0.5f ? shader::kAlphaExponentHalf : shader::kAlphaExponentAny;
}

// Which image binding of the shader reads a format: the cell texels (cell_texels.h) are storage
// images, the filtered voxels of trilinear-hw a sampled one.
Binding image_binding(vk::Format f) {
  return f == vk::Format::eR16G16B16A16Uint   ? kCells16
         : f == vk::Format::eR32G32B32A32Uint ? kCells32
                                              : kFilteredVoxels;
}
bool is_storage(vk::Format f) { return image_binding(f) != kFilteredVoxels; }
vk::ImageLayout read_layout(vk::Format f) {
  return is_storage(f) ? vk::ImageLayout::eGeneral : vk::ImageLayout::eShaderReadOnlyOptimal;
}

void put3(double dst[4], const glm::dvec3& v) { dst[0] = v.x, dst[1] = v.y, dst[2] = v.z, dst[3] = 0; }

std::int32_t to_i32(std::int64_t v, const char* what) {
  if (v < std::numeric_limits<std::int32_t>::min() || v > std::numeric_limits<std::int32_t>::max())
    throw Error(std::string("vulkan renderer: ") + what + " does not fit the shader's 32-bit indices");
  return static_cast<std::int32_t>(v);
}

constexpr auto kStorage = vk::BufferUsageFlagBits::eStorageBuffer;

// Device bytes of brick images kept between frames (least recently used go first). Packing a
// brick's cell texels and copying them in cost ~0.5 ms a brick, a third of a frame when the
// shader itself is fast; a resident brick costs one memcmp of its voxels.
constexpr std::size_t kResidentBytes = std::size_t(512) << 20;

// A brick's image as it stays on the device, with what it was made from: it is reused only for
// a brick with the same box, type and voxels (compared byte for byte, so a new volume whose
// bricks land at the same index never reads stale texels), and, for trilinear-hw on float32,
// the same window (its infinities were replaced by the window's ends).
struct ResidentBrick {
  GridBox points;
  VoxelType type;
  std::vector<std::byte> voxels;
  float lo, hi;
  std::size_t bytes;
  std::uint64_t last_use;
  SampledImage3D image;
  // contract §10 shading: the gradients of its points (gradient_texels.h), made on the first
  // shaded frame and kept while the spacing and window they were made for stay.
  std::optional<SampledImage3D> gradients;
  glm::dvec3 gradient_spacing{0};
  float gradient_lo = 0, gradient_hi = 0;

  bool holds(const BrickData& b, float window_lo, float window_hi) const {
    return b.points == points && b.type == type && b.voxels.size() == voxels.size() && window_lo == lo &&
           window_hi == hi && std::memcmp(b.voxels.data(), voxels.data(), voxels.size()) == 0;
  }
};

class VulkanBrickRenderer final : public BrickRenderer, public VulkanFrameRenderer {
 public:
  VulkanBrickRenderer(std::shared_ptr<VulkanContext> context, VulkanBrickRendererOptions options)
      : context_(std::move(context)),
        options_(options),
        commands_(*context_),
        program_(*context_, shaders::render_brick(), kBindingTypes, sizeof(JobConstants)),
        frame_buffer_(*context_, sizeof(FrameUniforms), vk::BufferUsageFlagBits::eUniformBuffer,
                      HostBuffer::Use::Upload),
        tf_(*context_, kTfBytes, vk::BufferUsageFlagBits::eUniformBuffer, HostBuffer::Use::Upload),
        // All image bindings are in the layout whatever the voxel type: the unused ones read these.
        placeholders_{SampledImage3D(*context_, vk::Format::eR32Sfloat, {1, 1, 1}, vk::Filter::eNearest),
                      SampledImage3D(*context_, vk::Format::eR16G16B16A16Uint, {1, 1, 1}, vk::Filter::eNearest, true),
                      SampledImage3D(*context_, vk::Format::eR32G32B32A32Uint, {1, 1, 1}, vk::Filter::eNearest, true)},
        float_placeholder_(*context_, kGradientTexelFormat, {1, 1, 1}, vk::Filter::eNearest, true) {
    program_.bind_buffer(kFrame, frame_buffer_.buffer());
    program_.bind_buffer(kTf, tf_.buffer());
    grow(alpha_in_, kAlphaIn, 256, HostBuffer::Use::Upload);
    grow(tile_, kTileOut, 256, HostBuffer::Use::Readback);
    grow(counts_, kCounts, 256, HostBuffer::Use::Readback);
    grow(macrocells_, kMacrocells, 256, HostBuffer::Use::Upload);
    commands_.run([&](const vk::raii::CommandBuffer& cmd) {
      for (SampledImage3D& image : placeholders_)
        image.transition(cmd, read_layout(image.format()), vk::PipelineStageFlagBits::eComputeShader,
                         vk::AccessFlagBits::eShaderRead);
      float_placeholder_.transition(cmd, vk::ImageLayout::eGeneral, vk::PipelineStageFlagBits::eComputeShader,
                                    vk::AccessFlagBits::eShaderRead);
    });
    bind_placeholders();
    program_.bind_image(kTable, float_placeholder_.view(), float_placeholder_.sampler());
  }

  std::string name() const override { return "vulkan"; }
  std::string device() const override { return context_->device_name(); }

  void begin_frame(const FrameSetup& f, const BrickGrid& grid) override {
    FrameUniforms u{};
    const Camera& cam = f.rays.camera();
    const CameraFrame& cf = f.rays.frame();
    put3(u.eye, cam.eye);
    put3(u.forward, cf.forward);
    put3(u.right, cf.right);
    put3(u.up, cf.up);
    put3(u.volume_origin, f.volume.origin);
    put3(u.spacing, f.volume.spacing);
    // The expression of RayGenerator's constructor, so the shader gets the same bits.
    u.params[0] = std::tan(cam.fov_y * 0.5 * M_PI / 180.0);
    u.params[1] = cam.height;
    u.params[2] = f.dt;
    u.image[0] = f.image.width;
    u.image[1] = f.image.height;
    u.image[2] = cam.projection == Camera::Projection::Orthographic ? 1 : 0;
    const auto& points = f.transfer_function.points();
    u.image[3] = static_cast<std::int32_t>(points.size());
    for (int a = 0; a < 3; ++a) u.dims[a] = to_i32(f.volume.dims[a], "the volume's dims");
    // The CPU caster's float conversions (cpu_brick_renderer.cpp).
    u.shading[0] = float(f.window.lo);
    u.shading[1] = float(f.window.hi);
    u.shading[2] = float(f.opacity_exponent);
    u.shading[3] = float(1 - f.render.tau);
    // contract §10 / §11, as the CPU caster converts them.
    shade_ = f.shading.enabled;
    preint_ = f.render.preintegrated;
    u.light[0] = float(f.shading.ambient);
    u.light[1] = float(f.shading.diffuse);
    u.light[2] = float(f.shading.specular);
    u.light[3] = float(f.shading.shininess);
    u.table[0] = preint_ ? f.render.preintegration_table : 0;
    u.table[1] = f.render.jitter ? 1 : 0;
    u.table[2] = static_cast<std::int32_t>(f.render.jitter_seed);  // the seed's bits; the shader reads them unsigned
    std::memcpy(frame_buffer_.data(), &u, sizeof u);

    // Transfer function as the CPU caster's float segments (host/render/tf_segments.h).
    if (points.size() > kTfCapacity)
      throw Error("vulkan renderer: transfer_function has " + std::to_string(points.size()) + " points, at most " +
                  std::to_string(kTfCapacity) + " are supported");
    std::vector<float> tf(3 * kTfSegments * 4, 0.0f);  // value[], slope[], (s0, s_open, -, -)[]
    const std::size_t n = points.size();
    const std::vector<TfSegment> segments = tf_segments(f.transfer_function);
    for (std::size_t m = 0; m < segments.size(); ++m) {
      for (int c = 0; c < 4; ++c) {
        tf[4 * m + c] = segments[m].value[c];
        tf[4 * (kTfSegments + m) + c] = segments[m].slope[c];
      }
      // The shader's s0 and s_open: the point that opens the segment is where its line starts.
      tf[4 * (2 * kTfSegments + m)] = segments[m].s0;
      tf[4 * (2 * kTfSegments + m) + 1] = segments[m].s0;
    }
    std::memcpy(tf_.data(), tf.data(), kTfBytes);

    const Interpolation interp = f.render.interpolation;
    const bool hardware = interp == Interpolation::TrilinearHardware;
    if (hardware && (shade_ || preint_))
      throw Error(
          "vulkan renderer: interpolation \"trilinear-hw\" has no shading or pre-integration (contract §10, §11): "
          "use \"trilinear\"");
    if (preint_) upload_table(f);
    if (hardware && !context_->supports_linear_filter(filtered_format(f.volume.type)))
      throw Error("Vulkan device '" + context_->device_name() + "' cannot filter " +
                  vk::to_string(filtered_format(f.volume.type)) + " images: use interpolation \"trilinear\"");
    image_format_ = hardware ? filtered_format(f.volume.type) : cell_texel_format(f.volume.type);
    image_filter_ = hardware ? vk::Filter::eLinear : vk::Filter::eNearest;
    if (!resident_.empty() && (resident_.begin()->second.image.format() != image_format_ ||
                               resident_.begin()->second.image.filter() != image_filter_)) {
      bind_placeholders();
      resident_.clear();
      resident_bytes_ = 0;
    }
    if (voxel_image_ && (voxel_image_->format() != image_format_ || voxel_image_->filter() != image_filter_)) {
      voxel_image_.reset();
      bind_placeholders();
    }
    // Indexed by constant_id (ComputeProgram maps entry i to id i).
    std::vector<std::int32_t> constants(shader::kSpecCount, 0);
    constants[shader::kSpecVoxelType] = shader_number(f.volume.type);
    constants[shader::kSpecInterpolation] = shader_number(interp);
    constants[shader::kSpecTerminate] = f.render.tau < 1 ? 1 : 0;
    constants[shader::kSpecTileFormat] = shader_number(f.render.tile_format);
    constants[shader::kSpecBalance] = options_.balance_workgroups ? 1 : 0;
    constants[shader::kSpecTfCount] = static_cast<std::int32_t>(points.size());
    constants[shader::kSpecAlphaMode] = alpha_mode(f.opacity_exponent);
    // Segments 0..kTfUnrolled (value rgba, slope rgba, s0, s_open), float bits: those past the
    // last (or all, for larger transfer functions) unused.
    for (std::size_t m = 0; m <= kTfUnrolled && n <= kTfUnrolled && m <= n; ++m) {
      std::int32_t* segment = &constants[shader::kSpecTfFirst + shader::kSpecTfStride * m];
      for (int c = 0; c < 4; ++c) {
        segment[c] = std::bit_cast<std::int32_t>(tf[4 * m + c]);
        segment[4 + c] = std::bit_cast<std::int32_t>(tf[4 * (kTfSegments + m) + c]);
      }
      for (int c = 0; c < 2; ++c) segment[8 + c] = std::bit_cast<std::int32_t>(tf[4 * (2 * kTfSegments + m) + c]);
    }
    constants[shader::kSpecOrthographic] = cam.projection == Camera::Projection::Orthographic ? 1 : 0;
    constants[shader::kSpecShade] = shade_ ? 1 : 0;
    constants[shader::kSpecPreint] = preint_ ? 1 : 0;
    constants[shader::kSpecRunCapacity] = kKeptRunCapacity;
    constants_ = std::move(constants);
    // contract §7.3: as the CPU caster, the exact trilinear path skips, pre-integration does not
    // (a segment reaches back into the macrocell before); bricks with an empty macrocell get the
    // skipping shader.
    skip_macrocells_ = f.render.skip_macrocells && interp == Interpolation::Trilinear && !preint_;
    frame_.emplace(f);
    grid_.emplace(grid);
  }

  BrickResult render(const BrickData& brick, const BrickJob& job) override {
    if (!frame_) throw Error("VulkanBrickRenderer: render() before begin_frame()");
    const FrameSetup& f = *frame_;
    if (brick.type != f.volume.type) throw Error("VulkanBrickRenderer: brick voxel type differs from the volume's");
    const TileRect& rect = job.rect;
    const TileFormat format = f.render.tile_format;
    const std::size_t pixels = static_cast<std::size_t>(rect.pixel_count());
    if (rect.empty()) return BrickResult{Tile::encode(rect, format, {}), 0};
    if (!job.alpha_in.empty() && job.alpha_in.size() != pixels)
      throw Error("VulkanBrickRenderer: alpha_in does not match the tile rectangle");

    require_points(brick, *grid_, job.brick, f.ghost);
    require_level(brick);
    const bool hardware = f.render.interpolation == Interpolation::TrilinearHardware;
    bool upload = false;
    SampledImage3D& voxels = device_voxels(brick, hardware, upload);
    program_.bind_image(image_binding(image_format_), voxels.view(), voxels.sampler());
    bool upload_gradients = false;
    SampledImage3D* gradients = shade_ ? &device_gradients(brick, voxels, upload_gradients) : nullptr;
    program_.bind_image(kGradients, gradients ? gradients->view() : float_placeholder_.view(),
                        float_placeholder_.sampler());
    if (!job.alpha_in.empty()) {
      grow(alpha_in_, kAlphaIn, pixels * sizeof(float), HostBuffer::Use::Upload);
      std::memcpy(alpha_in_->data(), job.alpha_in.data(), pixels * sizeof(float));
    }
    const std::size_t tile_bytes = pixels * bytes_per_pixel(format);
    grow(tile_, kTileOut, tile_bytes, HostBuffer::Use::Readback);
    grow(counts_, kCounts, pixels * kCountBytes, HostBuffer::Use::Readback);

    JobConstants jc = job_constants(brick, job, voxels, !job.alpha_in.empty());
    std::vector<std::uint32_t> bits;
    macrocell_bits(brick, job.brick, jc, bits);
    if (!bits.empty()) {
      grow(macrocells_, kMacrocells, bits.size() * sizeof(std::uint32_t), HostBuffer::Use::Upload);
      std::memcpy(macrocells_->data(), bits.data(), bits.size() * sizeof(std::uint32_t));
    }
    const vk::raii::Pipeline& pipeline = variant(!bits.empty(), false);
    commands_.run([&](const vk::raii::CommandBuffer& cmd) {
      if (upload) record_image_upload(cmd, voxels);
      if (upload_gradients) record_upload(cmd, *gradients, *gradient_staging_, gradient_extent_);
      cmd.bindPipeline(vk::PipelineBindPoint::eCompute, *pipeline);
      cmd.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *program_.layout(), 0, program_.descriptor_set(),
                             nullptr);
      cmd.pushConstants<JobConstants>(*program_.layout(), vk::ShaderStageFlagBits::eCompute, 0, jc);
      cmd.dispatch(static_cast<std::uint32_t>(blocks(rect)), 1, 1);
      const vk::MemoryBarrier to_host(vk::AccessFlagBits::eShaderWrite, vk::AccessFlagBits::eHostRead);
      cmd.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eHost, {}, to_host,
                          nullptr, nullptr);
    });

    BrickResult result;
    result.tile.rect = rect;
    result.tile.format = format;
    result.tile.pixels.assign(tile_->data(), tile_->data() + tile_bytes);
    const auto* counts = reinterpret_cast<const std::uint32_t*>(counts_->data());
    for (std::size_t i = 0; i < pixels; ++i)
      result.samples += counts[2 * i], result.samples_skipped += counts[2 * i + 1];
    return result;
  }

  const VulkanContext& vulkan_context() const override { return *context_; }

  VulkanFrameSamples render_frame(std::span<const VulkanFrameBrick> bricks, VulkanFrameCompositor& compositor,
                                  bool alpha_in) override {
    if (!frame_) throw Error("VulkanBrickRenderer: render_frame() before begin_frame()");
    if (&compositor.vulkan_context() != context_.get())
      throw Error("VulkanBrickRenderer: render_frame() with a compositor on another Vulkan context");
    const FrameSetup& f = *frame_;
    const bool hardware = f.render.interpolation == Interpolation::TrilinearHardware;
    // Each pixel composites itself (kSpecComposite): no tile is written, the tile binding only
    // has to be valid. A count region per brick, summed after the wait.
    const vk::DeviceSize align =
        std::max<vk::DeviceSize>(4, context_->physical_device().getProperties().limits.minStorageBufferOffsetAlignment);
    std::vector<vk::DeviceSize> count_at;
    vk::DeviceSize count_bytes = 0;
    // contract §7.3: each brick's empty-macrocell bits (none: it renders without skipping), one
    // region of one buffer each.
    std::vector<std::array<std::int32_t, 4>> macro(bricks.size());
    std::vector<vk::DeviceSize> macro_at(bricks.size(), 0), macro_size(bricks.size(), 0);
    std::vector<std::uint32_t> all_bits, bits;
    for (std::size_t i = 0; i < bricks.size(); ++i) {
      const VulkanFrameBrick& b = bricks[i];
      if (b.data->type != f.volume.type) throw Error("VulkanBrickRenderer: brick voxel type differs from the volume's");
      const std::size_t pixels = static_cast<std::size_t>(b.job.rect.pixel_count());
      count_at.push_back(count_bytes);
      count_bytes += (pixels * kCountBytes + align - 1) / align * align;
      if (b.job.rect.empty()) continue;
      JobConstants jc{};
      macrocell_bits(*b.data, b.job.brick, jc, bits);
      std::copy(std::begin(jc.macro), std::end(jc.macro), macro[i].begin());
      if (bits.empty()) continue;
      macro_at[i] = all_bits.size() * sizeof(std::uint32_t);
      macro_size[i] = bits.size() * sizeof(std::uint32_t);
      all_bits.insert(all_bits.end(), bits.begin(), bits.end());
      all_bits.resize((all_bits.size() * sizeof(std::uint32_t) + align - 1) / align * align / sizeof(std::uint32_t),
                      0u);
    }
    grow(counts_, kCounts, count_bytes, HostBuffer::Use::Readback);
    grow(macrocells_, kMacrocells, all_bits.size() * sizeof(std::uint32_t), HostBuffer::Use::Upload);
    std::memcpy(macrocells_->data(), all_bits.data(), all_bits.size() * sizeof(std::uint32_t));

    // Both shaders of the frame, asked twice: making one may drop the other (ComputeProgram keeps
    // a few), but not on the second pass, after which both references are valid.
    const bool any_macro = std::any_of(macro_size.begin(), macro_size.end(), [](vk::DeviceSize n) { return n > 0; });
    const vk::raii::Pipeline *plain = nullptr, *macro_shader = nullptr;
    for (int pass = 0; pass < 2; ++pass) {
      plain = &variant(false, true);
      if (any_macro) macro_shader = &variant(true, true);
    }

    // Kept until the device has run the frame: each brick's descriptor set, the staging buffers
    // of its uploads, and any image evicted (or outgrown) after an earlier dispatch used it.
    ComputeProgram::SetBatch sets =
        program_.allocate_sets(static_cast<std::uint32_t>(std::max<std::size_t>(bricks.size(), 1)));
    std::vector<HostBuffer> staging;
    std::vector<SampledImage3D> retired;
    const vk::MemoryBarrier between(vk::AccessFlagBits::eShaderWrite,
                                    vk::AccessFlagBits::eShaderRead | vk::AccessFlagBits::eShaderWrite);
    commands_.run([&](const vk::raii::CommandBuffer& cmd) {
      for (std::size_t i = 0; i < bricks.size(); ++i) {
        const BrickData& brick = *bricks[i].data;
        const BrickJob& job = bricks[i].job;
        if (job.rect.empty()) continue;
        require_points(brick, *grid_, job.brick, f.ghost);
        require_level(brick);
        bool upload = false;
        SampledImage3D& voxels = device_voxels(brick, hardware, upload, &retired);
        if (upload) {
          record_image_upload(cmd, voxels);
          staging.push_back(std::move(*staging_));
          staging_.reset();
        }
        bool upload_gradients = false;
        SampledImage3D* gradients = shade_ ? &device_gradients(brick, voxels, upload_gradients, &retired) : nullptr;
        if (upload_gradients) {
          record_upload(cmd, *gradients, *gradient_staging_, gradient_extent_);
          staging.push_back(std::move(*gradient_staging_));
          gradient_staging_.reset();
        }
        const vk::DescriptorSet set = *sets.sets[i];
        program_.bind_buffer(set, kFrame, frame_buffer_.buffer());
        program_.bind_buffer(set, kAlphaIn, compositor.accumulated());
        program_.bind_buffer(set, kTileOut, tile_->buffer());
        program_.bind_buffer(set, kCounts, counts_->buffer(), count_at[i],
                             static_cast<vk::DeviceSize>(job.rect.pixel_count()) * kCountBytes);
        program_.bind_buffer(set, kMacrocells, macrocells_->buffer(), macro_at[i],
                             macro_size[i] > 0 ? macro_size[i] : VK_WHOLE_SIZE);
        program_.bind_buffer(set, kTf, tf_.buffer());
        for (SampledImage3D& image : placeholders_)
          program_.bind_image(set, image_binding(image.format()), image.view(), image.sampler());
        program_.bind_image(set, image_binding(image_format_), voxels.view(), voxels.sampler());
        const SampledImage3D& gradient_image = gradients ? *gradients : float_placeholder_;
        program_.bind_image(set, kGradients, gradient_image.view(), gradient_image.sampler());
        const SampledImage3D& table_image = preint_ ? *table_image_ : float_placeholder_;
        program_.bind_image(set, kTable, table_image.view(), table_image.sampler());

        JobConstants jc = job_constants(brick, job, voxels, alpha_in);
        // The alpha channel of the accumulated rgba image over the tile's rect.
        const std::int32_t width = compositor.image_width();
        jc.alpha_at[0] = (job.rect.y * width + job.rect.x) * 4 + 3;
        jc.alpha_at[1] = width * 4;
        jc.alpha_at[2] = 4;
        std::copy(macro[i].begin(), macro[i].end(), jc.macro);
        cmd.bindPipeline(vk::PipelineBindPoint::eCompute, macro_size[i] > 0 ? **macro_shader : **plain);
        cmd.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *program_.layout(), 0, set, nullptr);
        cmd.pushConstants<JobConstants>(*program_.layout(), vk::ShaderStageFlagBits::eCompute, 0, jc);
        cmd.dispatch(static_cast<std::uint32_t>(blocks(job.rect)), 1, 1);
        // The next render reads (and composites into) the pixels just composited.
        cmd.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eComputeShader, {},
                            between, nullptr, nullptr);
      }
      const vk::MemoryBarrier to_host(vk::AccessFlagBits::eShaderWrite, vk::AccessFlagBits::eHostRead);
      cmd.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, vk::PipelineStageFlagBits::eHost, {}, to_host,
                          nullptr, nullptr);
    });

    VulkanFrameSamples samples;
    for (std::size_t i = 0; i < bricks.size(); ++i) {
      const auto* counts = reinterpret_cast<const std::uint32_t*>(counts_->data() + count_at[i]);
      for (std::int64_t p = 0; p < bricks[i].job.rect.pixel_count(); ++p)
        samples.taken += counts[2 * p], samples.skipped += counts[2 * p + 1];
    }
    return samples;
  }

 private:
  // contract §13: a brick of level l renders from its level's voxels (the shader's job.points_lo.w).
  void require_level(const BrickData& brick) const {
    if (brick.level < 0 || brick.level > frame_->render.lod_max_level)
      throw Error("VulkanBrickRenderer: brick of level " + std::to_string(brick.level) +
                  " beyond render.lod_max_level " + std::to_string(frame_->render.lod_max_level));
  }

  static std::int64_t blocks(const TileRect& rect) {
    return std::int64_t((rect.width + 7) / 8) * ((rect.height + 7) / 8);
  }

  // The push constants of one brick's dispatch; alpha_at for an uploaded alpha_in over the tile.
  JobConstants job_constants(const BrickData& brick, const BrickJob& job, const SampledImage3D& voxels,
                             bool alpha_in) const {
    const TileRect& rect = job.rect;
    const GridBox cells = grid_->cells(job.brick);
    JobConstants jc{};
    jc.rect[0] = rect.x, jc.rect[1] = rect.y, jc.rect[2] = rect.width, jc.rect[3] = rect.height;
    for (int a = 0; a < 3; ++a) {
      jc.cell_lo[a] = to_i32(cells.lo[a], "a brick's cells");
      jc.cell_hi[a] = to_i32(cells.hi[a], "a brick's cells");
      jc.points_lo[a] = to_i32(brick.points.lo[a], "a brick's points");
      jc.image_ext[a] = static_cast<std::int32_t>(voxels.extent()[a]);
      jc.points_ext[a] = to_i32(brick.points.extent(a), "a brick's points");
      if (grid_->is_last(job.brick, a)) jc.cell_lo[3] |= 1 << a;
    }
    jc.points_lo[3] = brick.level;
    jc.cell_hi[3] = alpha_in ? 1 : 0;
    jc.alpha_at[1] = rect.width;
    jc.alpha_at[2] = 1;
    return jc;
  }

  // The frame's pipeline: with macrocell skipping (contract §7.3) and with compositing into the
  // accumulated image (the whole-frame path). Made on first use; a reference stays valid until
  // the next new one is made (ComputeProgram may then drop those it keeps).
  const vk::raii::Pipeline& variant(bool macrocells, bool composite) {
    std::vector<std::int32_t> c = constants_;
    c[shader::kSpecMacrocells] = macrocells ? 1 : 0;
    c[shader::kSpecComposite] = composite ? 1 : 0;
    return program_.pipeline(c);
  }

  // contract §7.3: when the frame skips macrocells and the brick has an empty one, its
  // macrocells (host/render/macrocells.h, the CPU caster's ranges and test) as the shader's bits
  // and jc.macro; else `bits` empty and jc.macro 0 (the shader without skipping). A brick of a
  // level above 0 skips none (§7.3, §13: kept_runs classifies level-0 cells), as on the CPU.
  void macrocell_bits(const BrickData& brick, const Index3& index, JobConstants& jc,
                      std::vector<std::uint32_t>& bits) const {
    bits.clear();
    std::fill(std::begin(jc.macro), std::end(jc.macro), 0);
    if (!skip_macrocells_ || brick.level > 0) return;
    const std::shared_ptr<const MacrocellRanges> m = macrocell_ranges(brick, grid_->cells(index));
    const std::vector<std::uint8_t> empty = empty_macrocells(*m, *frame_);
    if (std::find(empty.begin(), empty.end(), std::uint8_t(1)) == empty.end()) return;
    bits.assign((empty.size() + 31) / 32, 0u);
    for (std::size_t i = 0; i < empty.size(); ++i)
      if (empty[i]) bits[i >> 5] |= 1u << (i & 31);
    for (int a = 0; a < 3; ++a) jc.macro[a] = to_i32(m->count[a], "a brick's macrocells");
    jc.macro[3] = std::countr_zero(static_cast<unsigned>(m->size));
  }

  // Replaces `buffer` by a larger one (and rebinds it) when it holds fewer than `bytes`.
  void grow(std::optional<HostBuffer>& buffer, Binding binding, std::size_t bytes, HostBuffer::Use use) {
    if (buffer && buffer->size() >= bytes) return;
    const vk::DeviceSize size = std::max<vk::DeviceSize>(bytes, buffer ? buffer->size() * 2 : 256);
    buffer.reset();
    buffer.emplace(*context_, size, kStorage, use);
    program_.bind_buffer(binding, buffer->buffer());
  }

  // The device image that holds the brick's voxels: its resident copy when it has one, else a
  // new one (resident while the budget allows, else the shared streaming image), with the
  // voxels in the staging buffer and `upload` set for record_image_upload.
  // `retired`, when given, takes the images dropped here instead of destroying them: commands
  // recorded but not yet run may still read them.
  SampledImage3D& device_voxels(const BrickData& brick, bool hardware, bool& upload,
                                std::vector<SampledImage3D>* retired = nullptr) {
    // Only trilinear-hw on float32 bakes the window into the texels (the Inf replacement).
    const bool baked = hardware && brick.type == VoxelType::Float32;
    const float lo = baked ? float(frame_->window.lo) : 0.0f, hi = baked ? float(frame_->window.hi) : 0.0f;
    const auto it = resident_.find(brick.brick);
    if (it != resident_.end()) {
      if (it->second.holds(brick, lo, hi)) {
        it->second.last_use = ++use_clock_;
        return it->second.image;
      }
      resident_bytes_ -= it->second.bytes;
      if (retired) {
        retired->push_back(std::move(it->second.image));
        if (it->second.gradients) retired->push_back(std::move(*it->second.gradients));
      }
      resident_.erase(it);
    }
    const std::size_t bytes = stage_voxels(brick, hardware);
    upload = true;
    if (bytes > kResidentBytes) return streaming_image(retired);
    evict(bytes, std::nullopt, retired);
    ResidentBrick& r =
        resident_
            .try_emplace(brick.brick, ResidentBrick{brick.points, brick.type, brick.voxels, lo, hi, bytes, ++use_clock_,
                                                    SampledImage3D(*context_, image_format_, upload_extent_,
                                                                   image_filter_, is_storage(image_format_)),
                                                    std::nullopt, glm::dvec3(0), 0.0f, 0.0f})
            .first->second;
    resident_bytes_ += bytes;
    return r.image;
  }

  // Writes the brick's voxels, in their own type, into the staging buffer: as cell texels
  // (cell_texels.h) for exact fetches, as they are for trilinear-hw; returns their bytes. For
  // trilinear-hw on float32, +-Inf become hi / lo first (contract §1): the filter cannot replace
  // them per corner.
  std::size_t stage_voxels(const BrickData& brick, bool hardware) {
    const std::size_t bytes =
        hardware ? brick.voxels.size() : static_cast<std::size_t>(brick.points.count()) * cell_texel_bytes(brick.type);
    if (!staging_ || staging_->size() < bytes) {
      staging_.reset();
      staging_.emplace(*context_, std::max<std::size_t>(bytes, 256), vk::BufferUsageFlagBits::eTransferSrc,
                       HostBuffer::Use::Upload);
    }
    if (hardware) {
      std::memcpy(staging_->data(), brick.voxels.data(), bytes);
      for (int a = 0; a < 3; ++a) upload_extent_[a] = static_cast<std::uint32_t>(brick.points.extent(a));
    } else {
      pack_cell_texels(brick, std::span(staging_->data(), bytes));
      upload_extent_ = cell_texel_extent(brick.type, brick.points);
    }
    if (hardware && brick.type == VoxelType::Float32) {
      const float lo = float(frame_->window.lo), hi = float(frame_->window.hi);
      for (std::size_t i = 0; i < bytes; i += 4) {
        float v;
        std::memcpy(&v, staging_->data() + i, 4);
        if (std::isinf(v)) v = v > 0 ? hi : lo;
        std::memcpy(staging_->data() + i, &v, 4);
      }
    }
    return bytes;
  }

  // Drops least recently used bricks (never `keep`) until `bytes` more fit the budget.
  void evict(std::size_t bytes, std::optional<Index3> keep, std::vector<SampledImage3D>* retired) {
    while (resident_bytes_ + bytes > kResidentBytes) {
      auto lru = resident_.end();
      for (auto it = resident_.begin(); it != resident_.end(); ++it)
        if (it->first != keep && (lru == resident_.end() || it->second.last_use < lru->second.last_use)) lru = it;
      if (lru == resident_.end()) return;
      resident_bytes_ -= lru->second.bytes;
      if (retired) {
        retired->push_back(std::move(lru->second.image));
        if (lru->second.gradients) retired->push_back(std::move(*lru->second.gradients));
      }
      resident_.erase(lru);
    }
  }

  // The image for bricks too large to keep: grown only, so the smaller last bricks of an axis
  // reuse it.
  SampledImage3D& streaming_image(std::vector<SampledImage3D>* retired) {
    std::array<std::uint32_t, 3> extent = upload_extent_;
    if (voxel_image_ && voxel_image_->extent()[0] >= extent[0] && voxel_image_->extent()[1] >= extent[1] &&
        voxel_image_->extent()[2] >= extent[2])
      return *voxel_image_;
    if (voxel_image_)
      for (int a = 0; a < 3; ++a) extent[a] = std::max(extent[a], voxel_image_->extent()[a]);
    if (voxel_image_ && retired) retired->push_back(std::move(*voxel_image_));
    voxel_image_.reset();
    voxel_image_.emplace(*context_, image_format_, extent, image_filter_, is_storage(image_format_));
    return *voxel_image_;
  }

  void record_image_upload(const vk::raii::CommandBuffer& cmd, SampledImage3D& image) {
    record_upload(cmd, image, *staging_, upload_extent_);
  }

  // Records the copy of `staging` (x fastest, extent `e`) into `image` at its origin, with the
  // barriers to and from the transfer.
  static void record_upload(const vk::raii::CommandBuffer& cmd, SampledImage3D& image, const HostBuffer& staging,
                            const std::array<std::uint32_t, 3>& e) {
    image.transition(cmd, vk::ImageLayout::eTransferDstOptimal, vk::PipelineStageFlagBits::eTransfer,
                     vk::AccessFlagBits::eTransferWrite);
    const vk::BufferImageCopy region(0, e[0], e[1],
                                     vk::ImageSubresourceLayers(vk::ImageAspectFlagBits::eColor, 0, 0, 1),
                                     vk::Offset3D(0, 0, 0), vk::Extent3D(e[0], e[1], e[2]));
    cmd.copyBufferToImage(staging.buffer(), image.image(), vk::ImageLayout::eTransferDstOptimal, region);
    image.transition(cmd, read_layout(image.format()), vk::PipelineStageFlagBits::eComputeShader,
                     vk::AccessFlagBits::eShaderRead);
  }

  // contract §10: the device image of the brick's gradients: its resident brick's (made, or made
  // again, when missing or built for another spacing or window), else the shared streaming one;
  // `upload` set with the texels in gradient_staging_. After device_voxels for the same brick.
  SampledImage3D& device_gradients(const BrickData& brick, const SampledImage3D& voxels, bool& upload,
                                   std::vector<SampledImage3D>* retired = nullptr) {
    // contract §13: gradients on the brick's level grid (its dims and spacing).
    std::optional<FrameSetup> on_level;
    if (brick.level > 0) on_level.emplace(level_frame(*frame_, brick.level));
    const FrameSetup& f = on_level ? *on_level : *frame_;
    const float lo = float(f.window.lo), hi = float(f.window.hi);
    const auto it = resident_.find(brick.brick);
    ResidentBrick* r = it != resident_.end() && &it->second.image == &voxels ? &it->second : nullptr;
    if (r && r->gradients && r->gradient_spacing == f.volume.spacing && r->gradient_lo == lo && r->gradient_hi == hi) {
      upload = false;
      return *r->gradients;
    }
    const std::size_t bytes = gradient_texel_bytes(brick.points);
    if (!gradient_staging_ || gradient_staging_->size() < bytes) {
      gradient_staging_.reset();
      gradient_staging_.emplace(*context_, std::max<std::size_t>(bytes, 256), vk::BufferUsageFlagBits::eTransferSrc,
                                HostBuffer::Use::Upload);
    }
    pack_gradient_texels(f, brick, grid_->level_cells(brick.brick, brick.level),
                         std::span(gradient_staging_->data(), bytes));
    gradient_extent_ = gradient_texel_extent(brick.points);
    upload = true;
    if (r && r->bytes + bytes <= kResidentBytes) {
      if (!r->gradients) {
        evict(bytes, brick.brick, retired);
        r->gradients.emplace(*context_, kGradientTexelFormat, gradient_extent_, vk::Filter::eNearest, true);
        r->bytes += bytes;
        resident_bytes_ += bytes;
      }
      r->gradient_spacing = f.volume.spacing;
      r->gradient_lo = lo, r->gradient_hi = hi;
      return *r->gradients;
    }
    // Too large to keep, or the brick itself streams: one image, grown only.
    std::array<std::uint32_t, 3> extent = gradient_extent_;
    if (gradient_stream_ && gradient_stream_->extent()[0] >= extent[0] && gradient_stream_->extent()[1] >= extent[1] &&
        gradient_stream_->extent()[2] >= extent[2])
      return *gradient_stream_;
    if (gradient_stream_)
      for (int a = 0; a < 3; ++a) extent[a] = std::max(extent[a], gradient_stream_->extent()[a]);
    if (gradient_stream_ && retired) retired->push_back(std::move(*gradient_stream_));
    gradient_stream_.reset();
    gradient_stream_.emplace(*context_, kGradientTexelFormat, extent, vk::Filter::eNearest, true);
    return *gradient_stream_;
  }

  // contract §11: the frame's table (PreintegrationTable, the one source of truth), its float copy
  // uploaded as an N x N x 1 image, bound for render().
  void upload_table(const FrameSetup& f) {
    const int n = f.render.preintegration_table;
    // Kept while its inputs (transfer function, dt / d_ref, N) stay, as for a series of frames
    // of one scene: building it is ~4M double sub-samples at N = 256.
    const PreintegrationInputs inputs{f.transfer_function.points(), f.opacity_exponent, n};
    const bool same = table_image_ && table_inputs_ == inputs;
    if (same) {
      program_.bind_image(kTable, table_image_->view(), table_image_->sampler());
      return;
    }
    const std::vector<float> entries = PreintegrationTable(f.transfer_function, f.opacity_exponent, n).float_entries();
    const std::array<std::uint32_t, 3> extent = {std::uint32_t(n), std::uint32_t(n), 1};
    if (!table_image_ || table_image_->extent() != extent) {
      table_image_.reset();
      table_image_.emplace(*context_, kGradientTexelFormat, extent, vk::Filter::eNearest, true);
    }
    HostBuffer staging(*context_, entries.size() * sizeof(float), vk::BufferUsageFlagBits::eTransferSrc,
                       HostBuffer::Use::Upload);
    std::memcpy(staging.data(), entries.data(), entries.size() * sizeof(float));
    commands_.run([&](const vk::raii::CommandBuffer& cmd) { record_upload(cmd, *table_image_, staging, extent); });
    table_inputs_ = inputs;
    program_.bind_image(kTable, table_image_->view(), table_image_->sampler());
  }

  void bind_placeholders() {
    for (SampledImage3D& image : placeholders_)
      program_.bind_image(image_binding(image.format()), image.view(), image.sampler());
    program_.bind_image(kGradients, float_placeholder_.view(), float_placeholder_.sampler());
  }

  std::shared_ptr<VulkanContext> context_;  // first: outlives every object below
  VulkanBrickRendererOptions options_;
  CommandRunner commands_;
  ComputeProgram program_;
  HostBuffer frame_buffer_;
  HostBuffer tf_;
  std::array<SampledImage3D, 3> placeholders_;                    // one per image binding, in binding order
  SampledImage3D float_placeholder_;                              // RGBA32F: gradients and table when unused
  std::optional<HostBuffer> staging_, alpha_in_, tile_, counts_;  // counts_: samples per pixel
  std::optional<HostBuffer> macrocells_;                          // contract §7.3: empty-macrocell bits
  std::optional<SampledImage3D> voxel_image_;                     // streaming: a brick too large to keep resident
  std::optional<SampledImage3D> gradient_stream_, table_image_;   // contract §10 streaming gradients, §11 table
  std::optional<HostBuffer> gradient_staging_;
  PreintegrationInputs table_inputs_;               // what table_image_ holds
  std::array<std::uint32_t, 3> gradient_extent_{};  // texels in gradient_staging_
  bool shade_ = false, preint_ = false;
  std::map<Index3, ResidentBrick> resident_;  // by brick index, in image_format_
  std::size_t resident_bytes_ = 0;
  std::uint64_t use_clock_ = 0;
  std::array<std::uint32_t, 3> upload_extent_{};  // texels of the brick in the staging buffer
  vk::Format image_format_ = vk::Format::eUndefined;
  vk::Filter image_filter_ = vk::Filter::eNearest;
  std::vector<std::int32_t> constants_;  // the frame's specialisation constants (variant sets two)
  bool skip_macrocells_ = false;
  std::optional<FrameSetup> frame_;
  std::optional<BrickGrid> grid_;
};

}  // namespace

std::unique_ptr<BrickRenderer> make_vulkan_brick_renderer(std::shared_ptr<VulkanContext> context,
                                                          VulkanBrickRendererOptions options) {
  if (!context) throw Error("make_vulkan_brick_renderer: no Vulkan context");
  return std::make_unique<VulkanBrickRenderer>(std::move(context), options);
}

}  // namespace bc
