// `vkrot loadgen` additions: the server's resident memory sampled while the load runs
// (--server-pid), and sustained OS1-128 frame streams (--frame-streams).
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "loadgen.hpp"

namespace vkrot::cli {

// Samples VmRSS of process `pid` (/proc/PID/status) every second on a thread of its own. The
// samples taken after `warmupSeconds` are the ones reported and checked.
class RssSampler {
 public:
  RssSampler(pid_t pid, double warmupSeconds);
  ~RssSampler();
  RssSampler(const RssSampler&) = delete;
  RssSampler& operator=(const RssSampler&) = delete;

  // Stops sampling, prints the summary line (min, max, first and last after warm-up, the
  // relative change (max - min) / min) and returns whether it is within `maxGrowth` (0: not
  // checked; true when too few samples were taken after warm-up, which is reported).
  bool finish(double maxGrowth);

 private:
  void loop();
  pid_t pid_;
  double warmup_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<std::uint64_t> all_, afterWarmup_;
  bool lost_ = false;  // the process could not be read (ended, or not ours)
  std::thread thread_;
};

// Reads VmRSS of `pid` in bytes; 0 when it cannot be read.
std::uint64_t readVmRss(pid_t pid);

// --frame-streams N: sustained OS1-128 streams (each one Deskew of 262,144 points every 100 ms,
// 2.62 M points/s) for 1, 2, ... N streams, --duration seconds each (default 5), over the
// --remote address (TCP or Unix) or, with --frame-shared, in shared-memory regions. Reports
// each count's per-stream p99 frame latency (from the frame's scheduled time to its result)
// and the largest count whose every stream has p99 <= 100 ms. Exit 1 on any error or mismatch.
int runFrameStreams(const LoadgenOptions& options);

}  // namespace vkrot::cli
