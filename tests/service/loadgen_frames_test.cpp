// `vkrot loadgen --frame-streams`, the sustained OS1-128 stream count of the benchmark, against a
// real `vkrot serve` child (cpu-fast) over TCP loopback, the Unix socket and shared memory: it
// runs, checks the frames it gets back against the reference (a wrong result would be counted
// as a mismatch and make the exit non-zero), and reports the count. Whether a count keeps up
// with 100 ms depends on the machine, so only the report's shape is asserted, not the count.
#include <gtest/gtest.h>

#include <string>

#include "service/cli_child.hpp"
#include "service/client_suite.hpp"
#include "support/temp_dir.hpp"

namespace vkrot::test {
namespace {

class LoadgenFrames : public ClientServerSuite<LoadgenFrames> {
 public:
  static constexpr const char* kBackend = "cpu-fast";

 protected:

  // Runs one stream for half a second (after its untimed frames) over `remote`.
  static void expectOneStreamReported(const std::string& remote, bool shared, const char* path) {
    TempDir dir("vkrot-loadgen-frames");
    std::vector<std::string> args = {"loadgen", "--remote", remote, "--frame-streams", "1", "--duration", "0.5"};
    if (shared) args.push_back("--frame-shared");
    const Outcome r = runCli(args, dir.dir());
    EXPECT_TRUE(r.exited && r.code == 0) << r.describe() << r.out << r.err;
    EXPECT_NE(r.out.find("after 10 untimed frames"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1 stream(s): 5 frames"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("0 errors, 0 mismatches"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(std::string("largest OS1-128 stream count with per-stream p99 <= 100 ms over ") + path),
              std::string::npos)
        << r.out;
  }
};

TEST_F(LoadgenFrames, OverTcp) { expectOneStreamReported(server_->tcpAddress(), false, "TCP: "); }
TEST_F(LoadgenFrames, OverTheUnixSocket) {
  expectOneStreamReported(server_->unixAddress(), false, "Unix socket: ");
}
TEST_F(LoadgenFrames, OverSharedMemory) {
  expectOneStreamReported(server_->unixAddress(), true, "shared memory: ");
}

TEST_F(LoadgenFrames, SharedMemoryNeedsAUnixAddress) {
  TempDir dir("vkrot-loadgen-frames");
  const Outcome r = runCli({"loadgen", "--remote", server_->tcpAddress(), "--frame-streams", "1", "--frame-shared"},
                           dir.dir());
  EXPECT_TRUE(r.exited && r.code != 0) << r.describe();
  EXPECT_NE(r.err.find("--frame-shared: shared memory needs a unix: --remote address"), std::string::npos) << r.err;
}

TEST_F(LoadgenFrames, ADurationThatIsNotAboveZeroIsRefused) {
  TempDir dir("vkrot-loadgen-frames");
  for (const char* bad : {"0", "-1", "nan", "inf", "5x"}) {
    const Outcome r =
        runCli({"loadgen", "--remote", server_->unixAddress(), "--frame-streams", "1", "--duration", bad}, dir.dir());
    EXPECT_TRUE(r.exited && r.code == 2) << bad << ": " << r.describe();
    EXPECT_NE(r.err.find(std::string("--duration: expected a number of seconds above 0, got '") + bad + "'"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.out, "") << bad;
  }
}

}  // namespace
}  // namespace vkrot::test
