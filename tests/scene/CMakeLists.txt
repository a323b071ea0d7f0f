add_executable(brickcast_scene_tests scene_limits_test.cpp camera_framing_test.cpp tf_sources_test.cpp
  histogram_tf_test.cpp camera_path_test.cpp)
target_link_libraries(brickcast_scene_tests PRIVATE brickcast_render GTest::gtest_main)
target_compile_definitions(brickcast_scene_tests PRIVATE BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(brickcast_scene_tests DISCOVERY_TIMEOUT 60)

# The commands' tests run the binary (info, tf export, render --stats). A suite of their own, so
# that the scene suite's sanitizer pass (tools/run_tests.sh) needs no ASan build of the binary.
add_executable(brickcast_scene_cli_tests info_command_test.cpp volume_input_cli_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/volume/dicom_writer.cpp ${PROJECT_SOURCE_DIR}/tests/volume/hdf5_writer.cpp)
# The volume-input test writes HDF5 and DICOM with the libraries themselves.
target_link_libraries(brickcast_scene_cli_tests PRIVATE brickcast_render GTest::gtest_main PkgConfig::HDF5 gdcmMSFF)
target_compile_definitions(brickcast_scene_cli_tests PRIVATE BRICKCAST_EXE="$<TARGET_FILE:brickcast>"
                                                        BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(brickcast_scene_cli_tests brickcast)
gtest_discover_tests(brickcast_scene_cli_tests DISCOVERY_TIMEOUT 60)
