# Brick renderers: the double-precision reference, the CPU caster, and (agent/vulkan) the
# Vulkan compute caster.
find_package(TBB REQUIRED)
add_library(brickcast_agent_cpu
  reference/reference_renderer.cpp
  cpu/cpu_brick_renderer.cpp
)
target_include_directories(brickcast_agent_cpu PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_agent_cpu PUBLIC brickcast_render TBB::tbb PRIVATE Threads::Threads)
