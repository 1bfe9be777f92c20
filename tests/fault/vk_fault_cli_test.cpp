// The vkrot tool under VK_LAYER_VKROT_fault (configured through environment variables, see
// tests/fault/vk_fault_layer.cpp), with VK_LAYER_KHRONOS_validation below it: for every call
// kind and result of kCases and every k that a small `vkrot rotate --backend vulkan` makes
// (counted first), the tool exits 4 with a message, writes no output file and leaves an
// existing target untouched, with nothing from validation on standard output; or, where the
// engine has a way round the failure, exits 0 with the same output bytes.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "fault/child_process.hpp"
#include "fault/fault_files.hpp"
#include "fault/vk_fault_cases.hpp"

namespace {

namespace fs = std::filesystem;
using namespace vkrot::test;

class VulkanFaultsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(kLayersEnabled);
    std::string pattern = (fs::temp_directory_path() / "vkrot-vkfault-cli-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    vkrot::test::writeWholeFile(dir_ / "in.ply", vkrot::test::binaryPly(3000));
    fs::create_directory(dir_ / "capture");
  }
  void TearDown() override { fs::remove_all(dir_); }

  vkrot::test::Outcome run(const char* call, long k, const char* result, bool probe = false) {
    vkrot::test::writeWholeFile(dir_ / "out.ply", "old\n");
    vkrot::test::ChildOptions o;
    o.argv = {VKROT_CLI_PATH,
              "rotate",
              "--backend",
              "vulkan",
              "--axis-angle-deg",
              "0,0,1,30",
              (dir_ / "in.ply").string(),
              "-o",
              (dir_ / "out.ply").string()};
    o.captureDir = dir_ / "capture";
    o.setEnv = {{"VKROT_VK_FAULT_LOG", (dir_ / "capture" / "layer.log").string()},
                {"VKROT_CACHE_DIR", cacheDir().string()}};
    if (call) {
      o.setEnv["VKROT_VK_FAULT_CALL"] = call;
      o.setEnv["VKROT_VK_FAULT_NTH"] = std::to_string(k);
      o.setEnv["VKROT_VK_FAULT_RESULT"] = result;
    }
    if (probe) o.setEnv["VKROT_VK_FAULT_PROBE"] = "1";
    fs::remove(dir_ / "capture" / "layer.log");
    return vkrot::test::runChild(o, std::chrono::seconds(60));
  }

  // "count CALL N" and "fault ..." lines of the layer's log.
  std::map<std::string, long> counts(int& faults) const {
    std::map<std::string, long> c;
    faults = 0;
    std::istringstream lines(vkrot::test::readWholeFile(dir_ / "capture" / "layer.log"));
    std::string word, name;
    long n = 0;
    std::string line;
    while (std::getline(lines, line)) {
      std::istringstream words(line);
      words >> word >> name >> n;
      if (word == "count") c[name] = n;
      if (word == "fault") ++faults;
    }
    return c;
  }

  fs::path dir_;
};

// In the tool too, validation (enabled by the environment alone there) is active below the
// fault layer, and what it reports goes to standard output, which the test below watches.
TEST_F(VulkanFaultsCli, ValidationSitsBelowTheFaultLayer) {
  const auto r = run(nullptr, 0, nullptr, true);
  EXPECT_TRUE(r.exited && r.code == 0) << r.describe() << ": " << r.err;
  EXPECT_NE(r.out.find("VUID-VkBufferCreateInfo-size-00912"), std::string::npos) << r.out;
}

TEST_F(VulkanFaultsCli, EveryFailureIsExitFourWithNoOutput) {
  const auto base = run(nullptr, 0, nullptr);
  ASSERT_TRUE(base.exited && base.code == 0) << base.describe() << ": " << base.err;
  EXPECT_EQ(base.out, "");
  const std::string expected = vkrot::test::readWholeFile(dir_ / "out.ply");
  int faults = 0;
  const auto total = counts(faults);
  ASSERT_EQ(total.size(), 6u) << "the layer was not loaded";
  std::string summary;
  for (const FaultCase& c : kCases) {
    Tally t;
    const long n = total.at(kKindNames[c.kind]);
    for (long k = 1; k <= n; ++k) {
      SCOPED_TRACE(std::string(kKindNames[c.kind]) + " #" + std::to_string(k) + " -> " +
                   c.resultName);
      const int failuresBefore =
          ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
      const auto r = run(kKindNames[c.kind], k, c.resultName);
      ++t.injected;
      counts(faults);
      EXPECT_EQ(faults, 1) << "the layer failed no call";
      EXPECT_FALSE(r.timedOut);
      EXPECT_EQ(r.out, "") << "validation or other output on stdout";
      if (r.exited && r.code == 0) {
        ++t.recovered;
        EXPECT_TRUE(vkrot::test::readWholeFile(dir_ / "out.ply") == expected);
      } else {
        ++t.thrown;
        EXPECT_TRUE(r.exited && r.code == 4) << r.describe() << ": " << r.err;
        EXPECT_NE(r.err.find("vkrot"), std::string::npos) << r.err;
        EXPECT_EQ(vkrot::test::readWholeFile(dir_ / "out.ply"), "old\n");
        EXPECT_EQ(vkrot::test::listing(dir_).size(), 3u)
            << vkrot::test::listingText(vkrot::test::listing(dir_));
      }
      const int failuresAfter =
          ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
      if (failuresAfter == failuresBefore) ++t.clean;
    }
    std::cout << "[ faults   ] vkrot rotate, " << kKindNames[c.kind] << " " << c.resultName << ": "
              << t.injected << " injected, " << t.thrown << " exit 4, " << t.recovered
              << " recovered, " << t.clean << " clean\n";
  }
}

}  // namespace
