# The Vulkan back-end shared by the compositor and agent/vulkan's brick renderer: the context,
# one RAII wrapper per Vulkan object, and the GPU compositor.
add_library(brickcast_vulkan
  vulkan_context.cpp
  host_buffer.cpp
  sampled_image_3d.cpp
  command_runner.cpp
  compute_program.cpp
  vulkan_compositor.cpp
)
target_include_directories(brickcast_vulkan PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_vulkan PUBLIC brickcast_render Vulkan::Vulkan PRIVATE brickcast_shaders)
