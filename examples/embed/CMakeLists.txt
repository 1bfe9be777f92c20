# vkrot on an application's own Vulkan device: the application's instance (validation layer on
# when installed, its own messenger), device, buffer, command buffer and fence; vkrot records
# into it. Run by ctest under synchronization validation; fails on any validation message.
add_executable(vkrot_embed_example main.cpp)
target_link_libraries(vkrot_embed_example PRIVATE vkrot Vulkan::Headers vkrot_warnings)
if(VKROT_BUILD_TESTS)
  add_test(NAME embed_example COMMAND vkrot_embed_example)
  set_tests_properties(embed_example PROPERTIES TIMEOUT 120 ENVIRONMENT
    "VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT")
endif()
