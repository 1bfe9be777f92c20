// Small calls (fewer than Runtime::smallCallElements(): 2048 elements with the GPU kernels, 128
// on a CPU device with its tuned ones) on the Vulkan engine are batched:
// the calls that wait while a batch runs are packed into one dispatch per kernel and layout (the
// <kernel>_multi variants read each call's header and parameters from a table), one command
// buffer and one submit. These tests hold a batch together with EngineOptions::maxBatchDelay
// and check that every call in it gets exactly the bits it gets alone, within the device limits
// and the staging budget. Run under the validation layer with synchronisation validation on.
#include <cstring>
#include <functional>
#include <latch>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "engine/engine_access.hpp"
#include "gpu/runtime.hpp"
#include "support/gpu_environment.hpp"
#include "support/kernel_inputs.hpp"
#include "support/random_data.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

using std::chrono::milliseconds;

// One call's inputs: every kind, n elements each, and two poses.
struct CallData : Inputs {
  Pose start, end;

  CallData(std::size_t n, std::uint64_t seed) : Inputs(n, seed) {
    RandomData rnd(seed + 7919);
    start = Pose::fromRotation(glm::dquat(rnd.unitQuat()), glm::dvec3(rnd.point()));
    end = Pose::fromRotation(glm::dquat(rnd.unitQuat()), glm::dvec3(rnd.point()));
  }
};

template <class T>
std::vector<std::byte> bytesOf(const std::vector<T>& v) {
  std::vector<std::byte> b(v.size() * sizeof(T));
  std::memcpy(b.data(), v.data(), b.size());
  return b;
}

// Call k of a mixed set: every kernel, both point layouts, in and out of place, sizes from 1 to
// `limit` - 1 (the engine's small-call limit), most ending in partial workgroups.
using CallFn = std::function<std::vector<std::byte>(Engine&, const CallData&)>;
struct Call {
  std::string name;
  std::size_t n;
  CallFn run;
};

std::vector<Call> mixedCalls(std::size_t limit) {
  const std::size_t sizes[] = {1, 5, 63, 64, 65, limit / 2 + 1, limit - 33, limit - 1};
  std::vector<std::pair<std::string, CallFn>> kinds = {
      {"rotate q, xyz", [](Engine& e, const CallData& d) { auto o = d.p3; e.rotate(d.r, d.p3, o); return bytesOf(o); }},
      {"rotate q, xyzw in place", [](Engine& e, const CallData& d) { auto o = d.p4; e.rotate(d.r, o); return bytesOf(o); }},
      {"rotate each, xyz", [](Engine& e, const CallData& d) { auto o = d.p3; e.rotate(d.qa, d.p3, o); return bytesOf(o); }},
      {"rotate each, xyzw", [](Engine& e, const CallData& d) { auto o = d.p4; e.rotate(d.qa, o); return bytesOf(o); }},
      {"axis-angle", [](Engine& e, const CallData& d) { auto o = d.p4; e.rotateAxisAngle({1, 2, 3}, 0.7, d.p4, o); return bytesOf(o); }},
      {"axis-angle each", [](Engine& e, const CallData& d) { auto o = d.p3; e.rotateAxisAngle(d.aa, o); return bytesOf(o); }},
      {"transform", [](Engine& e, const CallData& d) { auto o = d.p3; e.transform(d.start, o); return bytesOf(o); }},
      {"transformInterpolated", [](Engine& e, const CallData& d) { auto o = d.p4; e.transformInterpolated(d.start, d.end, d.t, d.p4, o); return bytesOf(o); }},
      {"normals", [](Engine& e, const CallData& d) { auto o = d.p3; e.transformInterpolated(d.start, d.end, d.t, o, true); return bytesOf(o); }},
      {"slerp each", [](Engine& e, const CallData& d) { std::vector<glm::quat> o(d.qa.size()); e.slerp(d.qa, d.qb, d.t, o); return bytesOf(o); }},
      {"slerp each, direct", [](Engine& e, const CallData& d) { auto o = d.qa; e.slerp(o, d.qb, d.t, o, SlerpPath::Direct); return bytesOf(o); }},
      {"slerp arc", [](Engine& e, const CallData& d) { std::vector<glm::quat> o(d.t.size()); e.slerp(d.qa[0], d.qb[0], d.t, o); return bytesOf(o); }},
      {"compose each", [](Engine& e, const CallData& d) { std::vector<glm::quat> o(d.qa.size()); e.compose(d.qa, d.qb, o); return bytesOf(o); }},
      {"compose right", [](Engine& e, const CallData& d) { auto o = d.qa; e.compose(o, d.qb[0], o); return bytesOf(o); }},
  };
  std::vector<Call> calls;
  for (std::size_t k = 0; k < 2 * kinds.size(); ++k) {
    const auto& [name, run] = kinds[k % kinds.size()];
    const std::size_t n = sizes[(k * 3) % std::size(sizes)];
    calls.push_back({name + ", N = " + std::to_string(n), n, run});
  }
  return calls;
}

EngineOptions delayed(milliseconds delay) {
  EngineOptions o = GpuEnvironment::options();
  o.maxBatchDelay = delay;
  return o;
}

// Runs every call on its own thread at once (released together), on `e`; returns the outputs.
std::vector<std::vector<std::byte>> runTogether(Engine& e, const std::vector<Call>& calls,
                                                const std::vector<CallData>& data) {
  std::vector<std::vector<std::byte>> out(calls.size());
  std::latch start(static_cast<std::ptrdiff_t>(calls.size()));
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < calls.size(); ++k) {
    threads.emplace_back([&, k] {
      start.arrive_and_wait();
      out[k] = calls[k].run(e, data[k]);
    });
  }
  for (auto& t : threads) t.join();
  return out;
}

