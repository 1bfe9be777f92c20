#include "concurrency.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "vkrot/engine.hpp"

namespace bench {
namespace {

using Clock = std::chrono::steady_clock;

const glm::quat kQ = vkrot::ref::normalize(vkrot::ref::quatFromWxyz(0.8f, 0.2f, -0.4f, 0.3f));

struct Result {
  double callsPerSecond = 0, submitsPerCall = 0, p50us = 0, p99us = 0;
};

// `threads` threads each making calls of `n` xyzw points for about `seconds`.
Result threadsRow(vkrot::Engine& engine, unsigned threads, std::size_t n, double seconds) {
  const auto before = engine.stats();
  std::vector<std::vector<double>> latencies(threads);
  std::atomic<bool> go{false};
  std::vector<std::thread> pool;
  const auto deadline = std::chrono::duration<double>(seconds);
  for (unsigned t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      std::vector<glm::vec4> p(n, glm::vec4(1, 2, 3, 1));
      while (!go) std::this_thread::yield();
      const auto start = Clock::now();
      while (Clock::now() - start < deadline) {
        const auto a = Clock::now();
        engine.rotate(kQ, p);
        latencies[t].push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
      }
    });
  }
  const auto start = Clock::now();
  go = true;
  for (auto& th : pool) th.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  std::vector<double> all;
  for (auto& l : latencies) all.insert(all.end(), l.begin(), l.end());
  std::sort(all.begin(), all.end());
  const auto after = engine.stats();
  Result r;
  const double calls = double(after.calls - before.calls);
  r.callsPerSecond = calls / elapsed;
  r.submitsPerCall = calls > 0 ? double(after.submits - before.submits) / calls : 0;
  if (!all.empty()) {
    r.p50us = all[all.size() / 2];
    r.p99us = all[std::min(all.size() - 1, all.size() * 99 / 100)];
  }
  return r;
}

double seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

}  // namespace

int runConcurrency(bool quick) {
  const double rowSeconds = quick ? 0.05 : 1.0;
  std::printf("# many callers on one Engine (xyzw rotate in place; each row ~%.2f s)\n", rowSeconds);
  std::printf("%-44s %8s %8s %12s %10s %9s %9s %8s\n", "path", "points", "threads", "calls/s",
              "vs 1 thr", "submit/c", "p50 us", "p99 us");
  for (vkrot::Backend backend : {vkrot::Backend::Vulkan, vkrot::Backend::CpuFast}) {
    vkrot::EngineOptions options;
    options.backend = backend;
    std::unique_ptr<vkrot::Engine> engine;
    try {
      engine = std::make_unique<vkrot::Engine>(options);
    } catch (const vkrot::Error& e) {
      std::printf("%s: %s\n", vkrot::toString(backend), e.what());
      continue;
    }
    const std::string name = engine->describe().substr(0, 44);
    for (std::size_t n : {std::size_t(64), std::size_t(64) << 10}) {
      double one = 0;
      for (unsigned threads : {1u, 2u, 8u, 64u}) {
        const Result r = threadsRow(*engine, threads, n, rowSeconds);
        if (threads == 1) one = r.callsPerSecond;
        std::printf("%-44s %8zu %8u %12.0f %9.2fx %9.3f %9.1f %8.1f\n", name.c_str(), n, threads,
                    r.callsPerSecond, one > 0 ? r.callsPerSecond / one : 0.0, r.submitsPerCall, r.p50us,
                    r.p99us);
      }
    }
    if (backend != vkrot::Backend::Vulkan) continue;
    // Async pipelining: 8 M-point calls, one after another, against the same calls in flight
    // together (each on its own array).
    const std::size_t big = quick ? std::size_t(1) << 16 : std::size_t(8) << 20;
    constexpr int kCalls = 4;
    std::vector<std::vector<glm::vec4>> arrays(kCalls, std::vector<glm::vec4>(big, glm::vec4(1, 2, 3, 1)));
    for (auto& a : arrays) engine->rotate(kQ, a);  // warm: pipelines, staging
    const int reps = quick ? 1 : 3;
    double sync = 1e30, async = 1e30;
    for (int rep = 0; rep < reps; ++rep) {
      auto t0 = Clock::now();
      for (auto& a : arrays) engine->rotate(kQ, a);
      sync = std::min(sync, seconds(t0));
      t0 = Clock::now();
      std::vector<vkrot::Future> futures;
      for (auto& a : arrays) futures.push_back(engine->rotateAsync(kQ, a));
      for (auto& f : futures) f.wait();
      async = std::min(async, seconds(t0));
    }
    std::printf("%-44s %8zu  sync %.1f Mpts/s, async (%d in flight) %.1f Mpts/s: %.2fx\n", name.c_str(), big,
                kCalls * double(big) / sync / 1e6, kCalls, kCalls * double(big) / async / 1e6, sync / async);
  }
  return 0;
}

}  // namespace bench
