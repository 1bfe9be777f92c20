#include "isa.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <stdexcept>

#include <hwy/targets.h>

#include "cpufast/cpufast.hpp"

namespace bench {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

std::vector<std::int64_t> bitsOf(std::int64_t set) {
  std::vector<std::int64_t> out;
  for (; set != 0; set &= set - 1) out.push_back(set & -set);
  return out;
}

}  // namespace

std::vector<IsaTarget> parseIsaList(const std::string& list) {
  const std::int64_t compiled = vkrot::cpufast::compiledTargets();
  const std::int64_t runnable = compiled & hwy::SupportedTargets();
  std::vector<IsaTarget> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const std::string want = lower(item);
    std::vector<std::int64_t> picked;
    if (want == "all") {
      picked = bitsOf(runnable);
    } else {
      for (std::int64_t t : bitsOf(compiled)) {
        const std::string name = lower(hwy::TargetName(t));
        const bool baseline = (t & (HWY_SCALAR | HWY_EMU128)) != 0;
        if (name == want || (want == "avx512" && t == HWY_AVX3) ||
            ((want == "scalar" || want == "baseline") && baseline))
          picked.push_back(t);
      }
      if (picked.empty()) {
        std::string names;
        for (std::int64_t t : bitsOf(compiled)) names += std::string(names.empty() ? "" : ", ") + lower(hwy::TargetName(t));
        throw std::runtime_error("--isa: '" + item + "' is not a target compiled in (" + names +
                                 ", all)");
      }
      if ((picked.front() & runnable) == 0) {
        throw std::runtime_error("--isa: this CPU does not run " +
                                 std::string(hwy::TargetName(picked.front())));
      }
    }
    for (std::int64_t t : picked) {
      if (std::none_of(out.begin(), out.end(), [&](const IsaTarget& x) { return x.bits == t; }))
        out.push_back({t, hwy::TargetName(t)});
    }
  }
  return out;
}

ForcedTarget::ForcedTarget(std::int64_t bits) : active_(bits != 0) {
  if (!active_) return;
  hwy::SetSupportedTargetsForTest(bits);
  const auto used = vkrot::cpufast::dispatchedTargets();
  if (used.point != bits || used.quat != bits || used.stream != bits) {
    hwy::SetSupportedTargetsForTest(0);
    throw std::runtime_error(std::string("could not force the CPU fast path onto ") +
                             hwy::TargetName(bits));
  }
}

ForcedTarget::~ForcedTarget() {
  if (active_) hwy::SetSupportedTargetsForTest(0);
}

}  // namespace bench
