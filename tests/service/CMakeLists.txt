# The service tests: `vkrot serve` run as a child (server_process.hpp) and called over gRPC.
find_package(gRPC CONFIG REQUIRED)
add_executable(service_test service_test.cpp lifecycle_test.cpp stream_test.cpp tls_test.cpp device_lost_test.cpp shared_memory_test.cpp cloud_test.cpp decode_test.cpp
  fault_memory_test.cpp batch_metrics_test.cpp pending_memory_test.cpp pending_stream_test.cpp
  pending_cancel_test.cpp)
target_include_directories(service_test PRIVATE "${PROJECT_SOURCE_DIR}/tests")
target_link_libraries(service_test PRIVATE vkrot vkrot_service vkrot_proto gRPC::grpc++ vkrot_warnings
  GTest::gtest GTest::gtest_main)
target_compile_definitions(service_test PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>")
# The device-lost test loads tests/fault's Vulkan fault layer through its manifest's directory.
target_compile_definitions(service_test PRIVATE
  VKROT_VK_FAULT_LAYER_DIR="${PROJECT_BINARY_DIR}/tests/fault/vk_layer")
add_dependencies(service_test vkrot_cli vkrot_vk_fault_layer)
gtest_discover_tests(service_test TEST_PREFIX "service." DISCOVERY_TIMEOUT 120
  PROPERTIES TIMEOUT 120 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# The transport tests: listen addresses, the Unix listener, shared-memory regions, metrics.
include("${CMAKE_CURRENT_SOURCE_DIR}/transport.cmake")

# The C++ client, the CLI's --remote and loadgen against a real server.
include("${CMAKE_CURRENT_SOURCE_DIR}/client.cmake")

# The --max-pending-bytes gate on its own (no server).
add_executable(pending_gate_test pending_gate_test.cpp "${PROJECT_SOURCE_DIR}/src/service/pending_gate.cpp")
target_include_directories(pending_gate_test PRIVATE "${PROJECT_SOURCE_DIR}/src/service")
target_link_libraries(pending_gate_test PRIVATE vkrot_warnings GTest::gtest GTest::gtest_main)
gtest_discover_tests(pending_gate_test TEST_PREFIX "service." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# The shared precompiled header, where VKROT_TEST_PCH asks for it (cmake/TestPch.cmake).
vkrot_test_pch()
