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

add_custom_target(vkrot_shaders)
foreach(kernel IN LISTS VKROT_KERNELS)
  vkrot_add_shader(vkrot_shaders ${kernel})
endforeach()
add_dependencies(vkrot_spirv vkrot_shaders)
