# Fault injection (issue: nothing left behind, every failure path exercised). Each test here
# runs small jobs, a few thousand points, so that the whole group stays within a minute or two.
enable_language(C)

# file_faults: the LD_PRELOAD shim that fails the k-th file operation of a job. Never built with
# the sanitizers itself: it is preloaded behind their runtime (child_process.hpp).
add_library(vkrot_file_faults SHARED file_faults.c)
set_target_properties(vkrot_file_faults PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden)
target_compile_options(vkrot_file_faults PRIVATE -fno-sanitize=all)
target_link_options(vkrot_file_faults PRIVATE -fno-sanitize=all)
target_link_libraries(vkrot_file_faults PRIVATE vkrot_warnings)

# vkrot_fault_test(<name> SOURCES <files...> [LIBS <libs...>]): a GoogleTest binary whose tests
# are registered as fault.<test>, each bounded to 120 s.
function(vkrot_fault_test name)
  cmake_parse_arguments(arg "" "" "LIBS;SOURCES" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  target_link_libraries(${name} PRIVATE ${arg_LIBS} vkrot_warnings GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>"
    VKROT_FILE_FAULTS_PATH="$<TARGET_FILE:vkrot_file_faults>")
  add_dependencies(${name} vkrot_cli vkrot_file_faults)
  gtest_discover_tests(${name} TEST_PREFIX "fault." DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 120)
endfunction()

# Signals during `vkrot rotate -o`: no temporary file left, the old target untouched.
vkrot_fault_test(signal_test SOURCES signal_test.cpp)
# Every open/read/write/fsync/mmap/link/rename of small jobs failed in turn.
vkrot_fault_test(file_fault_test SOURCES file_fault_test.cpp)

# VK_LAYER_VKROT_fault: the test-only Vulkan layer that fails the k-th call of a kind, and its
# manifest, generated into the build tree only (found through VK_ADD_LAYER_PATH).
add_library(vkrot_vk_fault_layer SHARED vk_fault_layer.cpp)
set_target_properties(vkrot_vk_fault_layer PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden)
target_link_libraries(vkrot_vk_fault_layer PRIVATE Vulkan::Headers vkrot_warnings)
set(vkrot_layer_dir "${CMAKE_CURRENT_BINARY_DIR}/vk_layer")
file(GENERATE OUTPUT "${vkrot_layer_dir}/VkLayer_vkrot_fault.json" CONTENT [=[
{
  "file_format_version": "1.1.2",
  "layer": {
    "name": "VK_LAYER_VKROT_fault",
    "type": "GLOBAL",
    "library_path": "$<TARGET_FILE:vkrot_vk_fault_layer>",
    "api_version": "1.3.239",
    "implementation_version": "1",
    "description": "vkrot tests: fails the k-th Vulkan call of a kind"
  }
}
]=])

add_executable(vk_fault_test vk_fault_test.cpp vk_fault_cli_test.cpp)
target_include_directories(vk_fault_test PRIVATE "${PROJECT_SOURCE_DIR}/tests")
target_link_libraries(vk_fault_test PRIVATE vkrot vkrot_warnings GTest::gtest GTest::gtest_main ${CMAKE_DL_LIBS})
target_compile_definitions(vk_fault_test PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>"
  VKROT_VK_FAULT_LAYER_PATH="$<TARGET_FILE:vkrot_vk_fault_layer>"
  VKROT_VK_FAULT_LAYER_DIR="${vkrot_layer_dir}")
add_dependencies(vk_fault_test vkrot_cli vkrot_vk_fault_layer)
# The test sets VK_ADD_LAYER_PATH and VK_INSTANCE_LAYERS itself (gtest_discover_tests splits a
# list of ENVIRONMENT values into separate properties, so only the first would arrive).
gtest_discover_tests(vk_fault_test TEST_PREFIX "fault." DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 300)

# The shared precompiled header, where VKROT_TEST_PCH asks for it (cmake/TestPch.cmake).
vkrot_test_pch()
