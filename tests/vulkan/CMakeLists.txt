add_executable(brickcast_vulkan_tests
  vulkan_context_test.cpp
  vulkan_brick_renderer_test.cpp
  vulkan_compositor_test.cpp
  vulkan_frame_test.cpp
  vulkan_closed_form_oracle_test.cpp
  vulkan_macrocells_test.cpp
  renderers_test.cpp
)
target_include_directories(brickcast_vulkan_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_vulkan_tests PRIVATE
  brickcast_vulkan brickcast_renderers brickcast_frame brickcast_volume GTest::gtest_main)
# Lavapipe (mesa-vulkan-drivers) is found through the loader's default ICD directories; the
# tests ask for it by name so a GPU on the machine does not change what they run on.
gtest_discover_tests(brickcast_vulkan_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "BRICKCAST_TEST_VULKAN_DEVICE=llvmpipe")
