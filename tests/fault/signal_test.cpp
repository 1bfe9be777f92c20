// Nothing left behind when a signal ends `vkrot rotate -o OUT`: SIGINT, SIGTERM and SIGHUP at
// several points of a run (before any input, within the input, once output bytes exist, just
// before the end), for PLY -> PLY over an existing target and XYZ -> PLY (points spooled in
// $TMPDIR) to a new one, with O_TMPFILE and as on a file system without it (the file_faults
// shim makes O_TMPFILE fail with EOPNOTSUPP, so named temporary files and the signal handler
// that removes them are used). The tool must end by the signal itself, leave no temporary file
// beside the target or in $TMPDIR, and leave an existing target untouched. SIGKILL, which no
// handler sees, must leave nothing either where O_TMPFILE works. The input comes through a
// pipe that the test feeds, so each point of the run is reached for certain; a last test sends
// the signals after fixed delays to a run over a file.
#include <signal.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "fault/child_process.hpp"
#include "fault/fault_files.hpp"

namespace {

namespace fs = std::filesystem;
using vkrot::test::Child;
using vkrot::test::ChildOptions;
using vkrot::test::Outcome;

constexpr const char* kOldTarget = "the old output\n";

enum class Stage { BeforeInput, WithinInput, OutputWritten, BeforeTheEnd };
const Stage kStages[] = {Stage::BeforeInput, Stage::WithinInput, Stage::OutputWritten,
                         Stage::BeforeTheEnd};
const char* stageName(Stage s) {
  switch (s) {
    case Stage::BeforeInput: return "BeforeInput";
    case Stage::WithinInput: return "WithinInput";
    case Stage::OutputWritten: return "OutputWritten";
    case Stage::BeforeTheEnd: return "BeforeTheEnd";
  }
  return "?";
}

fs::path makeDir(const char* what) {
  std::string pattern = (fs::temp_directory_path() / (std::string(what) + "-XXXXXX")).string();
  if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
  return fs::canonical(pattern);
}

// The inputs, made once: 400 K points (10 MB as binary PLY, 12 MB as XYZ text).
const std::string& plyInput() {
  static const std::string s = vkrot::test::binaryPly(400000);
  return s;
}
const std::string& xyzInput() {
  static const std::string s = vkrot::test::xyzText(400000);
  return s;
}

// Bytes the child has written to files under `dir` that it still holds open (an unnamed
// O_TMPFILE file is visible only this way, as "DIR/#INODE (deleted)" in /proc/PID/fd).
std::uint64_t bytesHeldUnder(pid_t pid, const fs::path& dir) {
  std::uint64_t total = 0;
  std::error_code ec;
  const fs::path fds = "/proc/" + std::to_string(pid) + "/fd";
  for (const auto& e : fs::directory_iterator(fds, ec)) {
    std::error_code linkError;
    const std::string target = fs::read_symlink(e.path(), linkError).string();
    if (linkError || !target.starts_with(dir.string() + "/")) continue;
    struct stat st {};
    if (::stat(e.path().c_str(), &st) == 0 && S_ISREG(st.st_mode)) {
      total += static_cast<std::uint64_t>(st.st_size);
    }
  }
  return total;
}

class SignalCleanup : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { ::signal(SIGPIPE, SIG_IGN); }  // feeding a child that ended
  void SetUp() override {
    dir_ = makeDir("vkrot-signal-job");
    aside_ = makeDir("vkrot-signal-aside");
    fs::create_directory(dir_ / "spool");
  }
  void TearDown() override {
    fs::remove_all(dir_);
    fs::remove_all(aside_);
  }

  ChildOptions options(bool ply, bool noTmpfile, const std::string& input = "-") const {
    ChildOptions o;
    o.argv = {
        VKROT_CLI_PATH,   "rotate", "--backend", "cpu", "--axis-angle-deg",         "0,0,1,30",
        "--chunk-points", "4096",   input,       "-o",  (dir_ / "out.ply").string()};
    if (!ply) o.argv.insert(o.argv.end(), {"--format", "binary"});
    o.stdinPipe = input == "-";
    o.captureDir = aside_;
    o.setEnv = {{"TMPDIR", (dir_ / "spool").string()}};
    if (noTmpfile) {
      o.setEnv["LD_PRELOAD"] = vkrot::test::preloadValue(VKROT_FILE_FAULTS_PATH);
      o.setEnv["VKROT_FAULT_DIR"] = dir_.string();
      o.setEnv["VKROT_FAULT_NO_TMPFILE"] = "1";
    }
    return o;
  }

  // Puts the old target in place when the job replaces one.
  void prepareTarget(bool exists) {
    fs::remove(dir_ / "out.ply");
    if (exists) vkrot::test::writeWholeFile(dir_ / "out.ply", kOldTarget);
  }

