# The Vulkan back-end: context and RAII helpers, the compositor, and the brick renderer of
# agent/vulkan (one library, since both sides share the context).
add_library(brickcast_vulkan
  vulkan_context.cpp
  host_buffer.cpp
  sampled_image_3d.cpp
  command_runner.cpp
  compute_program.cpp
  vulkan_compositor.cpp
  ${PROJECT_SOURCE_DIR}/agent/vulkan/vulkan_brick_renderer.cpp
  ${PROJECT_SOURCE_DIR}/agent/vulkan/cell_texels.cpp
  ${PROJECT_SOURCE_DIR}/agent/vulkan/gradient_texels.cpp
)
target_include_directories(brickcast_vulkan PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_vulkan PUBLIC brickcast_render Vulkan::Vulkan PRIVATE brickcast_shaders)
