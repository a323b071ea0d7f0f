include(GoogleTest)
# One test executable per module, each in its own folder.
foreach(dir scheduler volume render frame vulkan distributed)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
