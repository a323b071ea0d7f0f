# Brick renderers: the double-precision reference, the CPU caster, and (agent/vulkan) the
# Vulkan compute caster.
find_package(TBB REQUIRED)
add_library(brickcast_agent_cpu
  reference/reference_renderer.cpp
  cpu/cpu_brick_renderer.cpp
  cpu/march_avx2.cpp
)
target_include_directories(brickcast_agent_cpu PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_agent_cpu PUBLIC brickcast_render TBB::tbb PRIVATE Threads::Threads)

# The Vulkan compute caster, on host/vulkan's context and wrappers.
add_library(brickcast_agent_vulkan
  vulkan/vulkan_brick_renderer.cpp
  vulkan/cell_texels.cpp
  vulkan/gradient_texels.cpp
)
target_include_directories(brickcast_agent_vulkan PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_agent_vulkan PUBLIC brickcast_vulkan PRIVATE brickcast_shaders)

# Choosing a brick renderer by name (agent/renderers.h), for every program that assembles one.
add_library(brickcast_renderers renderers.cpp)
target_include_directories(brickcast_renderers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_renderers PUBLIC brickcast_agent_cpu brickcast_agent_vulkan)

# The agent process: scene loading, brick cache, render thread, the DEALER loop.
add_library(brickcast_agent
  frame_assets.cpp
  render_worker.cpp
  slow_work.cpp
  agent_process.cpp
)
target_include_directories(brickcast_agent PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_agent PUBLIC brickcast_renderers brickcast_protocol brickcast_frame spdlog::spdlog
  PRIVATE Threads::Threads)
