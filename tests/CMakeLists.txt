include(GoogleTest)
# One test executable per module, each in its own folder. A listed folder that is missing is
# a configuration error, never a suite silently skipped.
foreach(dir io scheduler volume scene protocol render frame vulkan distributed serve)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    message(FATAL_ERROR "tests/${dir}/CMakeLists.txt is missing: every suite listed in tests/CMakeLists.txt must exist")
  endif()
  add_subdirectory(${dir})
endforeach()

# The dependency direction (README "Layout"): a forbidden #include fails the tests.
add_test(NAME Architecture.IncludesFollowTheDependencyDirection
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/check_includes.py ${PROJECT_SOURCE_DIR})
