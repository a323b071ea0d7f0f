add_executable(brickcast
  main.cpp
  render_command.cpp
  simulate_command.cpp
  manager_command.cpp
  agent_command.cpp
  keygen_command.cpp
  study_command.cpp
  serve_command.cpp
  frame_report.cpp
  distributed_options.cpp
)
target_link_libraries(brickcast PRIVATE
  brickcast_serve brickcast_study brickcast_manager brickcast_agent brickcast_frame brickcast_agent_cpu brickcast_vulkan brickcast_image_io
  brickcast_volume brickcast_scheduler CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
# build/brickcast, as the README's commands say.
set_target_properties(brickcast PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_compile_definitions(brickcast PRIVATE BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
