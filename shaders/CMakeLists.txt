# GLSL compute shaders, compiled to SPIR-V at build time and embedded in the binary: each .comp
# becomes a generated header holding a uint32_t array (glslangValidator --vn), compiled into
# embedded_spirv.cpp. A shader compile error fails the build.
set(shader_includes
  ${CMAKE_CURRENT_SOURCE_DIR}/shader_interface.h
  ${CMAKE_CURRENT_SOURCE_DIR}/sampling.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/tile_encoding.glsl
)
set(generated_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(generated_headers)
foreach(name render_brick composite_tile)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${name}.comp)
  set(out ${generated_dir}/${name}_spv.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${generated_dir}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 --vn ${name}_spv -o ${out} ${src}
    DEPENDS ${src} ${shader_includes}
    COMMENT "glslang: ${name}.comp -> SPIR-V"
    VERBATIM)
  list(APPEND generated_headers ${out})
endforeach()

add_library(brickcast_shaders STATIC embedded_spirv.cpp ${generated_headers})
target_include_directories(brickcast_shaders PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${generated_dir})
