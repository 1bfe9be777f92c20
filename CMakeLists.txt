cmake_minimum_required(VERSION 3.25)
project(vkrot VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries also go into the Python extension (python/), a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "vkrot builds out of source only: cmake -S . -B build")
endif()

option(VKROT_WERROR "Treat compiler warnings as errors" OFF)
option(VKROT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VKROT_BUILD_TESTS "Build the test suite" ON)
option(VKROT_FUZZ "Build the libFuzzer targets in fuzz/ (clang++ only; see scripts/fuzz.sh)" OFF)
option(VKROT_BUILD_BENCH "Build the benchmark (vkrot_bench; see BENCHMARKS.md)" ON)
option(VKROT_BUILD_EXAMPLES "Build examples/ (run by ctest when the tests are built)" ON)
option(VKROT_SERVICE "Build vkrot serve, the gRPC service, its clients and tests (gRPC, protobuf, prometheus-cpp)" ON)
option(VKROT_BUILD_PROBE "Build bench/vk_probe, the Vulkan kernel probe (not run by ctest)" ON)

add_library(vkrot_warnings INTERFACE)
target_compile_options(vkrot_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${VKROT_WERROR}>:-Werror>)
if(VKROT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(VKROT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VKROT_FUZZ=ON needs clang++: cmake -DCMAKE_CXX_COMPILER=clang++ ...")
  endif()
  # Coverage for libFuzzer everywhere, ASan and UBSan, every UB report fatal; the fuzz targets
  # themselves link with -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Vulkan 1.3 REQUIRED)
find_package(glm REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_program(SPIRV_VAL spirv-val REQUIRED)
include(cmake/Shaders.cmake)

add_subdirectory(shaders)
add_subdirectory(src/cpu)
add_subdirectory(src/cpufast)
add_subdirectory(src/gpu)
add_subdirectory(src/engine)
add_subdirectory(src/io)
add_subdirectory(src/pointcloud)
if(VKROT_SERVICE)
  add_subdirectory(proto)
  add_subdirectory(src/service)
  add_subdirectory(src/client)
endif()
add_subdirectory(src/cli)
if(VKROT_FUZZ)
  add_subdirectory(fuzz)
endif()

if(VKROT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The Python client package in the build tree and its tests (after the tests: registered with ctest).
add_subdirectory(python)

# After the tests, so that the examples are registered with ctest.
if(VKROT_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# After the tests, so that the benchmark's smoke test is registered with ctest.
if(VKROT_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Plain vs device-tuned kernels, memory paths and fixed costs in one run; see bench/vk_probe.cpp.
if(VKROT_BUILD_PROBE)
  add_executable(vk_probe bench/vk_probe.cpp)
  target_link_libraries(vk_probe PRIVATE vkrot vkrot_gpu vkrot_warnings)
  target_include_directories(vk_probe PRIVATE "${PROJECT_SOURCE_DIR}/src")
endif()
