# Benchmarks (figures, not tests).
add_executable(brickcast_render_bench bench/render_bench.cpp)
target_link_libraries(brickcast_render_bench PRIVATE
  brickcast_frame brickcast_agent_cpu brickcast_vulkan brickcast_volume CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(brickcast_render_bench PRIVATE BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
