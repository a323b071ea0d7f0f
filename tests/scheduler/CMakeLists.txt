add_executable(brickcast_scheduler_tests
  visibility_dag_test.cpp
  trace_checker.cpp
  trace_checker_test.cpp
  scheduler_test.cpp
  placement_test.cpp
  affinity_test.cpp
  simulator_test.cpp
)
target_link_libraries(brickcast_scheduler_tests PRIVATE brickcast_scheduler GTest::gtest_main)
target_compile_definitions(brickcast_scheduler_tests PRIVATE
  BRICKCAST_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../tools/scenarios")
gtest_discover_tests(brickcast_scheduler_tests)
