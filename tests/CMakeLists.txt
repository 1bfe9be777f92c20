find_package(GTest REQUIRED)
include(GoogleTest)

# vkrot_add_test(<name> LIBS <libs...> SOURCES <files...>)
# One GoogleTest binary, each of its test cases registered with ctest.
function(vkrot_add_test name)
  cmake_parse_arguments(arg "" "" "LIBS;SOURCES" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ${arg_LIBS} vkrot_warnings GTest::gtest GTest::gmock)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endfunction()

# The CPU reference against GLM and double precision (no Vulkan).
vkrot_add_test(reference_test LIBS vkrot_reference GTest::gtest_main
  SOURCES reference_test.cpp)
