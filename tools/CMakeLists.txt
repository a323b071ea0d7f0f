# Benchmarks (figures, not tests).
add_executable(brickcast_render_bench bench/render_bench.cpp)
target_link_libraries(brickcast_render_bench PRIVATE
  brickcast_frame brickcast_renderers brickcast_volume CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(brickcast_render_bench PRIVATE BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The AVX2 march's ceiling (issue #15): the corners' gathers alone, on ml256's packets of rays.
add_executable(brickcast_gather_ceiling bench/gather_ceiling.cpp)
target_link_libraries(brickcast_gather_ceiling PRIVATE Threads::Threads)

# The soak run (tools/soak.sh): a manager and real agents through kills, pauses and junk.
add_executable(brickcast_soak soak/soak.cpp)
target_link_libraries(brickcast_soak PRIVATE brickcast_manager brickcast_agent_cpu CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(brickcast_soak PRIVATE BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BRICKCAST_EXE="$<TARGET_FILE:brickcast>")
add_dependencies(brickcast_soak brickcast)

# The manager under load (issue #12): one real manager, N synthetic agents in one process.
add_executable(brickcast_manager_load load/manager_load.cpp)
target_link_libraries(brickcast_manager_load PRIVATE brickcast_manager CLI11::CLI11 spdlog::spdlog)
set_target_properties(brickcast_manager_load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)

# The seed paper's real experiment at its scale (issue #16, tools/bench/paper_scale.sh): one run.
add_executable(brickcast_paper_run bench/paper_run.cpp)
target_link_libraries(brickcast_paper_run PRIVATE brickcast_manager brickcast_image_io CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(brickcast_paper_run PRIVATE BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BRICKCAST_EXE="$<TARGET_FILE:brickcast>")
add_dependencies(brickcast_paper_run brickcast)
set_target_properties(brickcast_paper_run PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)
