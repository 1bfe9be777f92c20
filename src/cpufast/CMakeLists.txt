# The CPU fast path (vkrot_cpufast): every kernel as a SIMD loop with Highway's run-time dispatch
# (foreach_target: one copy per instruction set, the best one picked on the running CPU) over a
# persistent thread pool. No Vulkan. Instruction-set flags come from Highway's per-target
# attributes only; nothing here adds -march.
find_package(hwy REQUIRED)
find_package(Threads REQUIRED)

add_library(vkrot_cpufast STATIC
  bandwidth.cpp
  point_kernels.cpp
  convert_kernels.cpp
  convert_simd.cpp
  quat_kernels.cpp
  reduce_kernels.cpp
  trajectory_kernels.cpp
  spline_kernels.cpp
  thread_pool.cpp)
target_include_directories(vkrot_cpufast PUBLIC
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src;${PROJECT_SOURCE_DIR}/src/include>")
target_link_libraries(vkrot_cpufast PUBLIC vkrot_reference glm::glm hwy::hwy Threads::Threads
  PRIVATE $<BUILD_INTERFACE:vkrot_warnings>)
# Same formulas, same bits on every target and as the scalar reference (built the same way): no
# a*b+c contracted into FMA, which only some targets have.
target_compile_options(vkrot_cpufast PRIVATE -ffp-contract=off)
