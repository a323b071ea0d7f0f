add_executable(brickcast_frame_tests
  stripes_test.cpp
  brick_runs_test.cpp
  large_image_test.cpp
  png_stream_writer_test.cpp
)
target_include_directories(brickcast_frame_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_frame_tests PRIVATE
  brickcast_frame brickcast_agent_cpu brickcast_image_io brickcast_volume GTest::gtest_main)
target_compile_definitions(brickcast_frame_tests PRIVATE BRICKCAST_EXE="$<TARGET_FILE:brickcast>")
add_dependencies(brickcast_frame_tests brickcast)
gtest_discover_tests(brickcast_frame_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
