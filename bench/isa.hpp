// vkrot_bench --isa: the CPU fast path timed once per Highway target (AVX3, AVX2, SSE4, SSSE3,
// the x86-64 baseline), each forced in turn through Highway's target controls, so one machine
// gives a row per instruction set.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bench {

struct IsaTarget {
  std::int64_t bits = 0;  // one HWY_* target bit
  std::string name;       // hwy::TargetName: "AVX3", "AVX2", "SSE4", "SSSE3", "EMU128", "SCALAR"
};

// The targets of a comma-separated list, case-insensitive: Highway's names, "avx512" for AVX3,
// "scalar" or "baseline" for the x86-64 baseline (SCALAR or EMU128, whichever is compiled in),
// or "all" for every target compiled in that this CPU runs, best first. std::runtime_error
// naming the entry for one that is unknown, not compiled in, or not run by this CPU.
std::vector<IsaTarget> parseIsaList(const std::string& list);

// Forces one target on every dispatch table of the CPU fast path while it lives (0: none); the
// destructor returns to the CPU's own choice. Checks that the fast path really dispatches to it.
class ForcedTarget {
 public:
  explicit ForcedTarget(std::int64_t bits);
  ~ForcedTarget();
  ForcedTarget(const ForcedTarget&) = delete;
  ForcedTarget& operator=(const ForcedTarget&) = delete;

 private:
  bool active_;
};

}  // namespace bench
