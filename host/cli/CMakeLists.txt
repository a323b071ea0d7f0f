add_executable(brickcast
  main.cpp
  render_command.cpp
)
# Written alongside by the scheduler work; picked up as soon as it lands.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/simulate_command.cpp)
  target_sources(brickcast PRIVATE simulate_command.cpp)
endif()
target_link_libraries(brickcast PRIVATE
  brickcast_frame brickcast_agent_cpu brickcast_vulkan brickcast_image_io brickcast_volume brickcast_scheduler
  CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
