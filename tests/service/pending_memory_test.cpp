// Messages not yet admitted under --max-pending-bytes, a hard cap (PendingGate): gRPC reads a
// unary message whole before a registered method sees it, so without the cap many concurrent
// callers sending messages just under --max-message-bytes make the server hold all of them at
// once. With it, the methods that carry points read a call's message only once the gate gives
// it room (charged twice gRPC's receive limit while read), calls waiting hold at most their
// flow-control window, and a call for which even that would pass the cap gets
// RESOURCE_EXHAUSTED naming the flag at once.
//  - Many concurrent large messages: every call ends OK (its points checked) or
//    RESOURCE_EXHAUSTED naming --max-pending-bytes or --max-queue-bytes, never anything else;
//    the peak RSS (VmHWM) is within the documented bound, whose pending term is the cap (and
//    which, with 32 messages of 4 MB in flight, the server without the cap passes).
//  - Refusal: a call that holds the only read slot (it never sends its message), two calls
//    that queue behind it, and a fourth that the cap refuses with a status naming the flag; once
//    the first is cancelled the queued ones run.
#include <atomic>
#include <mutex>
#include <string>
#include <thread>

#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include "service/memory_check.hpp"
#include "service/pending_support.hpp"
#include "service/server_process.hpp"
#include "service/service_client.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

