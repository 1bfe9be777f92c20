// PendingGate (--max-pending-bytes): the charges never pass the cap, calls past it are refused,
// queued calls are let read in arrival order as room is made, leave() is idempotent, and under
// many threads entering and leaving at random the charge ends at zero with its peak within the
// cap. Streams (StreamReads): a stream keeps its window's charge between chunks, enters again
// for each chunk behind the calls queued before it and is never refused then; a new call is
// refused when the windows with one message being read would not fit (so the first queued call
// can always read once no call is reading); a cancelled stream waiting for room is told to end
// and its callback never runs; many streams on many threads end with no charge left.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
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

TEST(PendingGate, AStreamHoldsItsWindowBetweenChunksAndIsNeverRefusedMidStream) {
  // Room for one read (100) and 3 windows (10 each) besides, not a fourth.
  PendingGate gate(135, 10, 100);
  int s = 0, a = 0, b = 0, c = 0;
  std::vector<int> order;
  EXPECT_EQ(gate.enter(&s, [] {}), PendingGate::Entry::Read);
  gate.hold(&s);  // its chunk was handed on: the window's charge stays
  EXPECT_EQ(gate.bytesInUse(), 10u);
  gate.hold(&s);  // not reading: nothing changes
  EXPECT_EQ(gate.bytesInUse(), 10u);
  EXPECT_EQ(gate.enter(&a, [&] { order.push_back(1); }), PendingGate::Entry::Read);  // 110
  EXPECT_EQ(gate.enter(&b, [&] { order.push_back(2); }), PendingGate::Entry::Queued);  // 120
  EXPECT_EQ(gate.enter(&c, [&] { order.push_back(3); }), PendingGate::Entry::Queued);  // 130
  EXPECT_EQ(gate.calls(), 4u);
  // A fifth call: 4 windows + one read = 140 > 135.
  int d = 0;
  EXPECT_EQ(gate.enter(&d, [] {}), PendingGate::Entry::Refused);
  // The stream's next chunk: it queues behind b and c (its window's charge moves with it) and
  // is not refused, though the gate is full.
  EXPECT_EQ(gate.enter(&s, [&] { order.push_back(0); }), PendingGate::Entry::Queued);
  EXPECT_EQ(gate.bytesInUse(), 130u);
  EXPECT_EQ(gate.enter(&s, [] {}), PendingGate::Entry::Queued);  // already queued: unchanged
  EXPECT_EQ(gate.bytesInUse(), 130u);
  gate.leave(&a);  // b reads (120)
  EXPECT_EQ(order, (std::vector<int>{2}));
  gate.hold(&b);  // b keeps its window (30): c reads (120)
  EXPECT_EQ(order, (std::vector<int>{2, 3}));
  EXPECT_EQ(gate.bytesInUse(), 120u);
  gate.leave(&c);  // the stream reads (b's window and its read: 110)
  EXPECT_EQ(order, (std::vector<int>{2, 3, 0}));
  EXPECT_EQ(gate.enter(&s, [] {}), PendingGate::Entry::Read);  // already reading: unchanged
  EXPECT_EQ(gate.bytesInUse(), 110u);
  gate.hold(&s);
  EXPECT_EQ(gate.bytesInUse(), 20u);
  EXPECT_EQ(gate.enter(&s, [] {}), PendingGate::Entry::Read);  // nothing queued, it fits
  EXPECT_EQ(gate.bytesInUse(), 110u);
  gate.leave(&s);
  gate.leave(&b);
  EXPECT_EQ(gate.bytesInUse(), 0u);
  EXPECT_EQ(gate.calls(), 0u);
  EXPECT_LE(gate.peakBytes(), 135u);
}

TEST(PendingGate, WithNoCallReadingTheFirstQueuedOneCanRead) {
  // Two windows held by streams and one queued call: once nothing reads, it reads.
  PendingGate gate(125, 10, 100);
  int s1 = 0, s2 = 0, q = 0;
  bool read = false;
  EXPECT_EQ(gate.enter(&s1, [] {}), PendingGate::Entry::Read);
  EXPECT_EQ(gate.enter(&s2, [] {}), PendingGate::Entry::Queued);
  EXPECT_EQ(gate.enter(&q, [&] { read = true; }), PendingGate::Entry::Queued);
  gate.hold(&s1);  // s2 reads: 10 + 100 + 10
  EXPECT_FALSE(read);
  gate.hold(&s2);  // 30: q reads
  EXPECT_TRUE(read);
  EXPECT_EQ(gate.bytesInUse(), 120u);
  gate.leave(&q);
  gate.leave(&s1);
  gate.leave(&s2);
  EXPECT_EQ(gate.bytesInUse(), 0u);
}