  // Feeds the child up to `stage`; false (with a failure) if the child ended first.
  bool reach(Child& child, const std::string& input, Stage stage) {
    const std::size_t headerEnd = input.find('\n', input.find("end_header")) + 1;
    const std::size_t start = input.starts_with("ply") ? headerEnd : input.find('\n') + 1;
    switch (stage) {
      case Stage::BeforeInput: std::this_thread::sleep_for(std::chrono::milliseconds(20)); break;
      case Stage::WithinInput:
        child.feed(input.substr(0, start + 100000));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        break;
      case Stage::OutputWritten: {
        std::size_t fed = 0;
        for (;;) {
          const std::size_t n = std::min<std::size_t>(256 << 10, input.size() - 1 - fed);
          if (n == 0) {
            ADD_FAILURE() << "no output bytes appeared before the end of the input";
            return false;
          }
          if (!child.feed(input.substr(fed, n))) break;
          fed += n;
          bool seen = false;
          for (int i = 0; i < 200 && !seen; ++i) {
            if (bytesHeldUnder(child.pid(), dir_) > 0)
              seen = true;
            else
              std::this_thread::sleep_for(std::chrono::milliseconds(1));
          }
          if (seen) break;
        }
        break;
      }
      case Stage::BeforeTheEnd:
        child.feed(input.substr(0, input.size() - 1));
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        break;
    }
    if (!child.running()) {
      ADD_FAILURE() << "vkrot ended before " << stageName(stage);
      return false;
    }
    return true;
  }

  // Nothing but the old target (when there was one, untouched), and an empty spool directory.
  void expectNothingLeft(bool targetExisted) {
    auto want = std::map<std::string, std::int64_t>{{"spool", -1}};
    if (targetExisted) want["out.ply"] = static_cast<std::int64_t>(std::string(kOldTarget).size());
    const auto have = vkrot::test::listing(dir_);
    EXPECT_EQ(have, want) << vkrot::test::listingText(have);
    const auto spool = vkrot::test::listing(dir_ / "spool");
    EXPECT_TRUE(spool.empty()) << vkrot::test::listingText(spool);
    if (targetExisted) {
      EXPECT_EQ(vkrot::test::readWholeFile(dir_ / "out.ply"), kOldTarget);
    }
  }

  fs::path dir_, aside_;
};

struct Case {
  bool ply;
  bool noTmpfile;
};

TEST_F(SignalCleanup, EachSignalAtEachStageLeavesNothing) {
  int runs = 0;
  for (const Case c :
       {Case{true, false}, Case{false, false}, Case{true, true}, Case{false, true}}) {
    for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
      for (const Stage stage : kStages) {
        SCOPED_TRACE(std::string(c.ply ? "PLY -> PLY" : "XYZ -> PLY") +
                     (c.noTmpfile ? ", no O_TMPFILE" : "") + ", " + strsignal(sig) + " " +
                     stageName(stage));
        prepareTarget(c.ply);
        Child child(options(c.ply, c.noTmpfile));
        if (!reach(child, c.ply ? plyInput() : xyzInput(), stage)) continue;
        ASSERT_EQ(::kill(child.pid(), sig), 0);
        const Outcome r = child.wait(std::chrono::seconds(20));
        EXPECT_TRUE(!r.exited && r.signal == sig) << r.describe() << ": " << r.err;
        expectNothingLeft(c.ply);
        ++runs;
      }
    }
  }
  EXPECT_EQ(runs, 48);
}

TEST_F(SignalCleanup, SigkillLeavesNothingWithOTmpfile) {
  for (const bool ply : {true, false}) {
    for (const Stage stage : kStages) {
      SCOPED_TRACE(std::string(ply ? "PLY -> PLY " : "XYZ -> PLY ") + stageName(stage));
      prepareTarget(ply);
      Child child(options(ply, false));
      if (!reach(child, ply ? plyInput() : xyzInput(), stage)) continue;
      ASSERT_EQ(::kill(child.pid(), SIGKILL), 0);
      const Outcome r = child.wait(std::chrono::seconds(20));
      EXPECT_TRUE(!r.exited && r.signal == SIGKILL) << r.describe();
      expectNothingLeft(ply);
    }
  }
}

// A run over a file, signalled after fixed delays: either it ended by the signal and left
// nothing but the old target, or the signal came after the output was in place (or it had
// finished), and the target is the complete output.
TEST_F(SignalCleanup, SignalsAfterDelaysOverAFile) {
  const fs::path input = aside_ / "in.ply";
  vkrot::test::writeWholeFile(input, plyInput());
  prepareTarget(false);
  ASSERT_EQ(vkrot::test::runChild(options(true, false, input.string())).code, 0);
  const std::string expected = vkrot::test::readWholeFile(dir_ / "out.ply");
  int signalled = 0;
  for (const bool noTmpfile : {false, true}) {
    for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
      for (const int delayMs : {0, 2, 10, 30, 80}) {
        SCOPED_TRACE(std::string(strsignal(sig)) + " after " + std::to_string(delayMs) + " ms" +
                     (noTmpfile ? ", no O_TMPFILE" : ""));
        prepareTarget(true);
        Child child(options(true, noTmpfile, input.string()));
        std::this_thread::sleep_for(std::chrono::milliseconds(delayMs));
        ::kill(child.pid(), sig);
        const Outcome r = child.wait(std::chrono::seconds(20));
        if (r.exited && r.code == 0) {
          EXPECT_TRUE(vkrot::test::readWholeFile(dir_ / "out.ply") == expected);
          EXPECT_EQ(vkrot::test::listing(dir_).size(), 2u);
        } else {
          EXPECT_TRUE(!r.exited && r.signal == sig) << r.describe() << ": " << r.err;
          // A signal after the output was renamed into place (the run's last step) ends the
          // tool with the complete output there: the target is always whole, old or new.
          if (vkrot::test::readWholeFile(dir_ / "out.ply") == expected) {
            EXPECT_EQ(vkrot::test::listing(dir_).size(), 2u);
            EXPECT_TRUE(vkrot::test::listing(dir_ / "spool").empty());
          } else {
            expectNothingLeft(true);
          }
          ++signalled;
        }
      }
    }
  }
  EXPECT_GT(signalled, 0);
}

}  // namespace
