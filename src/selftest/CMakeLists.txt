# vkrot_selftest: `vkrot selftest`, the device self-test. Above the engine and the Vulkan layer:
# the kernels through the public Engine API, the GLSL library through its own shader
# (shaders/selftest_glsl.comp, embedded) on a gpu::Context. Its header has no Vulkan type.
add_library(vkrot_selftest STATIC
  glsl_cases_builtin.cpp
  glsl_cases_common.cpp
  glsl_cases_convert.cpp
  glsl_cases_quat.cpp
  glsl_runner.cpp
  kernel_cases.cpp
  kernel_cases_maths.cpp
  report.cpp
  selftest.cpp)
target_include_directories(vkrot_selftest PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(vkrot_selftest PUBLIC vkrot PRIVATE vkrot_gpu vkrot_spirv vkrot_reference vkrot_warnings)
# The references are long double: keep the compiler from contracting them into float FMAs
# (nothing here is float arithmetic that the shaders' results depend on).
target_compile_options(vkrot_selftest PRIVATE -ffp-contract=off)
