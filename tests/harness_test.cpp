// The test harness itself (tests/support/gpu_environment.hpp): a validation message that
// arrives while a test runs fails that test, whatever its fixture does in SetUp/TearDown, and a
// test that uses the device without the validation layer's callback fails. Checked by running
// this binary's probe tests (disabled by default) in a child process and reading its verdict.
#include <unistd.h>

#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/gpu_environment.hpp"

namespace vkrot::test {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

ValidationMessage injected(const char* text) {
  ValidationMessage m;
  m.severity = ValidationMessage::Severity::Error;
  m.text = text;
  return m;
}

// ---------------------------------------------------------------- probes, run in a child

// A fixture that overrides SetUp and TearDown without calling GpuTest's (the mistake the
// listener makes harmless).
class ForgetfulFixture : public GpuTest {
 protected:
  void SetUp() override {}
  void TearDown() override {}
};

TEST_F(ForgetfulFixture, DISABLED_ProbeGetsAMessage) {
  ASSERT_NE(gpu().backend(), Backend::Cpu);
  GpuEnvironment::record(injected("probe: injected message"));
}

TEST(HarnessProbe, DISABLED_PlainTestGetsAMessage) {
  GpuEnvironment::record(injected("probe: injected message"));
}

TEST_F(ForgetfulFixture, DISABLED_ProbeIsClean) {
  std::vector<glm::vec3> p(10, glm::vec3(1, 2, 3));
  gpu().rotate(ref::quatFromWxyz(1.0f, 0.0f, 0.0f, 0.0f), p);
}

struct Child {
  int status = -1;
  std::string output;
};

// Runs this binary with the probe `filter` (and `env` prefixed to the command line).
Child runProbe(const std::string& filter, const std::string& env = "") {
  std::array<char, 4096> self{};
  const ssize_t n = ::readlink("/proc/self/exe", self.data(), self.size() - 1);
  EXPECT_GT(n, 0);
  const std::string cmd = env + " '" + std::string(self.data()) +
                          "' --gtest_also_run_disabled_tests --gtest_filter='" + filter + "' 2>&1";
  Child c;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) {
    ADD_FAILURE() << "popen failed: " << cmd;
    return c;
  }
  std::array<char, 4096> buf{};
  while (std::size_t got = std::fread(buf.data(), 1, buf.size(), pipe)) c.output.append(buf.data(), got);
  c.status = ::pclose(pipe);
  return c;
}

// ---------------------------------------------------------------- the checks

TEST(Harness, AMessageFailsTheTestEvenIfItsFixtureSkipsGpuTest) {
  const Child c = runProbe("ForgetfulFixture.DISABLED_ProbeGetsAMessage");
  EXPECT_TRUE(WIFEXITED(c.status) && WEXITSTATUS(c.status) != 0) << c.output;
  EXPECT_THAT(c.output, HasSubstr("validation error: probe: injected message")) << c.output;
  EXPECT_THAT(c.output, HasSubstr("[  FAILED  ] ForgetfulFixture.DISABLED_ProbeGetsAMessage"));
}

TEST(Harness, AMessageFailsATestWithNoFixtureAtAll) {
  const Child c = runProbe("HarnessProbe.DISABLED_PlainTestGetsAMessage");
  EXPECT_TRUE(WIFEXITED(c.status) && WEXITSTATUS(c.status) != 0) << c.output;
  EXPECT_THAT(c.output, HasSubstr("[  FAILED  ] HarnessProbe.DISABLED_PlainTestGetsAMessage"));
}

TEST(Harness, ACleanDeviceTestPasses) {
  // The control: the same fixture with no message passes, so the failures above are the
  // listener's verdict and not the child's setup.
  const Child c = runProbe("ForgetfulFixture.DISABLED_ProbeIsClean");
  EXPECT_EQ(c.status, 0) << c.output;
  EXPECT_THAT(c.output, Not(HasSubstr("FAILED"))) << c.output;
}

TEST(Harness, ADeviceTestWithoutTheValidationLayerFails) {
  // VK_LAYER_PATH replaces the loader's search path for explicit layers, so the child finds no
  // validation layer and runs the device without it.
  const Child c = runProbe("ForgetfulFixture.DISABLED_ProbeIsClean", "VK_LAYER_PATH=/nonexistent");
  EXPECT_THAT(c.output, HasSubstr("validation layer NOT INSTALLED")) << c.output;
  EXPECT_TRUE(WIFEXITED(c.status) && WEXITSTATUS(c.status) != 0) << c.output;
  EXPECT_THAT(c.output, HasSubstr("without the validation layer's callback")) << c.output;
}

TEST(Harness, TheVerdictTakesTheMessages) {
  GpuEnvironment::record(injected("in-process injected message"));
  const auto problems = GpuEnvironment::deviceProblems();
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_THAT(problems[0], HasSubstr("in-process injected message"));
  EXPECT_TRUE(GpuEnvironment::deviceProblems().empty()) << "the messages were taken";
  EXPECT_FALSE(GpuEnvironment::usedDevice()) << "this test has not touched the device";
}

}  // namespace
}  // namespace vkrot::test
