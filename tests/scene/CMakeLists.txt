add_executable(brickcast_scene_tests scene_limits_test.cpp camera_framing_test.cpp tf_sources_test.cpp info_command_test.cpp
  histogram_tf_test.cpp camera_path_test.cpp)
target_link_libraries(brickcast_scene_tests PRIVATE brickcast_render GTest::gtest_main)
# info_command_test runs the binary (info, tf export, render --stats).
target_compile_definitions(brickcast_scene_tests PRIVATE BRICKCAST_EXE="$<TARGET_FILE:brickcast>"
                                                    BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(brickcast_scene_tests brickcast)
gtest_discover_tests(brickcast_scene_tests DISCOVERY_TIMEOUT 60)
