// Many callers on one Engine: threads, asynchronous calls, batching, cancellation, error
// isolation, several Engines on one shared device, device loss, the staging budget, and a
// stress test whose every result is bit-identical to the same call made serially and within
// tolerance of the CPU reference. On Vulkan it runs under the validation layer (GpuTest fails a
// test on any message; ctest adds synchronization validation).
#include <sys/wait.h>
#include <spawn.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/engine_access.hpp"
#include "gpu/pipeline_cache.hpp"
#include "gpu/vk_error.hpp"
#include "support/gpu_environment.hpp"
#include "vkrot/engine.hpp"

extern char** environ;

namespace vkrot::test {
namespace {

using ::testing::HasSubstr;

glm::quat quat(float w, float x, float y, float z) { return ref::quatFromWxyz(w, x, y, z); }

EngineOptions optionsFor(Backend b) {
  EngineOptions o = b == Backend::Vulkan ? GpuEnvironment::options() : EngineOptions{};
  o.backend = b;
  return o;
}

std::string backendName(const ::testing::TestParamInfo<Backend>& info) {
  std::string s = toString(info.param);
  std::replace(s.begin(), s.end(), '-', '_');
  return s;
}

// ------------------------------------------------------------------ random calls

enum Kind { kRotate, kRotateEach, kRodrigues, kRodriguesEach, kSlerpEach, kSlerpArc, kComposeEach,
            kComposeRight, kTransform, kDeskew, kKinds };
enum Special { kNormal, kInvalid, kCancel };

struct CallSpec {
  Kind kind;
  std::size_t n;
  bool vec4, inPlace, async;
  Special special;
  std::uint32_t seed;
};

struct Outcome {
  std::uint64_t hash = 0;
  bool rejected = false;   // threw (or its future threw) Error(InvalidArgument)
  bool cancelled = false;  // cancel() succeeded
  bool untouched = false;  // cancelled and the output still holds what it held before
  std::vector<float> data;
};

std::uint64_t fnv(const void* p, std::size_t bytes) {
  std::uint64_t h = 1469598103934665603ull;
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

struct Inputs {
  std::mt19937 rng;
  explicit Inputs(std::uint32_t seed) : rng(seed) {}
  float u(float a, float b) { return std::uniform_real_distribution<float>(a, b)(rng); }
  glm::quat q() { return quat(u(-1, 1), u(-1, 1), u(-1, 1), u(-1, 1)) + quat(0.1f, 0, 0, 0); }
  std::vector<glm::quat> quats(std::size_t n) {
    std::vector<glm::quat> v(n);
    for (auto& x : v) x = q();
    return v;
  }
  std::vector<float> floats(std::size_t n, float a, float b) {
    std::vector<float> v(n);
    for (auto& x : v) x = u(a, b);
    return v;
  }
  template <class P>
  std::vector<P> points(std::size_t n) {
    std::vector<P> v(n);
    for (auto& p : v) {
      p.x = u(-10, 10), p.y = u(-10, 10), p.z = u(-10, 10);
      if constexpr (sizeof(P) == 16) p.w = u(-1, 1);
    }
    return v;
  }
};

// Runs `f` (which makes the call, sync or async per spec) and fills in the outcome.
template <class Out, class Call>
void finish(const CallSpec& s, std::vector<Out>& out, const std::vector<Out>& before, Call&& call,
            Outcome& o, bool keep) {
  try {
    if (s.async) {
      Future f = call(true);
      if (s.special == kCancel && f.cancel()) {
        o.cancelled = true;
        EXPECT_TRUE(f.ready());
        EXPECT_TRUE(f.cancelled());
      }
      f.wait();
    } else {
      (void)call(false);
    }
  } catch (const Error& e) {
    if (e.kind() != Error::Kind::InvalidArgument) throw;
    o.rejected = true;
  }
  if (o.cancelled) o.untouched = std::memcmp(out.data(), before.data(), out.size() * sizeof(Out)) == 0;
  o.hash = fnv(out.data(), out.size() * sizeof(Out));
  if (keep) {
    o.data.resize(out.size() * sizeof(Out) / sizeof(float));
    std::memcpy(o.data.data(), out.data(), out.size() * sizeof(Out));
  }
}

template <class P>
Outcome pointCall(Engine& e, const CallSpec& s, bool keep) {
  Inputs in(s.seed);
  const std::size_t n = s.n;
  const bool bad = s.special == kInvalid;
  auto src = in.template points<P>(n);
  std::vector<P> out = s.inPlace ? src : std::vector<P>(n + (bad && !s.inPlace ? 1 : 0), P(7.0f));
  const auto before = out;
  std::span<P> o(out);
  std::span<const P> i(src);
  const std::size_t m = n + (bad ? 1 : 0);  // a mismatched second array for an invalid call
  Outcome r;
  auto call = [&](auto&& sync, auto&& async) {
    finish(s, out, before, [&](bool a) { return a ? async() : (sync(), Future()); }, r, keep);
  };
  switch (s.kind) {
    case kRotate: {
      const glm::quat q = bad ? quat(0, 0, 0, 0) : in.q();
      if (s.inPlace) call([&] { e.rotate(q, o); }, [&] { return e.rotateAsync(q, o); });
      else call([&] { e.rotate(q, i, o); }, [&] { return e.rotateAsync(q, i, o); });
      break;
    }
    case kRotateEach: {
      const auto q = in.quats(m);
      if (s.inPlace) call([&] { e.rotate(q, o); }, [&] { return e.rotateAsync(q, o); });
      else call([&] { e.rotate(q, i, o); }, [&] { return e.rotateAsync(q, i, o); });
      break;
    }
    case kRodrigues: {
      const glm::dvec3 axis = bad ? glm::dvec3(0) : glm::dvec3(in.u(-1, 1), in.u(-1, 1), in.u(0.1f, 1));
      const double angle = in.u(-3, 3);
      if (s.inPlace) call([&] { e.rotateAxisAngle(axis, angle, o); }, [&] { return e.rotateAxisAngleAsync(axis, angle, o); });
      else call([&] { e.rotateAxisAngle(axis, angle, i, o); }, [&] { return e.rotateAxisAngleAsync(axis, angle, i, o); });
      break;
    }
    case kRodriguesEach: {
      std::vector<glm::vec4> aa(m);
      for (auto& a : aa) a = {in.u(-1, 1), in.u(-1, 1), in.u(0.1f, 1), in.u(-3, 3)};
      if (s.inPlace) call([&] { e.rotateAxisAngle(aa, o); }, [&] { return e.rotateAxisAngleAsync(aa, o); });
      else call([&] { e.rotateAxisAngle(aa, i, o); }, [&] { return e.rotateAxisAngleAsync(aa, i, o); });
      break;
    }
    case kTransform: {
      Pose pose;
      pose.rotation = bad ? glm::dquat(0, 0, 0, 0) : glm::dquat(in.q());
      pose.translation = {in.u(-5, 5), in.u(-5, 5), in.u(-5, 5)};
      if (s.inPlace) call([&] { e.transform(pose, o); }, [&] { return e.transformAsync(pose, o); });
      else call([&] { e.transform(pose, i, o); }, [&] { return e.transformAsync(pose, i, o); });
      break;
    }
    default: {  // kDeskew
      Pose a, b;
      a.rotation = glm::dquat(in.q());
      b.rotation = glm::dquat(in.q());
      a.translation = {in.u(-5, 5), 0, 1};
      b.translation = {0, in.u(-5, 5), 2};
      const auto tau = in.floats(m, 0, 1);
      const bool rotateOnly = (s.seed & 4) != 0;
      if (s.inPlace) {
        call([&] { e.transformInterpolated(a, b, tau, o, rotateOnly); },
             [&] { return e.transformInterpolatedAsync(a, b, tau, o, rotateOnly); });
      } else {
        call([&] { e.transformInterpolated(a, b, tau, i, o, rotateOnly); },
             [&] { return e.transformInterpolatedAsync(a, b, tau, i, o, rotateOnly); });
      }
      break;
    }
  }
  return r;
}

Outcome quatCall(Engine& e, const CallSpec& s, bool keep) {
  Inputs in(s.seed);
  const std::size_t n = s.n;
  const bool bad = s.special == kInvalid;
  const std::size_t m = n + (bad ? 1 : 0);
  auto a = in.quats(n);
  const auto b = in.quats(n);
  std::vector<glm::quat> out = s.inPlace ? a : std::vector<glm::quat>(n, quat(7, 7, 7, 7));
  const auto before = out;
  std::span<glm::quat> o(out);
  std::span<const glm::quat> first = s.inPlace ? std::span<const glm::quat>(out) : std::span<const glm::quat>(a);
  Outcome r;
  auto call = [&](auto&& sync, auto&& async) {
    finish(s, out, before, [&](bool as) { return as ? async() : (sync(), Future()); }, r, keep);
  };
  switch (s.kind) {
    case kSlerpEach: {
      const auto t = in.floats(m, -0.2f, 1.2f);
      const auto path = (s.seed & 8) ? SlerpPath::Direct : SlerpPath::Shortest;
      call([&] { e.slerp(first, b, t, o, path); }, [&] { return e.slerpAsync(first, b, t, o, path); });
      break;
    }
    case kSlerpArc: {
      const auto t = in.floats(n, -0.2f, 1.2f);
      const glm::quat q0 = bad ? quat(0, 0, 0, 0) : in.q(), q1 = in.q();
      std::vector<glm::quat> arcOut(n, quat(7, 7, 7, 7));
      call([&] { e.slerp(q0, q1, t, o); }, [&] { return e.slerpAsync(q0, q1, t, o); });
      break;
    }
    case kComposeEach: {
      const auto bb = in.quats(m);
      call([&] { e.compose(first, bb, o); }, [&] { return e.composeAsync(first, bb, o); });
      break;
    }
    default: {  // kComposeRight
      const glm::quat q = bad ? quat(0, 0, 0, 0) : in.q();
      call([&] { e.compose(first, q, o); }, [&] { return e.composeAsync(first, q, o); });
      break;
    }
  }
  return r;
}

Outcome execute(Engine& e, const CallSpec& s, bool keep) {
  switch (s.kind) {
    case kSlerpEach: case kSlerpArc: case kComposeEach: case kComposeRight: return quatCall(e, s, keep);
    default: return s.vec4 ? pointCall<glm::vec4>(e, s, keep) : pointCall<glm::vec3>(e, s, keep);
  }
}

// 2000 calls per thread (VKROT_STRESS_CALLS overrides: the TSan stage uses fewer).
unsigned callsPerThread(Backend) {
  if (const char* v = std::getenv("VKROT_STRESS_CALLS")) return static_cast<unsigned>(std::atoi(v));
  return 2000;
}

std::vector<std::vector<CallSpec>> randomCalls(unsigned threads, unsigned calls, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::vector<CallSpec>> all(threads);
  for (unsigned t = 0; t < threads; ++t) {
    for (unsigned c = 0; c < calls; ++c) {
      CallSpec s{};
      s.kind = static_cast<Kind>(rng() % kKinds);
      const unsigned size = rng() % 1000;
      // Mostly small calls, a few large ones, and one of 1 M points per run.
      s.n = (t == 0 && c == 0) ? std::size_t(1) << 20
            : size < 900      ? 1 + rng() % 256
            : size < 995      ? 257 + rng() % 20000
                              : 20000 + rng() % 120000;
      s.vec4 = rng() % 2;
      s.inPlace = rng() % 2;
      s.async = rng() % 2;
      const unsigned sp = rng() % 100;
      s.special = sp < 4 ? kInvalid : (sp < 8 && s.async ? kCancel : kNormal);
      s.seed = static_cast<std::uint32_t>(rng());
      all[t].push_back(s);
    }
  }
  return all;
}

// |a - b| <= tol (1 + |b|) per float; the kernels' documented bounds are far tighter
// (rotate 8 FLT_EPSILON |p|, slerp 4e-7 rad): this catches wrong data, not rounding.
bool close(const std::vector<float>& a, const std::vector<float>& b, float tol) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) != std::isnan(b[i])) return false;
    if (!std::isnan(a[i]) && std::abs(a[i] - b[i]) > tol * (1 + std::abs(b[i]))) return false;
  }
  return true;
}

