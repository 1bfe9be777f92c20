# VKROT_TEST_PCH: the test programs share one precompiled header (GoogleTest, Vulkan-Hpp, GLM and
# the standard headers they all use), which halves the compile time of a test source (engine_test
# under ASan: 14.3 s against 8.4 s). scripts/test.sh turns it on for the sanitizer builds only:
# its first suite's build, with warnings as errors, compiles every source as it is written.
option(VKROT_TEST_PCH "Compile the tests with one shared precompiled header (faster sanitizer builds)" OFF)

# vkrot_test_pch(): with VKROT_TEST_PCH, each GoogleTest program defined so far in the calling
# directory reuses the precompiled header of vkrot_test_pch_owner, a program made for it with the
# tests' own flags (GCC uses a precompiled header only when the flags it was made with match, and
# CMake's -Winvalid-pch makes a mismatch an error under -Werror).
function(vkrot_test_pch)
  if(NOT VKROT_TEST_PCH)
    return()
  endif()
  if(NOT TARGET vkrot_test_pch_owner)
    file(WRITE "${PROJECT_BINARY_DIR}/test_pch_owner.cpp" "int main() { return 0; }\n")
    add_executable(vkrot_test_pch_owner "${PROJECT_BINARY_DIR}/test_pch_owner.cpp")
    target_link_libraries(vkrot_test_pch_owner PRIVATE vkrot_warnings GTest::gtest GTest::gmock)
    target_compile_options(vkrot_test_pch_owner PRIVATE -pthread)
    target_precompile_headers(vkrot_test_pch_owner PRIVATE
      <gmock/gmock.h> <gtest/gtest.h> <vulkan/vulkan_raii.hpp> <glm/glm.hpp> <glm/gtc/quaternion.hpp>
      <algorithm> <array> <chrono> <cmath> <cstdint> <cstring> <filesystem> <functional> <map>
      <memory> <random> <span> <string> <thread> <vector>)
  endif()
  get_directory_property(targets BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    get_target_property(libs ${t} LINK_LIBRARIES)
    if(type STREQUAL "EXECUTABLE" AND NOT t STREQUAL "vkrot_test_pch_owner" AND "GTest::gtest" IN_LIST libs)
      target_precompile_headers(${t} REUSE_FROM vkrot_test_pch_owner)
      # -pthread everywhere: the gRPC tests get it from their libraries, and GCC refuses a
      # precompiled header made with _REENTRANT defined differently.
      target_compile_options(${t} PRIVATE -pthread)
    endif()
  endforeach()
endfunction()
