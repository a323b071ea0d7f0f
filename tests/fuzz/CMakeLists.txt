# libFuzzer harnesses, one per parser (tools/fuzz.sh builds and runs them). Configured only with
# -DBRICKCAST_FUZZ=ON -DBRICKCAST_SANITIZE=ON and clang, in a build folder of its own (build-fuzz):
# the libraries below are compiled there with coverage instrumentation and sanitizers. The CPU-only
# test suites are built in the same folder for CI's ASan + UBSan run (tools/run_tests.sh), so each
# library is compiled once for both; the ASan runtime supplies the coverage hooks they call.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "BRICKCAST_FUZZ needs clang: configure with CC=clang CXX=clang++")
endif()
if(NOT BRICKCAST_SANITIZE)
  message(FATAL_ERROR "BRICKCAST_FUZZ needs -DBRICKCAST_SANITIZE=ON (the suites built beside the harnesses link the sanitizers' runtime)")
endif()

# UBSan aborts on its first report so that libFuzzer keeps the input (by default it goes on).
set(brickcast_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# Only what some harness links: coverage + sanitizers, no libFuzzer main.
foreach(lib brickcast_io brickcast_scheduler brickcast_volume brickcast_render brickcast_protocol)
  if(TARGET ${lib})
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link
      -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/coverage_ignorelist.txt ${brickcast_fuzz_sanitizers})
  endif()
endforeach()

# Debian's ITK headers refuse clang unless told the compiler's features (itk_clang_shim.h).
set_source_files_properties(${PROJECT_SOURCE_DIR}/host/volume/itk_volume_source.cpp DIRECTORY ${PROJECT_SOURCE_DIR}/host
  PROPERTIES COMPILE_OPTIONS "-include;${CMAKE_CURRENT_SOURCE_DIR}/itk_clang_shim.h")

add_custom_target(brickcast_fuzz)
# fuzz_NAME from NAME.cpp, linked to the smallest set of brickcast libraries it needs.
function(brickcast_fuzzer name)
  add_executable(fuzz_${name} ${name}.cpp fuzz_support.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${brickcast_fuzz_sanitizers})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${brickcast_fuzz_sanitizers})
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  add_dependencies(brickcast_fuzz fuzz_${name})
endfunction()

brickcast_fuzzer(protocol brickcast_protocol)
brickcast_fuzzer(survey_result brickcast_protocol brickcast_render)
brickcast_fuzzer(scene brickcast_render)
brickcast_fuzzer(range_cache brickcast_volume nlohmann_json::nlohmann_json)
brickcast_fuzzer(volume_header brickcast_volume)
brickcast_fuzzer(zarr_metadata brickcast_volume)
brickcast_fuzzer(page_message brickcast_render)
target_sources(fuzz_page_message PRIVATE ${PROJECT_SOURCE_DIR}/host/serve/page_messages.cpp)
