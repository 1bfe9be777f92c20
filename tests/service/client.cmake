# vkrot::Client and the CLI's --remote / loadgen against a `vkrot serve` child
# (tests/service/client_test.cpp, loadgen_frames_test.cpp, shared_times_test.cpp). Included from tests/service/CMakeLists.txt.
add_executable(client_test client_test.cpp loadgen_frames_test.cpp shared_times_test.cpp)
target_include_directories(client_test PRIVATE "${PROJECT_SOURCE_DIR}/tests")
target_link_libraries(client_test PRIVATE vkrot_client vkrot_proto vkrot_reference vkrot_warnings GTest::gtest GTest::gtest_main)
target_compile_definitions(client_test PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>")
add_dependencies(client_test vkrot_cli)
gtest_discover_tests(client_test TEST_PREFIX "client." DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 180)

# The client's wire-level unary path against protobuf's parser (no server).
add_executable(client_wire_test wire_test.cpp)
target_include_directories(client_wire_test PRIVATE "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(client_wire_test PRIVATE vkrot_client vkrot_proto vkrot_warnings GTest::gtest GTest::gtest_main)
gtest_discover_tests(client_wire_test TEST_PREFIX "client." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
