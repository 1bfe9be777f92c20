// What one vkrot_bench run found, and how it is shown: a text table per operation and size, the
// fixed costs, a summary, and the same as JSON (scripts/plot-bench.py reads the JSON).
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness.hpp"

namespace bench {

enum class RowKind {
  Limit,      // the in-place stream: what the memory system allows
  Peer,       // glm, Eigen: "best peer" is the fastest of these
  Reference,  // vkrot's scalar CPU reference (Backend::Cpu)
  Vkrot,      // vkrot's fast paths: Vulkan devices, Backend::CpuFast
};
const char* toString(RowKind kind);

// One path at one operation and size.
struct Row {
  std::string op;      // "rotate-xyz", ...
  std::size_t n = 0;   // elements per pass
  std::string pathId;  // stable key for the JSON and the plot: "glm", "vkrot-vulkan-0", ...
  std::string path;    // for humans
  RowKind kind = RowKind::Peer;
  unsigned threads = 1;      // CPU threads the path itself starts (0: the device decides)
  double bytesPerPoint = 0;  // read + written per element
  Timing timing;             // seconds per pass
  bool checked = false, checkOk = true;
  double checkError = 0, checkTolerance = 0;  // max error on the check batch, and its bound
  std::string note;

  // Filled in by finalise() from the other rows of the same op and n.
  double bandwidth1 = 0, bandwidthAll = 0;  // GB/s of the limit rows
  double bestPeerMpts = 0;
  std::string bestPeer;

  double mpts() const { return timing.median > 0 ? double(n) / timing.median / 1e6 : 0; }
  double mptsLow() const { return timing.max > 0 ? double(n) / timing.max / 1e6 : 0; }
  double mptsHigh() const { return timing.min > 0 ? double(n) / timing.min / 1e6 : 0; }
  double gbs() const { return mpts() * bytesPerPoint / 1e3; }
  double pctBandwidthAll() const { return bandwidthAll > 0 ? 100 * gbs() / bandwidthAll : 0; }
  double pctBandwidth1() const { return bandwidth1 > 0 ? 100 * gbs() / bandwidth1 : 0; }
  double ratioBestPeer() const { return bestPeerMpts > 0 ? mpts() / bestPeerMpts : 0; }
};

// Sets the limit bandwidths and the best peer on every row of one op and n.
void finalise(std::vector<Row>& rows);

// One fixed cost (a Vulkan overhead that does not scale with N).
struct FixedCost {
  std::string device;  // DeviceInfo::name
  std::string id;      // "empty-submit", "engine-create", "first-call-cold:rotate-xyz", ...
  std::string what;
  Timing timing;  // seconds per event
  std::string note;
};

struct OpInfo {
  std::string key;    // "rotate-xyz"
  std::string title;  // "rotate by one quaternion, packed xyz"
  double bytesPerPoint = 0;
};

struct Report {
  MachineInfo machine;
  std::string loadStart, loadEnd;          // /proc/loadavg
  std::string pressureStart, pressureEnd;  // /proc/pressure/cpu "some"
  std::vector<std::string> environment;
  nlohmann::json devices = nlohmann::json::array();
  nlohmann::json config = nlohmann::json::object();
  std::vector<OpInfo> ops;
  std::vector<Row> rows;
  std::vector<FixedCost> fixed;
  std::vector<std::string> notes;
  double wallSeconds = 0;
  bool allChecksOk = true;
};

void printHeader(std::ostream& out, const Report& report);
// The table of one operation at one size (rows already finalised).
void printTable(std::ostream& out, const OpInfo& op, std::size_t n, const std::vector<Row>& rows);
void printFixedCosts(std::ostream& out, const std::vector<FixedCost>& fixed);
// Per operation: the limit, the best peer and every vkrot path, Mpts/s and ratio, at each size.
void printSummary(std::ostream& out, const Report& report);

// The targets of issue 13 as ratios from this run, for every CpuFast row (the default target and
// each --isa one) at each size: rotate-xyz and rotate-xyzw as % of the all-thread in-place
// stream (target >= 90%) and as a multiple of the best -march=native peer (>= 1.5x) and of the
// best peer of all; slerp per thread (Mpts/s / `threads`) over glm::slerp, portable and native
// (>= 10x). Nothing when the run has none of these operations.
void printIsaTargets(std::ostream& out, const Report& report, unsigned threads);

nlohmann::json toJson(const Report& report);

}  // namespace bench
