# The public API (vkrot::Engine): validates calls, prepares uniforms in double, and runs them on
# the Vulkan layer, the CPU fast path or the CPU reference.
add_library(vkrot STATIC
  backends.cpp
  cpu_backend.cpp
  convert.cpp
  convert_exec.cpp
  double_points.cpp
  device_buffer.cpp
  engine.cpp
  environment.cpp
  future.cpp
  ops.cpp
  record.cpp
  reduce.cpp
  reduce_exec.cpp
  trajectory.cpp
  trajectory_exec.cpp
  uniforms.cpp)
target_include_directories(vkrot PUBLIC "${PROJECT_SOURCE_DIR}/src/include" PRIVATE "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(vkrot PUBLIC vkrot_reference glm::glm PRIVATE vkrot_gpu vkrot_cpufast vkrot_warnings)
