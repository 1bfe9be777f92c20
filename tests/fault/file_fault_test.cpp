// File fault injection: small `vkrot rotate` (PLY and XYZ, with -o) and `vkrot slerp` jobs run
// under the file_faults shim (tests/fault/file_faults.c), which fails the k-th open, read,
// write, fsync, mmap, linkat or rename of the job's files with EIO, ENOSPC or EINTR, for every k
// up to the number of such calls the job makes (counted first with the shim in counting mode).
// EINTR must be retried: the job succeeds with the same output bytes. Any other error: exit 1
// or 3, a message naming the file, no output file and no temporary file left, an existing
// target untouched, no descriptor of the job's files open at exit, and (in the sanitizer build)
// no leak or error report. Two failures have a documented way round them instead: a failed
// mmap of a text input falls back to read(2), and a spool file that cannot be created in
// $TMPDIR is made in /tmp; those may also succeed, with the same output bytes. Each job runs
// twice: with O_TMPFILE, and as on a file system without it (named temporary files).
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "fault/child_process.hpp"
#include "fault/fault_files.hpp"

namespace {

namespace fs = std::filesystem;
using vkrot::test::ChildOptions;
using vkrot::test::Outcome;

const char* const kOps[] = {"open", "read", "write", "fsync", "mmap", "link", "rename"};
const char* const kErrnos[] = {"EINTR", "EIO", "ENOSPC"};

enum class JobKind { PlyToPly, XyzToPly, XyzToXyz, Slerp };

struct JobSpec {
  JobKind kind;
  const char* name;
  const char* input;   // file name in the job directory
  const char* output;  // file name in the job directory
  bool targetExists;   // an old output is there to be replaced
};
void PrintTo(const JobSpec& job, std::ostream* os) {
  *os << job.name;
}

const JobSpec kJobs[] = {
    {JobKind::PlyToPly, "PlyToPly", "in.ply", "out.ply", true},
    {JobKind::XyzToPly, "XyzToPly", "in.xyz", "out.ply", false},
    {JobKind::XyzToXyz, "XyzToXyz", "in.xyz", "out.xyz", false},
    {JobKind::Slerp, "Slerp", "in.txt", "out.txt", true},
};

constexpr const char* kOldTarget = "the old output\n";

fs::path makeDir(const char* what) {
  std::string pattern = (fs::temp_directory_path() / (std::string(what) + "-XXXXXX")).string();
  if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
  return fs::canonical(pattern);
}

// What the shim wrote: the fault it injected (if any), the counts, descriptors left open.
struct ShimLog {
  std::map<std::string, long> counts;
  std::vector<std::string> faults;      // "OP K ERRNO PATH"
  std::vector<std::string> faultPaths;  // PATH of each
  std::vector<std::string> openAtExit;
};

ShimLog readLog(const fs::path& file) {
  ShimLog log;
  std::istringstream lines(vkrot::test::readWholeFile(file));
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "count") {
      std::string op;
      long n = 0;
      words >> op >> n;
      log.counts[op] = n;
    } else if (word == "fault") {
      log.faults.push_back(line.substr(6));
      std::string op, k, err, path;
      words >> op >> k >> err;
      std::getline(words >> std::ws, path);
      log.faultPaths.push_back(path);
    } else if (word == "open-at-exit") {
      log.openAtExit.push_back(line.substr(13));
    }
  }
  return log;
}

struct Tally {
  int injected = 0;
  int clean = 0;
};

class FileFaults : public ::testing::TestWithParam<std::tuple<JobSpec, bool>> {
 protected:
  void SetUp() override {
    job_ = std::get<0>(GetParam());
    noTmpfile_ = std::get<1>(GetParam());
    dir_ = makeDir("vkrot-fault-job");
    aside_ = makeDir("vkrot-fault-aside");
    fs::create_directory(dir_ / "spool");
    switch (job_.kind) {
      case JobKind::PlyToPly:
        vkrot::test::writeWholeFile(dir_ / job_.input, vkrot::test::binaryPly(3000));
        break;
      case JobKind::XyzToPly:
      case JobKind::XyzToXyz:
        vkrot::test::writeWholeFile(dir_ / job_.input, vkrot::test::xyzText(2000));
        break;
      case JobKind::Slerp:
        vkrot::test::writeWholeFile(dir_ / job_.input, vkrot::test::slerpText(500));
        break;
    }
  }
  void TearDown() override {
    fs::remove_all(dir_);
    fs::remove_all(aside_);
  }

