#pragma once
// contract §10 gradients for the Vulkan caster's shading (shaders/render_brick.comp): one RGBA32F
// texel (gx, gy, gz, 0) per grid point of the brick's points box, at the same local index as
// its cell texels (cell_texels.h). Filled for the points the brick's samples interpolate (the
// corners of its cells), from the ghost layer (contract §5, G = 1) with shading::axis_gradient in
// float (host/render/grid_gradients.h, the CPU caster's rule); the rest stay 0.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include <vulkan/vulkan.hpp>

#include "host/render/frame_setup.h"
#include "host/volume/brick_data.h"

namespace bc {

constexpr vk::Format kGradientTexelFormat = vk::Format::eR32G32B32A32Sfloat;
std::size_t gradient_texel_bytes(const GridBox& points);
std::array<std::uint32_t, 3> gradient_texel_extent(const GridBox& points);

// Writes the gradients of `brick` for its cells `cells` into `out` (gradient_texel_bytes, x
// fastest). `frame` gives the volume's dims and spacing and the window (contract §1 Inf replacement).
void pack_gradient_texels(const FrameSetup& frame, const BrickData& brick, const GridBox& cells,
                          std::span<std::byte> out);

}  // namespace bc
