# The CPU fast path (vkrot_cpufast): every kernel as a SIMD loop with Highway's run-time dispatch
# (foreach_target: one copy per instruction set, the best one picked on the running CPU) over a
# persistent thread pool. No Vulkan. Instruction-set flags come from Highway's per-target
# attributes only; nothing here adds -march.
find_package(hwy REQUIRED)
find_package(Threads REQUIRED)

# Under VKROT_SANITIZE the SIMD kernels are built with ASan only, not UBSan: they are float
# arithmetic on vectors and loop indices (what UBSan checks is integer and pointer UB: shifts,
# overflow, null, alignment; not floats), and UBSan's checks on every Highway target cost a third
# of their compile time (46 s against 29 s for convert_simd.cpp). ASan still checks each load
# and store, the tails included.
if(VKROT_SANITIZE)
  add_compile_options(-fno-sanitize=undefined)
endif()

add_library(vkrot_cpufast STATIC
  bandwidth.cpp
  point_kernels.cpp
  convert_kernels.cpp
  convert_simd.cpp
  quat_kernels.cpp
  reduce_kernels.cpp
  trajectory_kernels.cpp
  spline_kernels.cpp
  spline_simd.cpp
  thread_pool.cpp)
# Highway's foreach_target sources include themselves once per target: never batched into a
# unity source (CMAKE_UNITY_BUILD).
set_source_files_properties(bandwidth.cpp point_kernels.cpp convert_simd.cpp quat_kernels.cpp
  reduce_kernels.cpp spline_simd.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(vkrot_cpufast PUBLIC
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src;${PROJECT_SOURCE_DIR}/src/include>")
target_link_libraries(vkrot_cpufast PUBLIC vkrot_reference glm::glm hwy::hwy Threads::Threads
  PRIVATE $<BUILD_INTERFACE:vkrot_warnings>)
# VKROT_SIMD_SKIP: Highway targets left out of the build (HWY_DISABLED_TARGETS), e.g.
# "HWY_SSSE3|HWY_SSE4". scripts/test.sh sets it for the ASan + UBSan build only, where each target
# of each kernel costs most of a minute to compile: its first suite has tested every target
# already. PUBLIC, so the tests that check which targets are compiled see the same set.
set(VKROT_SIMD_SKIP "" CACHE STRING "Highway targets not compiled (HWY_DISABLED_TARGETS bits)")
if(VKROT_SIMD_SKIP)
  target_compile_definitions(vkrot_cpufast PUBLIC "HWY_DISABLED_TARGETS=(${VKROT_SIMD_SKIP})")
endif()
# Same formulas, same bits on every target and as the scalar reference (built the same way): no
# a*b+c contracted into FMA, which only some targets have.
target_compile_options(vkrot_cpufast PRIVATE -ffp-contract=off)
