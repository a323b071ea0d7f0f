include(GoogleTest)
# One test executable per module, each in its own folder. A listed folder that is missing is
# a configuration error, never a suite silently skipped.
foreach(dir io scheduler volume scene render frame vulkan distributed)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    message(FATAL_ERROR "tests/${dir}/CMakeLists.txt is missing: every suite listed in tests/CMakeLists.txt must exist")
  endif()
  add_subdirectory(${dir})
endforeach()
