// After a fault or load test: the server is still up (an Info call succeeds and health is
// SERVING) and its peak resident memory (VmHWM) is within MemoryBound for its flags.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <thread>

#include <gtest/gtest.h>

#include "service/server_process.hpp"
#include "service/service_client.hpp"

namespace vkrot::test {

// Whether the bound is checked in this build. Under AddressSanitizer (scripts/test.sh's last
// stage) the server's RSS also holds ASan's shadow memory, redzones and its quarantine of freed
// blocks (256 MiB by default), several times the real figure (831 MiB against 164 MiB for the
// 10 000-connection test), so there only "still up" is checked; the first suite, built without
// it, checks the bound.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kMemoryBoundChecked = false;
#else
inline constexpr bool kMemoryBoundChecked = true;
#endif

// How long the first call after a fault may take to be answered. After 10 000 dropped
// connections the server still has to read each one's end; under a sanitizer that takes several
// times as long (a CI run under ASan + UBSan on 2 busy cores passed 10 s: DEADLINE_EXCEEDED,
// with the server up and answering the next call at once), so there the wait is 60 s. Either
// way the call waits for the channel to be ready rather than failing on its first connect.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr std::chrono::seconds kAnswerWithin{60};
#else
inline constexpr std::chrono::seconds kAnswerWithin{10};
#endif

// Expects `peakBytes` (a VmHWM) within `bound`, where this build checks it (kMemoryBoundChecked).
inline void expectPeakWithinBound(std::uint64_t peakBytes, const MemoryBound& bound) {
  if (kMemoryBoundChecked) {
    EXPECT_LE(peakBytes, bound.bytes())
        << "peak RSS " << (peakBytes >> 20) << " MiB over the bound " << bound.describe();
  } else {
    std::printf("[ memory ] the bound is not compared under AddressSanitizer (shadow memory, quarantine)\n");
  }
}

// Expects `server` to answer Info on `address` and health SERVING, and its VmHWM <= `bound`.
inline void expectServingWithinBound(ServerProcess& server, const std::string& address, const MemoryBound& bound) {
  EXPECT_TRUE(server.running());
  auto channel = channelTo(address);
  auto stub = vkrot::v1::RotationService::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(in(kAnswerWithin));
  ctx.set_wait_for_ready(true);
  vkrot::v1::InfoResponse info;
  const auto t0 = std::chrono::steady_clock::now();
  const grpc::Status s = stub->Info(&ctx, vkrot::v1::InfoRequest(), &info);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message() << " after " << waited << " s";
  EXPECT_EQ(healthStatus(*channel), 1);
  const MemoryStatus m = server.memory();
  ASSERT_TRUE(m.valid);
  expectPeakWithinBound(m.hwmBytes, bound);
  std::printf("[ memory ] Info answered in %.2f s; VmRSS %llu MiB, VmHWM %llu MiB, bound %s\n", waited,
              static_cast<unsigned long long>(m.rssBytes >> 20),
              static_cast<unsigned long long>(m.hwmBytes >> 20), bound.describe().c_str());
}

// Polls a process's VmHWM every 10 ms until stopped or the process ends: its peak seen
// includes a drain that ends in exit, when /proc can no longer be read afterwards.
class MemoryWatch {
 public:
  explicit MemoryWatch(pid_t pid)
      : thread_([this, pid] {
          while (!stop_) {
            const MemoryStatus m = readMemoryStatus(pid);
            if (!m.valid) return;
            if (m.hwmBytes > peak_) peak_ = m.hwmBytes;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
          }
        }) {}
  ~MemoryWatch() { finish(); }
  // Stops polling; returns the largest VmHWM seen.
  std::uint64_t finish() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return peak_;
  }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> peak_{0};
  std::thread thread_;
};

}  // namespace vkrot::test
