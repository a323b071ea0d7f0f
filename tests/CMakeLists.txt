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

# Every header compiles on its own (issue #9), with this build's flags.
add_test(NAME Architecture.EveryHeaderCompilesOnItsOwn
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/check_headers.py ${CMAKE_BINARY_DIR})
# Alone, on both cores: two compilers beside the viewer's timing tests would make them miss.
set_tests_properties(Architecture.EveryHeaderCompilesOnItsOwn PROPERTIES RUN_SERIAL TRUE ENVIRONMENT "JOBS=2")

# Installed and moved, the binary still finds its shipped files (host/io/data_files.h).
add_test(NAME Install.AMovedInstallRunsItsPlotScript
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)

# The C++ sources follow .clang-format.
add_test(NAME Style.SourcesFollowClangFormat COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_format.sh)