class SharedEngine : public GpuTest, public ::testing::WithParamInterface<Backend> {};
INSTANTIATE_TEST_SUITE_P(Backends, SharedEngine,
                         ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu), backendName);

TEST_P(SharedEngine, SixteenThreadsOfRandomCallsGiveTheSerialBits) {
  constexpr unsigned kThreads = 16;
  const unsigned calls = callsPerThread(GetParam());
  Engine engine(optionsFor(GetParam()));
  Engine reference(optionsFor(Backend::Cpu));
  const auto specs = randomCalls(kThreads, calls, 20261217);

  // Serially: the expected bits, each checked against the CPU reference.
  std::vector<std::vector<Outcome>> expected(kThreads);
  unsigned rejected = 0;
  for (unsigned t = 0; t < kThreads; ++t) {
    for (const auto& s : specs[t]) {
      CallSpec serial = s;
      if (serial.special == kCancel) serial.special = kNormal;
      Outcome got = execute(engine, serial, true);
      const Outcome want = execute(reference, serial, true);
      ASSERT_EQ(got.rejected, s.special == kInvalid) << "kind " << s.kind << " n " << s.n;
      rejected += got.rejected;
      ASSERT_TRUE(close(got.data, want.data, 2e-5f)) << "kind " << s.kind << " n " << s.n;
      got.data.clear();
      expected[t].push_back(std::move(got));
    }
  }
  EXPECT_GT(rejected, 0u);

  // At once, from 16 threads.
  std::atomic<unsigned> mismatches{0}, cancelled{0}, touched{0};
  std::mutex firstMutex;
  std::string first;
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (std::size_t c = 0; c < specs[t].size(); ++c) {
        const auto& s = specs[t][c];
        Outcome got;
        try {
          got = execute(engine, s, false);
        } catch (const std::exception& e) {
          ++mismatches;
          std::lock_guard lock(firstMutex);
          if (first.empty()) first = e.what();
          continue;
        }
        if (got.cancelled) {
          ++cancelled;
          touched += !got.untouched;
          continue;
        }
        if (got.rejected != expected[t][c].rejected || got.hash != expected[t][c].hash) {
          ++mismatches;
          std::lock_guard lock(firstMutex);
          if (first.empty()) first = "thread " + std::to_string(t) + " call " + std::to_string(c) +
                                     " kind " + std::to_string(s.kind) + " n " + std::to_string(s.n);
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches.load(), 0u) << first;
  EXPECT_EQ(touched.load(), 0u) << "a cancelled call wrote its output";
  const auto st = engine.stats();
  std::printf("[ stress   ] %s: %u calls/thread, %u cancelled; stats: %llu calls, %llu submits, "
              "%.2f calls/submit, %llu queue waits, peak staging %llu bytes\n",
              engine.describe().c_str(), calls, cancelled.load(), (unsigned long long)st.calls,
              (unsigned long long)st.submits, st.callsPerSubmit, (unsigned long long)st.queueWaits,
              (unsigned long long)st.peakStagingBytes);
}

// ------------------------------------------------------------------ async, cancel, wait_for

TEST(AsyncCalls, WaitForTimesOutAndAQueuedCallCanBeCancelled) {
  // The scalar reference has one async worker: b cannot start before a has finished.
  Engine e(optionsFor(Backend::Cpu));
  std::vector<glm::vec4> big(std::size_t(1) << 24, glm::vec4(1, 2, 3, 1));
  std::vector<glm::vec3> small(10, glm::vec3(1, 0, 0));
  const auto smallBefore = small;
  Future a = e.rotateAsync(quat(0, 0, 0, 1), big);
  Future b = e.rotateAsync(quat(0, 0, 0, 1), small);
  EXPECT_FALSE(a.wait_for(std::chrono::microseconds(100))) << "16 M scalar rotations took under 100 us";
  ASSERT_FALSE(a.ready());
  EXPECT_TRUE(b.cancel());
  EXPECT_TRUE(b.ready());
  EXPECT_TRUE(b.cancelled());
  EXPECT_FALSE(b.cancel());
  b.wait();  // returns at once, no error
  a.wait();
  EXPECT_FALSE(a.cancel()) << "a finished call cannot be cancelled";
  EXPECT_FALSE(a.cancelled());
  EXPECT_EQ(big.back(), glm::vec4(-1, -2, 3, 1));
  EXPECT_EQ(small, smallBefore) << "the cancelled call ran";
  Future none;
  EXPECT_FALSE(none.valid());
  EXPECT_THROW(none.wait(), Error);
}

class AsyncGpu : public GpuTest {};

TEST_F(AsyncGpu, ABadCallFailsAloneInItsBatch) {
  Engine e(GpuEnvironment::options());
  constexpr int kCalls = 64;
  std::vector<std::vector<glm::vec4>> data(kCalls, std::vector<glm::vec4>(64, glm::vec4(1, 0, 0, 5)));
  std::vector<glm::quat> tooShort(10, quat(1, 0, 0, 0));
  std::vector<Future> futures;
  for (int k = 0; k < kCalls; ++k) {
    if (k % 5 == 3) {
      futures.push_back(e.rotateAsync(tooShort, data[k]));  // 10 quaternions for 64 points
    } else if (k % 7 == 2) {
      futures.push_back(e.rotateAsync(quat(0, 0, 0, 0), data[k]));  // a zero quaternion
    } else {
      futures.push_back(e.rotateAsync(quat(0, 0, 0, 1), data[k]));
    }
  }
  for (int k = 0; k < kCalls; ++k) {
    if (k % 5 == 3 || k % 7 == 2) {
      try {
        futures[k].wait();
        ADD_FAILURE() << "call " << k << " was not rejected";
      } catch (const Error& err) {
        EXPECT_EQ(err.kind(), Error::Kind::InvalidArgument);
      }
      EXPECT_EQ(data[k][0], glm::vec4(1, 0, 0, 5)) << "a rejected call wrote its output";
    } else {
      futures[k].wait();
      EXPECT_EQ(data[k][0], glm::vec4(-1, 0, 0, 5)) << k;
    }
  }
}

TEST_F(AsyncGpu, CallsFromManyThreadsShareSubmissions) {
  Engine e(GpuEnvironment::options());
  constexpr int kThreads = 16, kCalls = 100;
  std::vector<std::thread> threads;
  std::atomic<int> wrong{0};
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&] {
      std::vector<glm::vec3> p(64, glm::vec3(1, 2, 3));
      for (int c = 0; c < kCalls; ++c) {
        e.rotate(quat(0, 0, 0, 1), p);
        wrong += p[63] != (c % 2 == 0 ? glm::vec3(-1, -2, 3) : glm::vec3(1, 2, 3));
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(wrong.load(), 0);
  const auto s = e.stats();
  EXPECT_EQ(s.calls, std::uint64_t(kThreads * kCalls));
  EXPECT_GT(s.submits, 0u);
  EXPECT_LT(s.submits, s.calls) << "no two calls ever shared a submission";
  EXPECT_EQ(s.bytesIn, std::uint64_t(kThreads * kCalls) * 64 * 12);
  EXPECT_EQ(s.bytesOut, s.bytesIn);
  std::printf("[ batching ] %llu calls in %llu submits (%.1f per submit), %llu queue waits\n",
              (unsigned long long)s.calls, (unsigned long long)s.submits, s.callsPerSubmit,
              (unsigned long long)s.queueWaits);
}

// ------------------------------------------------------------------ one shared device

TEST_F(AsyncGpu, EnginesShareOneDeviceUnlessAskedNotTo) {
  Engine a(GpuEnvironment::options());
  Engine b(GpuEnvironment::options());
  auto own = GpuEnvironment::options();
  own.shareDevice = false;
  Engine c(own);
  const auto* da = &EngineAccess::runtime(a)->sharedDevice();
  EXPECT_EQ(da, &EngineAccess::runtime(b)->sharedDevice());
  EXPECT_EQ(da, &EngineAccess::runtime(gpu())->sharedDevice());
  EXPECT_NE(da, &EngineAccess::runtime(c)->sharedDevice());
  std::vector<glm::vec3> p(100, glm::vec3(1, 0, 0)), r(100), s(100);
  a.rotate(quat(0, 0, 0, 1), p, r);
  b.rotate(quat(0, 0, 0, 1), p, s);
  EXPECT_EQ(r, s);
  EXPECT_EQ(r[0], glm::vec3(-1, 0, 0));
}

class DeviceLoss : public GpuTest {
 protected:
  void TearDown() override {
    gpu::testing::clearFaults();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
    GpuTest::TearDown();
  }
  std::string dir_ = std::filesystem::temp_directory_path() / ("vkrot-loss-" + std::to_string(getpid()));
};

TEST_F(DeviceLoss, TheNextEngineGetsAFreshDevice) {
  // Its own cache directory: a shared device of its own, not the suite's.
  auto options = GpuEnvironment::options();
  options.pipelineCacheDir = dir_;
  Engine a(options);
  Engine b(options);
  ASSERT_EQ(&EngineAccess::runtime(a)->sharedDevice(), &EngineAccess::runtime(b)->sharedDevice());
  std::vector<glm::vec3> p(100, glm::vec3(1, 0, 0));
  gpu::testing::injectFault(gpu::FaultPoint::Wait, vk::Result::eErrorDeviceLost);
  EXPECT_THROW(a.rotate(quat(0, 0, 0, 1), p), Error);
  try {
    b.rotate(quat(0, 0, 0, 1), p);
    ADD_FAILURE() << "the other Engine on the lost device still ran";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("lost in an earlier call"));
  }
  Engine fresh(options);
  EXPECT_NE(&EngineAccess::runtime(fresh)->sharedDevice(), &EngineAccess::runtime(a)->sharedDevice());
  fresh.rotate(quat(0, 0, 0, 1), p);
  EXPECT_EQ(p[0], glm::vec3(-1, 0, 0));
}

// ------------------------------------------------------------------ staging budget

TEST_F(AsyncGpu, StagingStaysWithinItsBudgetAndIsFreedWhenIdle) {
  auto options = GpuEnvironment::options();
  options.hostImport = false;  // every byte through staging
  options.maxStagingBytes = 64 << 10;
  options.stagingIdle = std::chrono::milliseconds(50);
  Engine tiny(options);
  Engine cpu(optionsFor(Backend::Cpu));
  std::vector<glm::vec4> in(100000), out(in.size()), want(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = glm::vec4(float(i % 97), 1, -float(i % 13), 2);
  const glm::quat q = quat(0.8f, 0.1f, 0.5f, 0.3f);
  tiny.rotate(q, in, out);
  cpu.rotate(q, in, want);
  for (std::size_t i = 0; i < in.size(); i += 997) {
    EXPECT_NEAR(glm::length(out[i] - want[i]), 0.0f, 1e-4f) << i;
  }
  // Bit-identical to one unbudgeted call.
  Engine roomy(GpuEnvironment::options());
  std::vector<glm::vec4> whole(in.size());
  roomy.rotate(q, in, whole);
  EXPECT_EQ(0, std::memcmp(whole.data(), out.data(), out.size() * sizeof(out[0])));
  const auto s = tiny.stats();
  EXPECT_GT(s.submits, 1u) << "the call was not split";
  EXPECT_GT(s.peakStagingBytes, 0u);
  EXPECT_LE(s.peakStagingBytes, options.maxStagingBytes);
  EXPECT_GT(s.stagingBytes, 0u);
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  std::vector<glm::vec4> one(1, glm::vec4(1, 0, 0, 0));
  tiny.rotate(q, one);
  EXPECT_LT(tiny.stats().stagingBytes, s.stagingBytes) << "idle staging was not freed";
}

// ------------------------------------------------------------------ pipeline cache race

TEST_F(AsyncGpu, EightProcessesWritingTheCacheLeaveAValidFile) {
  const std::string dir = std::filesystem::temp_directory_path() / ("vkrot-race-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::vector<pid_t> children;
  for (int k = 0; k < 8; ++k) {
    std::string path = VKROT_CACHE_WRITER;
    std::vector<char*> argv{path.data(), const_cast<char*>(dir.c_str()), nullptr};
    pid_t pid = 0;
    ASSERT_EQ(posix_spawn(&pid, path.c_str(), nullptr, nullptr, argv.data(), environ), 0);
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "a writer failed: " << status;
  }
  std::size_t files = 0;
  std::string cacheFile;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    ++files;
    cacheFile = entry.path();
    EXPECT_THAT(cacheFile, ::testing::EndsWith(".bin")) << "a temporary file was left behind";
  }
  EXPECT_EQ(files, 1u);
  auto options = GpuEnvironment::options();
  options.pipelineCacheDir = dir;
  {
    Engine ninth(options);
    const auto& cache = EngineAccess::runtime(ninth)->pipelineCache();
    EXPECT_TRUE(cache.loaded()) << "the file was not a valid cache for this device";
    EXPECT_EQ(cache.path(), cacheFile);
    std::ifstream f(cacheFile, std::ios::binary);
    std::vector<char> c((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::vector<std::byte> blob(c.size());
    std::memcpy(blob.data(), c.data(), c.size());
    EXPECT_TRUE(gpu::pipelineCacheHeaderMatches(blob, EngineAccess::runtime(ninth)->context().properties()));
    // vkCreatePipelineCache accepted it (loaded() is set only after that) and the whole file
    // was written (lavapipe's cache data is the 32-byte header alone; other drivers add their
    // pipelines after it).
    EXPECT_GE(c.size(), 32u);
    std::vector<glm::vec3> p(10, glm::vec3(1, 0, 0));
    ninth.rotate(quat(0, 0, 0, 1), p);
    EXPECT_EQ(p[0], glm::vec3(-1, 0, 0));
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vkrot::test
