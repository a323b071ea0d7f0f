#pragma once
// The SPIR-V of the compute shaders in this folder, compiled at build time and linked into the
// binary (shaders/CMakeLists.txt), so nothing is read from disk at run time.
#include <cstdint>
#include <span>

namespace bc::shaders {

std::span<const std::uint32_t> render_brick();    // render_brick.comp
std::span<const std::uint32_t> composite_tile();  // composite_tile.comp

}  // namespace bc::shaders
