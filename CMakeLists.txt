cmake_minimum_required(VERSION 3.25)
project(vkrot VERSION 0.1.0 LANGUAGES CXX)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries also go into the Python extension (python/), a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "vkrot builds out of source only: cmake -S . -B build")
endif()

# Built as a part of another project (add_subdirectory, FetchContent): the library, vkrot::glsl
# and vkrot_add_shaders only, unless asked for; as the top-level project: everything.
set(vkrot_top ${PROJECT_IS_TOP_LEVEL})
# The test suite, the bench and the probe use vkrot's internal libraries beside vkrot itself,
# which only the static library allows (a shared libvkrot hides them).
if(BUILD_SHARED_LIBS)
  set(vkrot_top OFF)
endif()
option(VKROT_WERROR "Treat compiler warnings as errors" OFF)
option(VKROT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VKROT_BUILD_TESTS "Build the test suite (static library only)" ${vkrot_top})
option(VKROT_FUZZ "Build the libFuzzer targets in fuzz/ (clang++ only; see scripts/fuzz.sh)" OFF)
option(VKROT_BUILD_BENCH "Build the benchmark (vkrot_bench; see BENCHMARKS.md)" ${vkrot_top})
option(VKROT_BUILD_EXAMPLES "Build examples/ (run by ctest when the tests are built)" ${vkrot_top})
option(VKROT_SERVICE "Build vkrot serve, the gRPC service, its clients and tests (gRPC, protobuf, prometheus-cpp)" ${vkrot_top})
option(VKROT_BUILD_PROBE "Build bench/vk_probe, the Vulkan kernel probe (not run by ctest)" ${vkrot_top})
option(VKROT_BUILD_CLI "Build the vkrot command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(VKROT_INSTALL "Generate the install rules (cmake --install, the CMake package, CPack)" ${PROJECT_IS_TOP_LEVEL})
if(BUILD_SHARED_LIBS AND (VKROT_BUILD_TESTS OR VKROT_BUILD_BENCH OR VKROT_BUILD_PROBE OR VKROT_FUZZ))
  message(FATAL_ERROR "BUILD_SHARED_LIBS=ON builds the library, the CLI and the package only: the "
    "tests, bench, probe and fuzzers link vkrot's internal libraries, which the shared library hides. "
    "Configure them in a static build (the default), or pass -DVKROT_BUILD_TESTS=OFF "
    "-DVKROT_BUILD_BENCH=OFF -DVKROT_BUILD_PROBE=OFF.")
endif()
# A shared libvkrot exports its public API only: the internal static libraries it is made of are
# compiled with hidden symbols, and src/engine/exports.map makes the engine's internals local.
if(BUILD_SHARED_LIBS)
  set(CMAKE_CXX_VISIBILITY_PRESET hidden)
  set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
endif()

add_library(vkrot_warnings INTERFACE)
target_compile_options(vkrot_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${VKROT_WERROR}>:-Werror>)
# CMAKE_UNITY_BUILD=ON (scripts/test.sh's sanitizer builds and the add_subdirectory consumer test:
# each library's sources compiled as a few batches, the Vulkan-Hpp and gRPC headers parsed once
# per batch instead of once per file). GCC then sees a source's own types in an anonymous
# namespace as if from a header and warns (-Wsubobject-linkage) where a class of the same file
# holds them; within one batch that warning has no meaning.
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(vkrot_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Wno-subobject-linkage>)
endif()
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
# vkrot_add_shaders(): other projects' shaders that include vkrot's GLSL library (also installed).
include(cmake/vkrotAddShaders.cmake)

add_subdirectory(shaders)
add_subdirectory(src/cpu)
add_subdirectory(src/cpufast)
add_subdirectory(src/gpu)
add_subdirectory(src/engine)
# The file readers and writers and the file-to-file jobs: for the CLI, the service and the tests.
if(VKROT_BUILD_CLI OR VKROT_SERVICE OR VKROT_BUILD_TESTS)
  add_subdirectory(src/io)
  add_subdirectory(src/pointcloud)
endif()
if(VKROT_SERVICE)
  add_subdirectory(proto)
  add_subdirectory(src/service)
  add_subdirectory(src/client)
endif()
if(VKROT_BUILD_CLI)
  add_subdirectory(src/selftest)  # vkrot selftest (above engine and gpu)
  add_subdirectory(src/cli)
endif()
if(VKROT_FUZZ)
  add_subdirectory(fuzz)
endif()

if(VKROT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The Python client package in the build tree and its tests (after the tests: registered with ctest).
if(VKROT_BUILD_CLI)
  add_subdirectory(python)
endif()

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

# cmake --install, the CMake package (vkrotConfig.cmake), vkrot.pc, the man page and the .deb.
if(VKROT_INSTALL)
  include(cmake/Install.cmake)
endif()
