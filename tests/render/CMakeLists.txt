add_executable(brickcast_render_tests
  bricked_matches_reference_test.cpp
  scene_parser_test.cpp
  tile_test.cpp
  image_io_test.cpp
  colin27_render_test.cpp
  skipping_test.cpp
  extremes_test.cpp
  accuracy_study_test.cpp
  quality_choice_test.cpp
  ghost_reads_test.cpp
  preintegration_table_test.cpp
  shading_test.cpp
  preintegration_render_test.cpp
  simd_math_test.cpp
  domain_samples_test.cpp
  closed_form_oracle_test.cpp
  jitter_test.cpp
  macrocells_test.cpp
  simd_paths_test.cpp
)
target_include_directories(brickcast_render_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_render_tests PRIVATE
  brickcast_study brickcast_frame brickcast_agent_cpu brickcast_image_io brickcast_volume GTest::gtest_main)
gtest_discover_tests(brickcast_render_tests DISCOVERY_TIMEOUT 60)
target_compile_definitions(brickcast_render_tests PRIVATE BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
