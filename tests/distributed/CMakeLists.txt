add_executable(brickcast_distributed_tests
  distributed_render_test.cpp
  misbehaving_agents_test.cpp
  curve_test.cpp
  slurm_test.cpp
  manager_memory_test.cpp
  hostile_peer_test.cpp
  hostile_manager_test.cpp
  cli_report_test.cpp
  camera_path_cli_test.cpp
  agent_costs_test.cpp
  brick_runs_test.cpp
  real_trace_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/scheduler/trace_checker.cpp
)
target_include_directories(brickcast_distributed_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_distributed_tests PRIVATE brickcast_manager brickcast_agent brickcast_image_io GTest::gtest_main ZLIB::ZLIB)
target_compile_definitions(brickcast_distributed_tests PRIVATE BRICKCAST_EXE="$<TARGET_FILE:brickcast>")
add_dependencies(brickcast_distributed_tests brickcast)
# Each test starts its own processes and binds its own port: they run one at a time.
gtest_discover_tests(brickcast_distributed_tests PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
