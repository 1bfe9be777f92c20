// The self-test's driver: the GLSL rows (selftest_glsl.comp through GlslRunner), then the
// Engine kernels (kernel_cases.cpp), on one device.
#include "selftest/selftest.hpp"

#include <cmath>

#include "selftest/glsl_cases.hpp"
#include "selftest/glsl_runner.hpp"
#include "selftest/kernel_cases.hpp"
#include "selftest_interface.h"
#include "vkrot/engine.hpp"

namespace vkrot::selftest {
namespace {

// Random cases per function: the quick run takes seconds on lavapipe on 2 cores.
constexpr std::size_t kQuickCases = 4096;
constexpr std::size_t kFullCases = std::size_t(1) << 18;

Row glslRow(GlslRunner& runner, const GlslTest& test, bool quick, std::span<const glm::vec2> keys) {
  Gen gen{std::mt19937_64(0x5e1f7e57u + test.func), quick ? kQuickCases : kFullCases};
  std::vector<Case> cases;
  test.make(gen, cases);
  std::vector<glm::vec4> inputs;
  inputs.reserve(cases.size() * 4);
  for (const Case& c : cases) inputs.insert(inputs.end(), c.begin(), c.end());
  Row row;
  row.group = test.builtin ? "builtin" : "glsl";
  row.name = test.name;
  row.unit = test.unit;
  row.bound = test.bound;
  row.unit2 = test.unit2;
  row.bound2 = test.bound2;
  row.informational = test.informational;
  row.cases = cases.size();
  const std::vector<glm::vec4> out = runner.run(test.func, inputs, keys, row.seconds);
  Errors errors;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const glm::vec4* o = &out[i * iface::kStOutputsPerCase];
    bool finiteIn = true;
    for (const glm::vec4& v : cases[i]) finiteIn = finiteIn && std::isfinite(v.x + v.y + v.z + v.w);
    test.check(cases[i], o, errors);
    if (finiteIn && std::isinf(errors.e1)) errors.nonFinite = true;
  }
  row.maxError = errors.e1;
  row.maxError2 = errors.e2;
  row.nonFinite = errors.nonFinite;
  return row;
}

void applyOverrides(Report& report, const Options& options) {
  for (Row& row : report.rows) {
    const auto o = options.boundOverrides.find(row.name);
    if (o != options.boundOverrides.end()) row.bound = o->second;
  }
}

}  // namespace

bool Row::passed() const {
  if (informational) return true;
  const bool first = maxError <= bound;
  const bool second = unit2.empty() || maxError2 <= bound2;
  return first && second;
}

bool Report::passed() const {
  for (const Row& r : rows) {
    if (!r.passed()) return false;
  }
  return true;
}

Report run(const Options& options) {
  Report report;
  report.quick = options.quick;
  {
    GlslRunner runner(options.device);
    report.device = runner.device();
    std::vector<glm::vec2> keys;
    for (std::uint32_t k = 0; k < kSelftestKeyCount; ++k) {
      const double t = selftestKeyTime(k);
      const float hi = static_cast<float>(t);
      keys.emplace_back(hi, static_cast<float>(t - hi));
    }
    for (auto* group : {quatTests, convertTests, builtinTests}) {
      for (const GlslTest& test : group()) report.rows.push_back(glslRow(runner, test, options.quick, keys));
    }
  }
  EngineOptions engineOptions;
  engineOptions.backend = Backend::Vulkan;
  engineOptions.device = options.device.empty() ? std::to_string(report.device.index) : options.device;
  Engine engine(engineOptions);
  for (Row& row : kernelRows(engine, options.quick)) report.rows.push_back(std::move(row));
  applyOverrides(report, options);
  return report;
}

std::vector<std::string> usableDevices() {
  std::vector<std::string> out;
  for (const DeviceInfo& d : listDevices()) {
    if (d.usable) out.push_back(std::to_string(d.index));
  }
  return out;
}

}  // namespace vkrot::selftest
