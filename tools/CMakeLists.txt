# Benchmarks (figures, not tests).
add_executable(brickcast_render_bench bench/render_bench.cpp)
target_link_libraries(brickcast_render_bench PRIVATE
  brickcast_frame brickcast_agent_cpu brickcast_vulkan brickcast_volume CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(brickcast_render_bench PRIVATE BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The soak run (tools/soak.sh): a manager and real agents through kills, pauses and junk.
add_executable(brickcast_soak soak/soak.cpp)
target_link_libraries(brickcast_soak PRIVATE brickcast_manager brickcast_agent_cpu CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(brickcast_soak PRIVATE BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BRICKCAST_EXE="$<TARGET_FILE:brickcast>")
add_dependencies(brickcast_soak brickcast)
