# vkrot_bench: one program that measures, in one run and side by side, the memory-bandwidth limit,
# the CPU peers (glm, Eigen, vkrot's scalar reference) and every vkrot path (each Vulkan device,
# and the CPU fast path once the library has Backend::CpuFast). See BENCHMARKS.md.
#
# Built with the project's normal flags (RelWithDebInfo: -O2 -g -DNDEBUG; no -march), so the peers
# are what a user of the same build would get. The flags are recorded in the program's output.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)

add_executable(vkrot_bench
  concurrency.cpp
  convert_rows.cpp
  maths_rows.cpp
  harness.cpp
  isa.cpp
  peers.cpp
  report.cpp
  spline_rows.cpp
  vkrot_bench.cpp)
target_include_directories(vkrot_bench PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
# vkrot_gpu (private headers under src/gpu) for the fixed costs measured below the Engine: an
# empty submit and fence wait.
target_link_libraries(vkrot_bench PRIVATE vkrot vkrot_gpu vkrot_cpufast Eigen3::Eigen nlohmann_json::nlohmann_json
  CLI11::CLI11 Threads::Threads vkrot_warnings)

# The peers built for this machine (bench/peers_native.cpp): the same glm and Eigen loops with
# -O3 -march=native, in a shared library of their own (hidden symbols, bound locally), so the
# portable and the native builds of glm's and Eigen's inline functions stay apart.
add_library(vkrot_bench_native_peers SHARED peers_native.cpp)
target_include_directories(vkrot_bench_native_peers PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(vkrot_bench_native_peers PRIVATE glm::glm Eigen3::Eigen vkrot_warnings)
target_compile_options(vkrot_bench_native_peers PRIVATE -O3 -march=native)
set_target_properties(vkrot_bench_native_peers PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_options(vkrot_bench_native_peers PRIVATE -Wl,-Bsymbolic)
target_link_libraries(vkrot_bench PRIVATE vkrot_bench_native_peers)

string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type_upper}}" bench_flags)
target_compile_definitions(vkrot_bench PRIVATE
  VKROT_VERSION="${PROJECT_VERSION}"
  VKROT_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  VKROT_BENCH_CXX_FLAGS="${bench_flags} -std=c++20 -Wall -Wextra -Wpedantic")

# The smoke test: tiny N, one repetition, every path checked against the reference, so the
# benchmark keeps building and running. Not a measurement.
if(VKROT_BUILD_TESTS)
  add_test(NAME vkrot_bench_quick COMMAND vkrot_bench --quick --json "${CMAKE_CURRENT_BINARY_DIR}/quick.json")
  set_tests_properties(vkrot_bench_quick PROPERTIES TIMEOUT 300 LABELS bench)
  add_test(NAME vkrot_bench_concurrency_quick COMMAND vkrot_bench --concurrency --quick)
  set_tests_properties(vkrot_bench_concurrency_quick PROPERTIES TIMEOUT 300 LABELS bench)
  add_test(NAME vkrot_bench_maths_quick COMMAND vkrot_bench --maths --quick)
  set_tests_properties(vkrot_bench_maths_quick PROPERTIES TIMEOUT 300 LABELS bench)
  add_test(NAME vkrot_bench_spline_quick COMMAND vkrot_bench --spline --quick)
  set_tests_properties(vkrot_bench_spline_quick PROPERTIES TIMEOUT 300 LABELS bench)
endif()

# Quick throughput probes; not built by default and not run by ctest:
#   cmake --build build --target cpufast_probe && build/bench/cpufast_probe
add_executable(cpufast_probe EXCLUDE_FROM_ALL cpufast_probe.cpp isa.cpp)
target_include_directories(cpufast_probe PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(cpufast_probe PRIVATE vkrot vkrot_cpufast glm::glm vkrot_warnings)
# -O3 for the probe alone, so that GCC vectorises the plain glm loops it compares against (no
# -march: the fast path dispatches by itself, and the glm loops get the x86-64 baseline).
target_compile_options(cpufast_probe PRIVATE -O3)
