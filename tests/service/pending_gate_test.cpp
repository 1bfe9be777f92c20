// PendingGate (--max-pending-bytes): the charges never pass the cap, calls past it are refused,
// queued calls are let read in arrival order as room is made, leave() is idempotent, and under
// many threads entering and leaving at random the charge ends at zero with its peak within the
// cap.
#include <algorithm>
#include <atomic>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "pending_gate.hpp"

namespace vkrot::service {
namespace {

TEST(PendingGate, ReadsWhileTheyFitThenQueuesThenRefuses) {
  // Room for two reads (100 each), or two reads and up to 4 waiting calls (10 each).
  PendingGate gate(245, 10, 100);
  int a = 0, b = 0, c = 0, d = 0, e = 0, f = 0, g = 0;
  std::vector<int> order;
  EXPECT_EQ(gate.enter(&a, [] {}), PendingGate::Entry::Read);
  EXPECT_EQ(gate.enter(&b, [] {}), PendingGate::Entry::Read);
  EXPECT_EQ(gate.bytesInUse(), 200u);
  EXPECT_EQ(gate.enter(&c, [&] { order.push_back(3); }), PendingGate::Entry::Queued);
  EXPECT_EQ(gate.enter(&d, [&] { order.push_back(4); }), PendingGate::Entry::Queued);
  EXPECT_EQ(gate.enter(&e, [&] { order.push_back(5); }), PendingGate::Entry::Queued);
  EXPECT_EQ(gate.enter(&f, [&] { order.push_back(6); }), PendingGate::Entry::Queued);
  EXPECT_EQ(gate.bytesInUse(), 240u);
  EXPECT_EQ(gate.enter(&g, [] {}), PendingGate::Entry::Refused);  // 250 > 245
  EXPECT_EQ(gate.bytesInUse(), 240u);
  EXPECT_TRUE(order.empty());
  gate.leave(&a);  // 140: c reads (230); d would make 320
  EXPECT_EQ(order, (std::vector<int>{3}));
  EXPECT_EQ(gate.bytesInUse(), 230u);
  gate.leave(&a);  // idempotent
  gate.leave(&g);  // never entered
  EXPECT_EQ(gate.bytesInUse(), 230u);
  gate.leave(&e);  // a waiting call cancelled: its charge back, no read for it
  EXPECT_EQ(gate.bytesInUse(), 220u);
  gate.leave(&b);  // 120: d reads (210)
  EXPECT_EQ(order, (std::vector<int>{3, 4}));
  EXPECT_EQ(gate.bytesInUse(), 210u);
  gate.leave(&c);  // 110: f reads (200)
  EXPECT_EQ(order, (std::vector<int>{3, 4, 6}));
  gate.leave(&d);
  gate.leave(&f);
  EXPECT_EQ(gate.bytesInUse(), 0u);
  EXPECT_LE(gate.peakBytes(), 245u);
}

TEST(PendingGate, AQueuedCallWaitsBehindEarlierOnesEvenIfItWouldFit) {
  PendingGate gate(120, 10, 100);
  int a = 0, b = 0, c = 0;
  EXPECT_EQ(gate.enter(&a, [] {}), PendingGate::Entry::Read);
  EXPECT_EQ(gate.enter(&b, [] {}), PendingGate::Entry::Queued);
  gate.leave(&a);  // b reads (100), nothing left for c to read ahead of it
  EXPECT_EQ(gate.enter(&c, [] {}), PendingGate::Entry::Queued);
  EXPECT_EQ(gate.bytesInUse(), 110u);
  gate.leave(&b);
  gate.leave(&c);
  EXPECT_EQ(gate.bytesInUse(), 0u);
}

TEST(PendingGate, ManyThreadsNeverPassTheCap) {
  constexpr std::uint64_t kCap = 1000, kWait = 7, kRead = 150;
  PendingGate gate(kCap, kWait, kRead);
  std::atomic<int> reads{0}, refused{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      std::mt19937 rng(static_cast<unsigned>(t));
      std::vector<int> ids(64);
      std::vector<bool> inside(ids.size(), false);  // each call enters once, as in the server
      for (int round = 0; round < 2000; ++round) {
        const std::size_t i = rng() % ids.size();
        if (inside[i]) {
          gate.leave(&ids[i]);
          inside[i] = false;
          continue;
        }
        const PendingGate::Entry entry = gate.enter(&ids[i], [&reads] { reads++; });
        if (entry == PendingGate::Entry::Refused) refused++;
        if (entry == PendingGate::Entry::Read) reads++;
        inside[i] = entry != PendingGate::Entry::Refused;
        EXPECT_LE(gate.bytesInUse(), kCap);
      }
      for (std::size_t i = 0; i < ids.size(); ++i) {
        if (inside[i]) gate.leave(&ids[i]);
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(gate.bytesInUse(), 0u);
  EXPECT_LE(gate.peakBytes(), kCap);
  EXPECT_GT(reads.load(), 0);
  EXPECT_GT(refused.load(), 0);
}

}  // namespace
}  // namespace vkrot::service