TEST(ServicePendingMemory, ManyConcurrentLargeMessagesStayWithinTheCap) {
  // 4 MiB messages, room for two admitted calls (2 x 2 x 4 MB), a cap of two messages read at
  // once (2 x 34 MiB) and 32 calls waiting, 32 callers.
  const std::uint64_t cap = 2 * readCharge(4194304) + 32 * kWaitCharge;
  const std::vector<std::string> flags = {"--backend", "cpu-fast", "--workers", "4",
                                          "--max-queue-bytes", "16777216", "--max-message-bytes",
                                          "4194304", "--max-pending-bytes", std::to_string(cap)};
  ServerOptions so;
  so.flags = flags;
  so.tcp = false;
  ServerProcess server(so);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  MemoryWatch watch(server.pid());

  constexpr int kCallers = 32, kCalls = 3;
  const auto p = randomPoints(349000, 11);  // 4,188,000 B of points, just under the limit
  const v1::RotateRequest req = rotateRequest(p);
  ASSERT_LT(req.ByteSizeLong(), 4194304u);
  std::atomic<int> ok{0}, pendingFull{0}, queueFull{0}, other{0};
  std::mutex otherMutex;
  std::string otherExample;
  std::vector<std::thread> threads;
  for (int t = 0; t < kCallers; ++t) {
    threads.emplace_back([&] {
      auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
      for (int i = 0; i < kCalls; ++i) {
        grpc::ClientContext ctx;
        ctx.set_deadline(in(60s));
        v1::PointsResponse resp;
        const grpc::Status s = stub->Rotate(&ctx, req, &resp);
        const bool exhausted = s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED;
        if (s.ok() && rotatedCorrectly(p, resp)) {
          ok++;
        } else if (exhausted && s.error_message().find("--max-pending-bytes") != std::string::npos) {
          pendingFull++;
        } else if (exhausted && s.error_message().find("--max-queue-bytes") != std::string::npos) {
          queueFull++;
        } else {
          other++;
          std::lock_guard lock(otherMutex);
          otherExample = std::to_string(s.error_code()) + " " + s.error_message();
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  const std::uint64_t peak = watch.finish();
  std::printf("[ pending ] %d OK, %d refused by --max-pending-bytes, %d by --max-queue-bytes, %d other; peak RSS %llu MiB\n",
              ok.load(), pendingFull.load(), queueFull.load(), other.load(),
              static_cast<unsigned long long>(peak >> 20));
  EXPECT_EQ(other.load(), 0) << otherExample;
  EXPECT_EQ(ok + pendingFull + queueFull + other, kCallers * kCalls);
  EXPECT_GT(ok.load(), 0);
  const MemoryBound bound = MemoryBound::forFlags(flags, kCallers, req.ByteSizeLong() + 64);
  expectPeakWithinBound(peak, bound);
  expectServingWithinBound(server, server.unixAddress(), bound);
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
  EXPECT_NE(o.err.find("\"refused_pending_full\":" + std::to_string(pendingFull.load())), std::string::npos) << o.err;
}

TEST(ServicePendingMemory, ACallPastTheCapIsRefusedNamingTheFlag) {
  // Room for one message being read and two calls waiting, not three.
  const std::uint64_t cap = readCharge(1048576) + 2 * kWaitCharge + kWaitCharge / 2;
  ServerOptions so;
  so.flags = {"--backend", "cpu", "--workers", "2", "--max-message-bytes", "1048576",
              "--max-pending-bytes", std::to_string(cap)};
  so.tcp = false;
  ServerProcess server(so);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  auto channel = channelTo(server.unixAddress());

  // The first call takes the read slot and never sends its message.
  grpc::GenericStub generic(channel);
  grpc::ClientContext holdCtx;
  holdCtx.set_deadline(in(60s));
  grpc::CompletionQueue cq;
  auto hold = generic.PrepareCall(&holdCtx, "/vkrot.v1.RotationService/Rotate", &cq);
  hold->StartCall(reinterpret_cast<void*>(1));
  void* tag = nullptr;
  bool tagOk = false;
  ASSERT_TRUE(cq.Next(&tag, &tagOk));
  ASSERT_TRUE(tagOk);
  std::this_thread::sleep_for(300ms);

  const auto p = randomPoints(64, 5);
  const v1::RotateRequest req = rotateRequest(p);
  std::atomic<int> queuedOk{0};
  std::vector<std::thread> queued;
  for (int i = 0; i < 2; ++i) {
    queued.emplace_back([&] {
      auto stub = v1::RotationService::NewStub(channel);
      grpc::ClientContext ctx;
      ctx.set_deadline(in(60s));
      v1::PointsResponse resp;
      const grpc::Status s = stub->Rotate(&ctx, req, &resp);
      EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
      if (s.ok() && rotatedCorrectly(p, resp)) queuedOk++;
    });
  }
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(queuedOk.load(), 0) << "the queued calls ran while the read slot was held";
  {
    auto stub = v1::RotationService::NewStub(channel);
    grpc::ClientContext ctx;
    ctx.set_deadline(in(10s));
    v1::PointsResponse resp;
    const grpc::Status s = stub->Rotate(&ctx, req, &resp);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
    EXPECT_NE(s.error_message().find("--max-pending-bytes"), std::string::npos) << s.error_message();
    // Calls that carry no points are not gated.
    grpc::ClientContext infoCtx;
    infoCtx.set_deadline(in(10s));
    v1::InfoResponse info;
    EXPECT_TRUE(stub->Info(&infoCtx, v1::InfoRequest(), &info).ok());
  }
  holdCtx.TryCancel();
  for (auto& t : queued) t.join();
  EXPECT_EQ(queuedOk.load(), 2);
  grpc::Status holdStatus;
  hold->Finish(&holdStatus, reinterpret_cast<void*>(2));
  cq.Shutdown();
  while (cq.Next(&tag, &tagOk)) {
  }
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
}

TEST(ServicePendingMemory, ACapBelowOneMessageIsRefusedAtStart) {
  ServerOptions so;
  so.flags = {"--backend", "cpu", "--max-message-bytes", "4194304", "--max-pending-bytes", "16777216"};
  so.tcp = false;
  ServerProcess server(so);
  EXPECT_FALSE(server.started());
  EXPECT_NE(server.outcome().err.find("--max-pending-bytes 16777216"), std::string::npos) << server.outcome().err;
}

}  // namespace
}  // namespace vkrot::test
