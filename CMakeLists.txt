cmake_minimum_required(VERSION 3.25)
project(brickcast VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(BRICKCAST_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# No fused multiply-add: the reference and the brick renderers must round sample positions
# identically (host/render/grid_ray.h).
add_compile_options(-Wall -Wextra -ffp-contract=off)
if(BRICKCAST_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Beast: the viewer's HTTP and WebSocket (header-only)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)  # Debian's serial libhdf5
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)
find_package(GDCM REQUIRED)
find_package(ITK REQUIRED COMPONENTS ITKIOImageBase ITKIONIFTI ITKIONRRD ITKIOMeta)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(cppzmq REQUIRED)

enable_testing()

add_subdirectory(shaders)
add_subdirectory(scheduler)
add_subdirectory(host)
add_subdirectory(agent)
add_subdirectory(tests)
add_subdirectory(tools)

# libFuzzer harnesses (tests/fuzz, run by tools/fuzz.sh): clang only, in a build folder of
# their own (build-fuzz, with -DBRICKCAST_SANITIZE=ON), since they instrument the libraries they link.
option(BRICKCAST_FUZZ "Build the libFuzzer harnesses (needs CC=clang CXX=clang++)" OFF)
if(BRICKCAST_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
