// `vkrot loadgen`: load on a rotation service (`vkrot serve`) from N concurrent clients, every
// response checked against the CPU reference (vkrot::ref, in double), and `--bench`: the
// service benchmark (BENCHMARKS.md, issue 9 section 4), ratios from one run.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vkrot::cli {

struct LoadgenOptions {
  std::string remote;             // --remote ADDR (required)
  unsigned clients = 4;           // --clients N: concurrent clients, one connection each
  std::uint64_t calls = 0;        // --calls N in all (0: only --duration bounds; both 0: 1000)
  double duration = 0;            // --duration SECONDS (0: only --calls bounds)
  std::string ops = "rotate,axis-angle,euler,per-point,slerp,slerp-arc,compose,transform,deskew";
  std::string sizes = "1,64,1000,20000";  // --sizes: points (elements) per call, picked at random
  double streamFraction = 0.3;    // --stream-fraction: calls forced through the streaming RPCs
  std::uint64_t seed = 1;         // --seed
  bool shared = false;            // --shared: also rotate in a shared-memory region (unix: only)
  bool quiet = false;             // --quiet: the summary line only
  // --bench: the benchmark instead of the mixed load.
  bool bench = false;
  std::string tcp;                // --tcp ADDR: the server's TCP address for the Deskew part
  double benchSeconds = 2;        // --bench-seconds: per measurement
  std::string backend = "auto";   // --backend: the in-process Engine the shared-memory part
                                  // is compared with (the server's own backend, for a fair ratio)
  // --server-pid PID: sample the server's VmRSS every second; report it after the warm-up.
  long serverPid = 0;
  double rssWarmup = -1;          // --rss-warmup SECONDS (default: a fifth of --duration, <= 60 s)
  double maxRssGrowth = 0;        // --max-rss-growth FRACTION: exit 1 past it (0: not checked)
  // --frame-streams N: sustained OS1-128 frame streams, 1..N of them (loadgen_rss.hpp).
  unsigned frameStreams = 0;
  bool frameShared = false;       // --frame-shared: the frames in shared-memory regions
};

// The p-quantile of v (0 <= p <= 1; 0 for no values): the value at index min(n - 1, p n) of v
// sorted.
double percentile(std::vector<double> v, double p);

// Runs the load; returns the exit code: 0, or 1 on any error or mismatch.
int runLoadgen(const LoadgenOptions& options);
// The benchmark (--bench).
int runServiceBench(const LoadgenOptions& options);

}  // namespace vkrot::cli
