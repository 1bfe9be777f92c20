# The public API (vkrot::Engine): validates calls, prepares uniforms in double, and runs them on
# the Vulkan layer, the CPU fast path or the CPU reference. Static by default; BUILD_SHARED_LIBS=ON
# makes libvkrot.so.<version> (SONAME libvkrot.so.<major>) exporting the public API only, with
# the internal libraries (vkrot_gpu, vkrot_cpufast, vkrot_reference) linked into it.
add_library(vkrot
  backends.cpp
  cpu_backend.cpp
  convert.cpp
  convert_exec.cpp
  double_points.cpp
  device_buffer.cpp
  engine.cpp
  environment.cpp
  future.cpp
  keyframe_calls.cpp
  ops.cpp
  record.cpp
  reduce.cpp
  reduce_exec.cpp
  spline.cpp
  spline_exec.cpp
  trajectory.cpp
  trajectory_exec.cpp
  uniforms.cpp)
add_library(vkrot::vkrot ALIAS vkrot)
set_target_properties(vkrot PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(vkrot PUBLIC
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src/include>" "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>"
  PRIVATE "${PROJECT_SOURCE_DIR}/src")
# The public headers include glm and vulkan_core.h (external.hpp, record.hpp).
target_link_libraries(vkrot PUBLIC glm::glm Vulkan::Headers
  PRIVATE vkrot_gpu vkrot_cpufast $<BUILD_INTERFACE:vkrot_warnings>)
if(BUILD_SHARED_LIBS)
  # The internal libraries are compiled with hidden symbols (CMAKE_CXX_VISIBILITY_PRESET); the
  # engine's and the reference's own files with default ones, since their functions take glm
  # types, which are hidden wherever glm is compiled hidden; exports.map then makes the engine's
  # internal namespaces local, so that the public API alone is exported.
  set_target_properties(vkrot vkrot_reference PROPERTIES CXX_VISIBILITY_PRESET default)
  target_link_options(vkrot PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map")
  set_property(TARGET vkrot APPEND PROPERTY LINK_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/exports.map")
  target_link_libraries(vkrot PRIVATE vkrot_reference)
else()
  target_link_libraries(vkrot PUBLIC vkrot_reference)
endif()
