// vkrot_pointcloud's progress callback: its last report (done) comes before the output is
// committed, so a callback that throws stops the job and leaves no output (what
// vkrot.transform_file relies on when a Python callback raises); earlier reports count up.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pointcloud/job.hpp"
#include "support/temp_dir.hpp"

namespace {

using vkrot::pointcloud::JobOptions;
using vkrot::pointcloud::Progress;
using vkrot::pointcloud::RigidSpec;
using vkrot::test::readFile;
using vkrot::test::TempDir;
using vkrot::test::writeFile;

vkrot::Engine& cpuEngine() {
  static vkrot::Engine engine([] {
    vkrot::EngineOptions o;
    o.backend = vkrot::Backend::Cpu;
    return o;
  }());
  return engine;
}

std::string xyzText(int n) {
  std::string text;
  for (int i = 0; i < n; ++i) text += std::to_string(i) + " 1 2\n";
  return text;
}

JobOptions job(const TempDir& dir, const std::string& output) {
  JobOptions o;
  o.input = (dir.dir() / "in.xyz").string();
  o.output = (dir.dir() / output).string();
  o.transform = RigidSpec{};
  o.chunkPoints = 64;
  return o;
}

TEST(PointcloudProgress, LastReportIsDoneWithEveryPoint) {
  TempDir dir;
  writeFile(dir.dir() / "in.xyz", xyzText(1000));
  std::vector<Progress> seen;
  JobOptions o = job(dir, "out.xyz");
  o.progress = [&](const Progress& p) { seen.push_back(p); };
  vkrot::pointcloud::run(cpuEngine(), o);
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(seen.back().done);
  EXPECT_EQ(seen.back().points, 1000u);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_LE(seen[i - 1].points, seen[i].points);
  EXPECT_EQ(readFile(dir.dir() / "out.xyz"), xyzText(1000));
}

TEST(PointcloudProgress, ACallbackThatThrowsAtTheEndLeavesNoOutput) {
  TempDir dir;
  writeFile(dir.dir() / "in.xyz", xyzText(1000));
  writeFile(dir.dir() / "old.xyz", "previous\n");
  for (const char* name : {"new.xyz", "old.xyz"}) {
    JobOptions o = job(dir, name);
    o.progress = [](const Progress& p) {
      if (p.done) throw std::runtime_error("stop");
    };
    EXPECT_THROW(vkrot::pointcloud::run(cpuEngine(), o), std::runtime_error) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.dir() / "new.xyz"));
  EXPECT_EQ(readFile(dir.dir() / "old.xyz"), "previous\n");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.dir())) ++files;
  EXPECT_EQ(files, 2u);  // in.xyz and old.xyz: no temporary file left
}

}  // namespace
