# Volumes: files and procedural sources, brick access.
add_library(brickcast_volume
  volume/brick_grid.cpp
  volume/brick_data.cpp
)
target_include_directories(brickcast_volume PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_volume PUBLIC glm::glm)

# Scene, camera, sampling rule, tiles, images and the CPU compositor.
add_library(brickcast_render
  scene/camera.cpp
)
target_include_directories(brickcast_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_render PUBLIC brickcast_volume brickcast_scheduler glm::glm)
target_sources(brickcast_render PRIVATE
  render/frame_setup.cpp
  render/tile.cpp
  render/tile_footprint.cpp
  render/image.cpp
  composite/cpu_compositor.cpp
)
add_subdirectory(vulkan)
