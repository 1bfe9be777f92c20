// One Vulkan Engine per test binary (a GoogleTest Environment), with the Khronos validation
// layer on whenever it is installed. Validation messages of warning or error severity are
// collected, and the GpuTest fixture fails the test during which they arrived.
#pragma once

#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "vkrot/engine.hpp"

namespace vkrot::test {

class GpuEnvironment : public ::testing::Environment {
 public:
  void SetUp() override;
  void TearDown() override;

  // The shared engine, or nullptr when it could not be created (setupError() says why).
  static Engine* engine();
  static const std::string& setupError();
  static bool validationActive();

  // Validation messages received since the last call (thread-safe).
  static std::vector<ValidationMessage> takeMessages();
  // The callback every Engine made by the tests should use, so messages reach takeMessages().
  static void record(const ValidationMessage& message);
  // EngineOptions with the same device, validation and callback as the shared engine, and the
  // paths the environment asks for: VKROT_TEST_PLAIN_KERNELS=1 (forcePlainKernels),
  // VKROT_TEST_STAGING=1 (forceStaging), VKROT_TEST_NO_IMPORT=1 (hostImport off). ctest runs
  // the kernel tests once per path (tests/CMakeLists.txt).
  static EngineOptions options();
  // Those paths, in words.
  static std::string paths();
};

// Fixture for tests that use the device: fails when there is no device (never skips) and fails
// the test if validation reported anything while it ran.
class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  Engine& gpu() { return *GpuEnvironment::engine(); }
};

}  // namespace vkrot::test
