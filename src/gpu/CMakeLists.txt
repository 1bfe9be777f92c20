# The Vulkan host layer: instance/device, buffers, kernels, command recording. Knows nothing of
# the engine's API, reads no environment variable and decides no file path (the engine does). The Vulkan loader is loaded at run time (vk::raii::Context), so
# the CPU backend works on machines without libvulkan.
add_library(vkrot_gpu STATIC
  buffer.cpp
  commands.cpp
  context.cpp
  external_context.cpp
  descriptors.cpp
  kernel.cpp
  pipeline_cache.cpp
  runtime.cpp
  runtime_staged.cpp
  small_calls.cpp
  shared_device.cpp
  spirv_registry.cpp
  vk_error.cpp)
target_include_directories(vkrot_gpu PUBLIC
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src;${PROJECT_SOURCE_DIR}/src/include>")
target_link_libraries(vkrot_gpu PUBLIC Vulkan::Headers $<BUILD_INTERFACE:vkrot_spirv> ${CMAKE_DL_LIBS} PRIVATE $<BUILD_INTERFACE:vkrot_warnings>)
