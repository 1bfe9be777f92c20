# Compute kernels, compiled and validated at build time and embedded as headers (vkrot_spirv).
add_library(vkrot_spirv INTERFACE)
target_include_directories(vkrot_spirv INTERFACE
  "${CMAKE_CURRENT_BINARY_DIR}/spirv"   # <kernel>.spv.h
  "${CMAKE_CURRENT_SOURCE_DIR}")        # interface.h

set(VKROT_KERNELS
  rotate_quat.comp
  rotate_quat_each.comp
  rotate_axis_angle.comp
  rotate_axis_angle_each.comp
  slerp_each.comp
  slerp_arc.comp
  compose_each.comp
  compose_right.comp
  transform_rigid.comp
  deskew.comp)
# Rotation maths, one list per group (src/gpu/kernel.hpp has the matching VKROT_*_KERNELS).
# Batched conversions and element-wise operations.
set(VKROT_CONVERT_KERNELS convert_rotation.comp quat_pair.comp)

# Interpolation along a trajectory.
set(VKROT_TRAJECTORY_KERNELS
  keyframe_slerp.comp
  deskew_keyframes.comp
  rotation_spline.comp
  squad_keyframes.comp)

# Reductions: mean rotation and alignment.
set(VKROT_REDUCE_KERNELS reduce_mean.comp reduce_pairs.comp)

list(APPEND VKROT_KERNELS ${VKROT_CONVERT_KERNELS} ${VKROT_TRAJECTORY_KERNELS} ${VKROT_REDUCE_KERNELS})

# Variants for devices of type CPU (lavapipe), chosen per kernel by src/gpu/kernel.cpp; they share
# cpu_point_kernel.glsl. Kernels without one run their plain form everywhere.
set(VKROT_CPU_KERNELS
  rotate_quat_cpu.comp
  rotate_quat_each_cpu.comp
  rotate_axis_angle_cpu.comp
  rotate_axis_angle_each_cpu.comp)

add_custom_target(vkrot_shaders)
foreach(kernel IN LISTS VKROT_KERNELS VKROT_CPU_KERNELS)
  vkrot_add_shader(vkrot_shaders ${kernel})
endforeach()
# Multi-call variants of the plain kernels (<kernel>_multi): many small calls in one dispatch,
# each call's header and parameters read from a table (kernel_common.glsl, VKROT_MULTI_CALL).
foreach(kernel IN LISTS VKROT_KERNELS)
  vkrot_add_shader(vkrot_shaders ${kernel} SUFFIX multi DEFINE VKROT_MULTI_CALL)
endforeach()
add_dependencies(vkrot_spirv vkrot_shaders)

# `vkrot selftest` (src/selftest): every GLSL library function and the driver builtins it relies
# on, one per dispatch (selftest_interface.h is its contract with the host).
vkrot_add_shader(vkrot_shaders selftest_glsl.comp)

# vkrot::glsl: the GLSL library other projects' shaders include as "vkrot/<file>.glsl" (with -I on
# this target's include directory; vkrot_add_shaders does that). In the build tree the files are
# copied to <build>/glsl/vkrot/ (again whenever they change); installed to
# <prefix>/share/vkrot/glsl/vkrot/.
# One concern per file (each includes what it needs; quat.glsl includes the first five):
# algebra, rotation of vectors, Rodrigues, atan2/sinc, slerp/nlerp, conversions, keyframes.
set(VKROT_GLSL_LIBRARY
  quat.glsl
  quat_algebra.glsl
  quat_rotate.glsl
  quat_rodrigues.glsl
  quat_trig.glsl
  quat_slerp.glsl
  quat_convert.glsl
  quat_trajectory.glsl)
set(VKROT_GLSL_BUILD_DIR "${PROJECT_BINARY_DIR}/glsl" PARENT_SCOPE)
foreach(file IN LISTS VKROT_GLSL_LIBRARY)
  configure_file(${file} "${PROJECT_BINARY_DIR}/glsl/vkrot/${file}" COPYONLY)
endforeach()
set(VKROT_GLSL_LIBRARY ${VKROT_GLSL_LIBRARY} PARENT_SCOPE)
add_library(vkrot_glsl INTERFACE)
add_library(vkrot::glsl ALIAS vkrot_glsl)
set_target_properties(vkrot_glsl PROPERTIES EXPORT_NAME glsl)
target_include_directories(vkrot_glsl INTERFACE
  "$<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/glsl>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_DATADIR}/vkrot/glsl>")