  fs::path input() const { return dir_ / job_.input; }
  fs::path output() const { return dir_ / job_.output; }

  void resetTarget() {
    fs::remove(output());
    if (job_.targetExists) vkrot::test::writeWholeFile(output(), kOldTarget);
  }

  std::vector<std::string> args() const {
    std::vector<std::string> a = {VKROT_CLI_PATH};
    if (job_.kind == JobKind::Slerp) {
      a.insert(a.end(), {"slerp", "--backend", "cpu", input().string(), "-o", output().string()});
      return a;
    }
    a.insert(a.end(), {"rotate", "--backend", "cpu", "--axis-angle-deg", "0.2,0.3,1,30",
                       "--chunk-points", "700", input().string(), "-o", output().string()});
    if (job_.kind == JobKind::XyzToPly) a.insert(a.end(), {"--format", "binary"});
    return a;
  }

  // Runs the job under the shim: counting only (op empty), or failing the k-th op with err.
  Outcome run(const std::string& op, long k, const std::string& err, ShimLog& log) {
    resetTarget();
    const fs::path logFile = aside_ / "shim.log";
    fs::remove(logFile);
    ChildOptions o;
    o.argv = args();
    o.captureDir = aside_;
    o.setEnv = {{"LD_PRELOAD", vkrot::test::preloadValue(VKROT_FILE_FAULTS_PATH)},
                {"VKROT_FAULT_DIR", dir_.string()},
                {"VKROT_FAULT_LOG", logFile.string()},
                {"TMPDIR", (dir_ / "spool").string()},
                // Leaks are reported in the sanitizer build (exit 86, told apart from 1 and 3).
                {"ASAN_OPTIONS", "detect_leaks=1:exitcode=86"},
                {"UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1:exitcode=86"}};
    if (noTmpfile_) o.setEnv["VKROT_FAULT_NO_TMPFILE"] = "1";
    if (!op.empty()) {
      o.setEnv["VKROT_FAULT_OP"] = op;
      o.setEnv["VKROT_FAULT_NTH"] = std::to_string(k);
      o.setEnv["VKROT_FAULT_ERRNO"] = err;
    }
    const Outcome r = vkrot::test::runChild(o, std::chrono::seconds(30));
    log = readLog(logFile);
    return r;
  }

  // The listing of the job directory expected after a failed run.
  std::map<std::string, std::int64_t> untouched() const {
    std::map<std::string, std::int64_t> l = {
        {job_.input, static_cast<std::int64_t>(fs::file_size(input()))}, {"spool", -1}};
    if (job_.targetExists)
      l[job_.output] = static_cast<std::int64_t>(std::string(kOldTarget).size());
    return l;
  }

  JobSpec job_{};
  bool noTmpfile_ = false;
  fs::path dir_, aside_;
};

