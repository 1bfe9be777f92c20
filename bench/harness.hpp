// The benchmark's timing harness and what it records about the machine.
//
// Why not Google Benchmark: the point of vkrot_bench is one table per operation and size with
// every path side by side — Mpts/s, GB/s, % of the bandwidth measured in the same run and the
// ratio to the best peer — plus the same as JSON for the plot. Google Benchmark times each
// benchmark on its own and would leave those ratios to a post-processing script, and its
// auto-scaling of iterations cannot be told "one repetition is one whole pass over 32 M points,
// give me 7 of them". The few things it does for us (repeat to a minimum time, median over
// repetitions, keep the optimiser honest) are a page of code here.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace bench {

struct TimingOptions {
  int reps = 7;                     // repetitions; the median is reported
  double minSampleSeconds = 0.020;  // a repetition runs enough passes to last at least this long
  double budgetSeconds = 20.0;      // per row: fewer repetitions (not below minReps) beyond this
  int minReps = 3;
};

// Seconds per pass, one sample per repetition, with its order statistics.
struct Timing {
  std::vector<double> seconds;  // per pass, in the order measured
  int passesPerRep = 1;
  int repsRequested = 0;
  double median = 0, min = 0, max = 0, q1 = 0, q3 = 0;
  // Process CPU time over wall time during the repetitions: about 1 per busy thread on an idle
  // machine; less means the run was descheduled by other work. 0 where not measured.
  double cpuPerWall = 0;
  bool trimmed() const { return static_cast<int>(seconds.size()) < repsRequested; }
};

// Times run(k), which must run k passes. One untimed warm-up pass first (first touch of the
// pages, pipeline creation, buffer growth), a second one to calibrate k when the first was short;
// then `reps` repetitions of k passes each, k chosen so a repetition lasts minSampleSeconds.
Timing measure(const std::function<void(int passes)>& run, const TimingOptions& options);

// Order statistics of samples (sorted copy; quartiles by linear interpolation).
void summarise(Timing& timing);

double nowSeconds();  // steady clock

// What the output's header names.
struct MachineInfo {
  std::string cpuModel;   // /proc/cpuinfo "model name"
  std::string cpuDetail;  // family/model/stepping, caches, SIMD flags of note
  unsigned logicalCpus = 0;
  double memoryGiB = 0;  // /proc/meminfo MemTotal
  std::string kernel;    // uname -sr
  std::string compiler;  // e.g. "GCC 12.2.0"
  std::string flags;     // the build's C++ flags
  std::string buildType;
};
MachineInfo machineInfo();

// /proc/loadavg's first three fields ("4.80 3.18 2.42"), or "" where unreadable.
std::string loadAverage();
// /proc/pressure/cpu's "some" line ("avg10=98.15 avg60=98.79 avg300=96.22": % of time some task
// was waiting for a CPU), or "" where unreadable.
std::string cpuPressure();

// Environment variables that change what is measured (LP_NUM_THREADS, layers, Mesa caches),
// as "NAME=value" for those that are set.
std::vector<std::string> relevantEnvironment();

// "1K", "64K", "1M", "32M" for powers of two that are whole multiples, else the number.
std::string sizeLabel(std::size_t n);
// Parses "1K", "64k", "1M", "1000", "2G" (binary multiples). Throws std::invalid_argument.
std::size_t parseSize(const std::string& text);
// The value of the last `--sizes N` in `args` (one size, as parseSize reads it), else `fallback`.
std::size_t sizeArgument(const std::vector<std::string>& args, std::size_t fallback);

}  // namespace bench