TEST(StreamReads, ReadsNowWaitsForRoomAndIsRefusedOnlyAtItsFirstRead) {
  PendingGate gate(125, 10, 100);
  int holder = 0;
  EXPECT_EQ(gate.enter(&holder, [] {}), PendingGate::Entry::Read);
  int started = 0;
  StreamReads stream(&gate, &stream);
  EXPECT_EQ(stream.next([&] { started++; }), StreamReads::Next::Waiting);
  EXPECT_EQ(gate.bytesInUse(), 110u);
  gate.leave(&holder);  // room: the stream's read is started by the gate
  EXPECT_EQ(started, 1);
  EXPECT_EQ(gate.bytesInUse(), 100u);
  stream.handedOn();
  EXPECT_EQ(gate.bytesInUse(), 10u);
  // Two more calls fill the gate (10 + 100 + 10): a new stream is refused, this one is not.
  int a = 0, b = 0;
  EXPECT_EQ(gate.enter(&a, [] {}), PendingGate::Entry::Read);
  EXPECT_EQ(gate.enter(&b, [] {}), PendingGate::Entry::Queued);
  StreamReads refused(&gate, &refused);
  EXPECT_EQ(refused.next([] {}), StreamReads::Next::Refused);
  EXPECT_EQ(stream.next([&] { started++; }), StreamReads::Next::Waiting);
  gate.leave(&a);  // b reads; the stream still waits
  EXPECT_EQ(started, 1);
  gate.leave(&b);  // the stream reads
  EXPECT_EQ(started, 2);
  stream.handedOn();
  EXPECT_EQ(stream.next([&] { started++; }), StreamReads::Next::Read);  // room: at once
  EXPECT_EQ(started, 2);
  stream.close();
  EXPECT_EQ(stream.next([] {}), StreamReads::Next::Stopped);
  stream.handedOn();  // after close: nothing
  EXPECT_EQ(gate.bytesInUse(), 0u);
  EXPECT_EQ(gate.calls(), 0u);
}

TEST(StreamReads, ACancelledWaitingStreamIsToldToEndAndNeverStarts) {
  PendingGate gate(125, 10, 100);
  int holder = 0;
  EXPECT_EQ(gate.enter(&holder, [] {}), PendingGate::Entry::Read);
  StreamReads waiting(&gate, &waiting), reading(&gate, &reading);
  bool started = false;
  EXPECT_EQ(waiting.next([&] { started = true; }), StreamReads::Next::Waiting);
  EXPECT_TRUE(waiting.cancel());  // waiting: the caller ends the stream
  EXPECT_FALSE(waiting.cancel());
  EXPECT_EQ(gate.bytesInUse(), 100u);
  gate.leave(&holder);
  EXPECT_FALSE(started);
  EXPECT_EQ(reading.next([] {}), StreamReads::Next::Read);
  EXPECT_FALSE(reading.cancel());  // a read outstanding ends it
  EXPECT_EQ(reading.next([] {}), StreamReads::Next::Stopped);
  EXPECT_EQ(gate.bytesInUse(), 0u);
  // Without a gate every read starts at once.
  StreamReads ungated(nullptr, &ungated);
  EXPECT_EQ(ungated.next([] {}), StreamReads::Next::Read);
  EXPECT_FALSE(ungated.cancel());
}

TEST(StreamReads, ManyStreamsOnManyThreadsLeaveNoCharge) {
  // 24 streams of 40 chunks each, their reads started from other streams' threads, some
  // cancelled at random: every chunk either read or the stream ended, no charge left.
  constexpr std::uint64_t kCap = 400, kWait = 5, kRead = 100;
  PendingGate gate(kCap, kWait, kRead);
  std::atomic<int> chunks{0}, refused{0}, cancelled{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 24; ++t) {
    threads.emplace_back([&, t] {
      std::mt19937 rng(static_cast<unsigned>(t));
      StreamReads stream(&gate, &rng);
      std::mutex m;
      std::condition_variable cv;
      bool go = false;
      for (int chunk = 0; chunk < 40; ++chunk) {
        {
          std::lock_guard lock(m);
          go = false;
        }
        const auto start = [&] {
          std::lock_guard lock(m);
          go = true;
          cv.notify_all();
        };
        const StreamReads::Next n = stream.next(start);
        if (n == StreamReads::Next::Refused) {
          refused++;
          EXPECT_EQ(chunk, 0);
          return;
        }
        ASSERT_NE(n, StreamReads::Next::Stopped);
        if (n == StreamReads::Next::Waiting && rng() % 8 == 0) {
          // Whether it was still waiting or its read had just been started, it ends here (and
          // `start` is not running once cancel() returns).
          if (stream.cancel()) cancelled++;
          return;
        }
        if (n == StreamReads::Next::Waiting) {
          std::unique_lock lock(m);
          cv.wait(lock, [&] { return go; });
        }
        EXPECT_LE(gate.bytesInUse(), kCap);
        chunks++;
        stream.handedOn();
      }
      stream.close();
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(gate.bytesInUse(), 0u);
  EXPECT_EQ(gate.calls(), 0u);
  EXPECT_LE(gate.peakBytes(), kCap);
  EXPECT_GT(chunks.load(), 0);
}

}  // namespace
}  // namespace vkrot::service