class SmallCalls : public GpuTest {};

TEST_F(SmallCalls, OneBatchOfEveryKernelGivesEachCallItsBitsAlone) {
  Engine together(delayed(milliseconds(2000)));
  const auto calls = mixedCalls(EngineAccess::runtime(together)->smallCallElements());
  std::vector<CallData> data;
  for (std::size_t k = 0; k < calls.size(); ++k) data.emplace_back(calls[k].n, 500 + k);
  // Alone: one call at a time, nothing to batch with.
  Engine alone(GpuEnvironment::options());
  std::vector<std::vector<std::byte>> want;
  for (std::size_t k = 0; k < calls.size(); ++k) want.push_back(calls[k].run(alone, data[k]));
  EXPECT_EQ(alone.stats().submits, calls.size());

  // Together: the first caller waits up to 2 s for the others, so all join one batch.
  const auto got = runTogether(together, calls, data);
  for (std::size_t k = 0; k < calls.size(); ++k) {
    EXPECT_TRUE(got[k] == want[k]) << calls[k].name << ": other bits than alone";
  }
  const auto s = together.stats();
  EXPECT_EQ(s.calls, calls.size());
  // All should join the first batch; a thread the scheduler starts more than 2 s late (a loaded
  // CI machine) makes a second one.
  EXPECT_LE(s.submits, 2u) << "the calls did not share a batch";

  // And the CPU backend agrees within float rounding (the bounds themselves: kernels_test).
  Engine cpu([] {
    EngineOptions o;
    o.backend = Backend::Cpu;
    return o;
  }());
  for (std::size_t k = 0; k < calls.size(); ++k) {
    const auto ref = calls[k].run(cpu, data[k]);
    ASSERT_EQ(ref.size(), got[k].size());
    std::vector<float> a(ref.size() / 4), b(ref.size() / 4);
    std::memcpy(a.data(), ref.data(), ref.size());
    std::memcpy(b.data(), got[k].data(), ref.size());
    // Relative to the largest magnitude in the call (the bounds scale with |p|, |t|, |q|).
    float worst = 0, scale = 1;
    for (std::size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, std::abs(a[i] - b[i]));
      scale = std::max(scale, std::abs(a[i]));
    }
    EXPECT_LT(worst / scale, 1e-5f) << calls[k].name;
  }
}

TEST_F(SmallCalls, BatchesStayWithinTheWorkgroupLimit) {
  // 3 workgroups per dispatch: a call of 100 points takes 2 (64 invocations each), so no two
  // such calls fit one dispatch; each batch holds one, and every result is still right.
  EngineOptions o = delayed(milliseconds(50));
  o.maxWorkGroupCount = 3;
  Engine e(o);
  Engine alone(GpuEnvironment::options());
  std::vector<Call> calls;
  for (int k = 0; k < 6; ++k) {
    calls.push_back({"rotate " + std::to_string(k), 100, [](Engine& x, const CallData& d) {
                       auto p = d.p4;
                       x.rotate(d.r, p);
                       return bytesOf(p);
                     }});
  }
  std::vector<CallData> data;
  for (std::size_t k = 0; k < calls.size(); ++k) data.emplace_back(100, 900 + k);
  const auto got = runTogether(e, calls, data);
  for (std::size_t k = 0; k < calls.size(); ++k) EXPECT_TRUE(got[k] == calls[k].run(alone, data[k])) << k;
  EXPECT_EQ(e.stats().submits, calls.size()) << "two calls of 2 workgroups shared a 3-workgroup dispatch";
}

TEST_F(SmallCalls, BatchesStayWithinTheStagingBudget) {
  // 16 KiB of staging. A 1000-point xyzw call in place moves 32 KiB, more than the budget: it is
  // not batched but split into pieces. 100-point calls (3.2 KiB, twice that when staged) share
  // batches, as many as the budget holds.
  EngineOptions o = delayed(milliseconds(50));
  o.maxStagingBytes = 16 << 10;
  o.hostImport = false;
  Engine alone(GpuEnvironment::options());
  auto rotate = [](Engine& x, const CallData& d) {
    auto p = d.p4;
    x.rotate(d.r, p);
    return bytesOf(p);
  };
  {
    Engine e(o);
    const CallData d(1000, 940);
    EXPECT_TRUE(rotate(e, d) == rotate(alone, d));
    EXPECT_GE(e.stats().submits, 2u) << "the call over the budget was not split";
    EXPECT_LE(e.stats().peakStagingBytes, o.maxStagingBytes);
  }
  Engine e(o);
  std::vector<Call> calls(6, Call{"rotate", 100, rotate});
  std::vector<CallData> data;
  for (std::size_t k = 0; k < calls.size(); ++k) data.emplace_back(calls[k].n, 950 + k);
  const auto got = runTogether(e, calls, data);
  for (std::size_t k = 0; k < calls.size(); ++k) EXPECT_TRUE(got[k] == rotate(alone, data[k])) << k;
  EXPECT_GE(e.stats().submits, 2u) << "six calls of 3.2 KiB in one batch within 16 KiB";
  EXPECT_LE(e.stats().peakStagingBytes, o.maxStagingBytes);
}

}  // namespace
}  // namespace vkrot::test