TEST_P(FileFaults, EveryCallFailsCleanly) {
  ShimLog base;
  const Outcome first = run("", 0, "", base);
  ASSERT_TRUE(first.exited && first.code == 0) << first.describe() << ": " << first.err;
  const std::string expected = vkrot::test::readWholeFile(output());
  ASSERT_FALSE(expected.empty());
  ASSERT_TRUE(base.openAtExit.empty()) << base.openAtExit.front();
  ASSERT_EQ(base.counts.size(), std::size(kOps)) << "the shim did not report its counts";
  // The job's own files are seen: it opens, reads and writes them, and makes the output durable.
  EXPECT_GE(base.counts["open"], 2);
  EXPECT_GE(base.counts["read"], job_.kind == JobKind::Slerp ? 0 : 2);  // slerp maps its input
  EXPECT_GE(base.counts["write"], 1);
  EXPECT_EQ(base.counts["fsync"], 1);
  if (job_.kind == JobKind::Slerp) {
    EXPECT_EQ(base.counts["mmap"], 1);
  }
  EXPECT_EQ(base.counts["link"] + base.counts["rename"], job_.targetExists && !noTmpfile_ ? 2 : 1);

  std::map<std::string, Tally> tally;
  for (const char* op : kOps) {
    for (long k = 1; k <= base.counts[op]; ++k) {
      for (const std::string err : kErrnos) {
        SCOPED_TRACE(std::string(op) + " #" + std::to_string(k) + " fails with " + err);
        ShimLog log;
        const Outcome r = run(op, k, err, log);
        const auto after = vkrot::test::listing(dir_);
        const auto spool = vkrot::test::listing(dir_ / "spool");
        Tally& t = tally[op];
        ++t.injected;
        const int failuresBefore =
            ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
        EXPECT_FALSE(r.timedOut);
        ASSERT_EQ(log.faults.size(), 1u) << "the shim injected no fault (the call count changed?)";
        EXPECT_TRUE(log.openAtExit.empty()) << "still open at exit: " << log.openAtExit.front();
        EXPECT_EQ(r.err.find("Sanitizer"), std::string::npos) << r.err;
        EXPECT_TRUE(spool.empty())
            << "left in the spool directory: " << vkrot::test::listingText(spool);
        const std::string path = log.faultPaths.front();
        const bool mayRecover =
            err != "EINTR" &&
            (std::string(op) == "mmap" ||
             (std::string(op) == "open" && path.starts_with((dir_ / "spool").string())));
        if (err == "EINTR" || (mayRecover && r.exited && r.code == 0)) {
          EXPECT_TRUE(r.exited && r.code == 0) << r.describe() << ": " << r.err;
          EXPECT_TRUE(vkrot::test::readWholeFile(output()) == expected) << "the output differs";
          auto want = untouched();
          want[job_.output] = static_cast<std::int64_t>(expected.size());
          EXPECT_EQ(after, want) << vkrot::test::listingText(after);
        } else {
          EXPECT_TRUE(r.exited && (r.code == 1 || r.code == 3)) << r.describe() << ": " << r.err;
          // The message names the file: the input, the spool directory or the output.
          const std::string name = path == input().string() ? input().string()
                                   : path.starts_with((dir_ / "spool").string())
                                       ? (dir_ / "spool").string()
                                       : output().string();
          EXPECT_NE(r.err.find(name), std::string::npos) << "no '" << name << "' in: " << r.err;
          EXPECT_EQ(after, untouched()) << vkrot::test::listingText(after);
          if (job_.targetExists) {
            EXPECT_EQ(vkrot::test::readWholeFile(output()), kOldTarget);
          }
        }
        const int failuresAfter =
            ::testing::UnitTest::GetInstance()->current_test_info()->result()->total_part_count();
        if (failuresAfter == failuresBefore) ++t.clean;
      }
    }
  }
  std::string summary;
  for (const char* op : kOps) {
    summary += std::string(op) + " " + std::to_string(tally[op].clean) + "/" +
               std::to_string(tally[op].injected) + " ";
    RecordProperty(std::string("clean_") + op,
                   std::to_string(tally[op].clean) + "/" + std::to_string(tally[op].injected));
  }
  std::cout << "[ faults   ] " << job_.name << (noTmpfile_ ? " (no O_TMPFILE)" : "")
            << ": clean/injected per kind: " << summary << "\n";
}

std::string jobName(const ::testing::TestParamInfo<std::tuple<JobSpec, bool>>& info) {
  return std::string(std::get<0>(info.param).name) + (std::get<1>(info.param) ? "_NoTmpfile" : "");
}

INSTANTIATE_TEST_SUITE_P(Jobs, FileFaults,
                         ::testing::Combine(::testing::ValuesIn(kJobs), ::testing::Bool()),
                         jobName);

}  // namespace
