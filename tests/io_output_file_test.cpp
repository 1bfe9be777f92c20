// io::OutputFile, the all-or-nothing output of vkrot_pointcloud's jobs and of the vkrot tool: a
// temporary file beside the target renamed over it on commit, nothing left otherwise, the
// target's mode and symbolic links kept, devices written in place, errors naming the file.
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "io/output_file.hpp"
#include "support/temp_dir.hpp"

namespace {

using vkrot::io::OutputFile;
using vkrot::test::ioError;
using Output = vkrot::test::TempDirTest;

void put(OutputFile& out, const std::string& text) {
  out.write(reinterpret_cast<const std::byte*>(text.data()), text.size());
}

TEST_F(Output, AppearsOnlyOnCommit) {
  const std::string target = path("out.ply");
  {
    OutputFile out(target);
    put(out, "ply\n");
    put(out, std::string(3 << 20, 'b'));
    EXPECT_FALSE(std::filesystem::exists(target));
    EXPECT_FALSE(out.startedStreaming());
    out.commit();
    EXPECT_EQ(out.bytesWritten(), 4u + (3u << 20));
  }
  EXPECT_EQ(contents(target), "ply\n" + std::string(3 << 20, 'b'));
  EXPECT_EQ(fileCount(), 1u);  // no temporary file left
}

TEST_F(Output, UncommittedOutputLeavesTheTargetUntouched) {
  const std::string target = path("out.xyz");
  write(target, "keep\n");
  {
    OutputFile out(target);
    put(out, std::string(3 << 20, 'y'));  // the temporary file grows
    EXPECT_EQ(fileCount(), out.unnamed() ? 1u : 2u);  // an O_TMPFILE file has no name
  }
  EXPECT_EQ(contents(target), "keep\n");
  EXPECT_EQ(fileCount(), 1u);
  {
    OutputFile out(path("new.xyz"));
    put(out, "x");
  }
  EXPECT_FALSE(std::filesystem::exists(path("new.xyz")));
  EXPECT_EQ(fileCount(), 1u);
}

TEST_F(Output, ReplacingKeepsTheTargetsMode) {
  const std::string target = path("out.xyz");
  write(target, "old\n");
  ASSERT_EQ(::chmod(target.c_str(), 0640), 0);
  OutputFile out(target);
  put(out, "new\n");
  out.commit();
  EXPECT_EQ(contents(target), "new\n");
  struct stat st {};
  ASSERT_EQ(::stat(target.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
}

TEST_F(Output, ReplacesWhatASymlinkPointsTo) {
  write(path("real.xyz"), "old\n");
  std::filesystem::create_symlink(path("real.xyz"), path("link.xyz"));
  OutputFile out(path("link.xyz"));
  put(out, "new\n");
  out.commit();
  EXPECT_TRUE(std::filesystem::is_symlink(path("link.xyz")));
  EXPECT_EQ(contents(path("real.xyz")), "new\n");
}

TEST_F(Output, WritesDevicesInPlaceAndStreamsStandardOutput) {
  OutputFile null("/dev/null");
  put(null, "discarded\n");
  EXPECT_TRUE(null.startedStreaming());  // nothing to take back
  null.commit();
  EXPECT_EQ(OutputFile("-").name(), "<stdout>");
  EXPECT_EQ(OutputFile("").name(), "<stdout>");
  EXPECT_TRUE(vkrot::io::isStdStream("-"));
  EXPECT_TRUE(vkrot::io::isStdStream(""));
  EXPECT_FALSE(vkrot::io::isStdStream("./-"));
}

TEST_F(Output, WriteErrorsNameTheFileAndTheReason) {
  const std::string inMissingDir = path("no/such/dir/out.xyz");
  EXPECT_EQ(ioError([&] { OutputFile out(inMissingDir); }),
            "cannot write '" + inMissingDir + "': No such file or directory");
  EXPECT_EQ(ioError([&] { OutputFile out(dir_.string()); }),
            "cannot write '" + dir_.string() + "': Is a directory");
  OutputFile full("/dev/full");
  EXPECT_EQ(ioError([&] { put(full, "x"); }), "cannot write '/dev/full': No space left on device");
}

}  // namespace
