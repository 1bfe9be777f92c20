// One Vulkan Engine per test binary (a GoogleTest Environment), with the Khronos validation
// layer on whenever it is installed, and a test-event listener that holds every test to it:
// validation messages of warning or error severity that arrive while a test runs fail that test
// (whatever its fixture does in SetUp/TearDown), messages while the shared engine is made or
// destroyed fail the binary, and
// a test that used the device while the layer's callback was not installed fails.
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

  // The shared engine, or nullptr when it could not be created (setupError() says why). Calling
  // it marks the running test as a device test (see deviceProblems).
  static Engine* engine();
  static const std::string& setupError();
  // Whether the shared engine runs with the validation layer and its callback is record().
  static bool validationActive();

  // Validation messages received since the last call (thread-safe).
  static std::vector<ValidationMessage> takeMessages();
  // The callback every Engine made by the tests should use, so messages reach takeMessages().
  static void record(const ValidationMessage& message);
  // EngineOptions with the same device, validation and callback as the shared engine, and the
  // paths the environment asks for: VKROT_TEST_PLAIN_KERNELS=1 (forcePlainKernels),
  // VKROT_TEST_STAGING=1 (forceStaging), VKROT_TEST_NO_IMPORT=1 (hostImport off). ctest runs
  // the kernel tests once per path (tests/CMakeLists.txt). Marks the running test as a device
  // test.
  static EngineOptions options();
  // Those paths, in words.
  static std::string paths();

  // What the listener fails the running test for, taking the messages that arrived during it:
  // one line per validation message, and one if the test used the device (engine() or
  // options()) while validationActive() is false. Called by the listener at the end of every
  // test; callable from a test to check the verdict itself (tests/harness_test.cpp).
  static std::vector<std::string> deviceProblems();
  // Whether the running test has used the device so far.
  static bool usedDevice();
};

// Fixture for tests that use the device: fails when there is no device (never skips). The
// validation checks are the listener's, so a fixture overriding SetUp/TearDown keeps them.
class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override {}  // nothing to check here: the listener does it
  Engine& gpu() { return *GpuEnvironment::engine(); }
};

// The engine a backend-parameterised test runs on: the shared Vulkan engine (nullptr without a
// device), or the binary's shared Cpu / CpuFast engine (tests/support/engines.hpp).
Engine* engineFor(Backend backend);
// "Vulkan", "CpuFast", "Cpu": the suffix of a parameterised test's name.
std::string backendName(const ::testing::TestParamInfo<Backend>& info);

// Fixture for tests value-parameterised by backend: fails when the backend has no engine (no
// Vulkan device), never skips.
class BackendTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override;
  Engine& engine() { return *engineFor(GetParam()); }
  bool onVulkan() const { return GetParam() == Backend::Vulkan; }
};

}  // namespace vkrot::test
