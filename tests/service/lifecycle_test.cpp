// vkrot serve's lifecycle and admission: SIGTERM under load with every call accounted for, the
// drain (health NOT_SERVING, new calls UNAVAILABLE, queued calls finished or refused at
// --drain-timeout), the bounded queue (RESOURCE_EXHAUSTED at once), deadlines that pass in the
// queue (not run), cancellation freeing a queued call's place, and 64 concurrent small callers.
// Slow calls are large de-skews on the scalar CPU backend (--backend cpu) with one worker.
#include <atomic>
#include <cfloat>
#include <cmath>
#include <future>
#include <thread>

#include <gtest/gtest.h>

#include "service/memory_check.hpp"
#include "service/server_process.hpp"
#include "service/service_client.hpp"
#include "support/double_reference.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

ServerOptions serverWith(std::vector<std::string> flags) {
  ServerOptions o;
  o.flags = std::move(flags);
  o.tcp = false;
  return o;
}

// A de-skew of n points (slow on the scalar backend: about 0.4 us a point).
v1::DeskewRequest slowRequest(std::size_t n) {
  v1::DeskewRequest r;
  r.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  r.mutable_points()->set_data(bytesOf(randomPoints(n, 21)));
  for (auto* pose : {r.mutable_start(), r.mutable_end()}) {
    pose->mutable_quaternion()->set_order(v1::QUAT_ORDER_XYZW);
    for (double c : {0.0, 0.1, 0.0, 1.0}) pose->mutable_quaternion()->add_components(c);
  }
  r.mutable_end()->mutable_quaternion()->set_components(2, 0.3);
  r.set_start_time(0);
  r.set_end_time(1);
  r.set_times_f32(std::string(n * 4, '\0'));
  return r;
}

v1::RotateRequest smallRotate(const std::vector<glm::vec3>& p) {
  v1::RotateRequest r;
  r.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  r.mutable_points()->set_data(bytesOf(p));
  r.mutable_axis_angle()->add_axis(0);
  r.mutable_axis_angle()->add_axis(0);
  r.mutable_axis_angle()->add_axis(1);
  r.mutable_axis_angle()->set_angle(0.5);
  return r;
}

bool rotatedCorrectly(const std::vector<glm::vec3>& p, const v1::PointsResponse& resp) {
  const auto out = arrayOf<glm::vec3>(resp.points().data());
  if (out.size() != p.size()) return false;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec3 e = rodriguesExact(glm::dvec3(0, 0, 1), 0.5, glm::dvec3(p[i]));
    const glm::dvec3 d = glm::dvec3(out[i]) - e;
    if (std::sqrt(glm::dot(d, d)) > bounds::kRotateEps * FLT_EPSILON * std::sqrt(glm::dot(e, e)) + 1e-30) return false;
  }
  return true;
}

// A slow call started on another thread.
struct Background {
  std::unique_ptr<grpc::ClientContext> ctx = std::make_unique<grpc::ClientContext>();
  v1::PointsResponse response;
  std::future<grpc::Status> status;
};
std::unique_ptr<Background> startDeskew(v1::RotationService::Stub& stub, const v1::DeskewRequest& r,
                                        std::chrono::milliseconds deadline = 30000ms) {
  auto b = std::make_unique<Background>();
  b->ctx->set_deadline(in(deadline));
  Background* raw = b.get();
  b->status = std::async(std::launch::async, [&stub, &r, raw] { return stub.Deskew(raw->ctx.get(), r, &raw->response); });
  return b;
}

long long stopField(const std::string& err, const std::string& key) {
  const std::size_t line = err.find("{\"event\":\"stop\"");
  if (line == std::string::npos) return -1;
  const std::size_t at = err.find("\"" + key + "\":", line);
  if (at == std::string::npos) return -1;
  return std::atoll(err.c_str() + at + key.size() + 3);
}

TEST(ServiceLifecycle, SigtermUnderLoadAccountsForEveryCall) {
  ServerProcess server(serverWith({"--backend", "vulkan", "--drain-timeout", "5s"}));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  constexpr int kThreads = 16;
  std::atomic<int> ok{0}, wrong{0}, unavailable{0}, other{0};
  std::atomic<bool> signalled{false};
  std::string otherMessage;
  std::mutex otherMutex;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
      for (int i = 0; i < 100000; ++i) {
        const auto p = randomPoints(std::size_t(64) << ((t + i) % 9), unsigned(t * 1000 + i));
        grpc::ClientContext ctx;
        ctx.set_deadline(in(10s));
        v1::PointsResponse resp;
        const grpc::Status s = stub->Rotate(&ctx, smallRotate(p), &resp);
        if (s.ok()) {
          (rotatedCorrectly(p, resp) ? ok : wrong)++;
        } else if (s.error_code() == grpc::StatusCode::UNAVAILABLE) {
          unavailable++;
          if (signalled) return;  // the server is going away
        } else {
          other++;
          std::lock_guard lock(otherMutex);
          otherMessage = std::to_string(s.error_code()) + " " + s.error_message();
        }
        if (signalled && i > 100000) return;
      }
    });
  }
  MemoryWatch watch(server.pid());
  std::this_thread::sleep_for(400ms);
  signalled = true;
  const Outcome& o = server.stop(15s);
  for (auto& t : threads) t.join();
  // Its peak RSS, under load and through the drain, within the bound for 16 callers of up to
  // 16,384 points (196,608 B).
  const MemoryBound bound = MemoryBound::forFlags({"--backend", "vulkan"}, kThreads, 200000);
  const std::uint64_t peak = watch.finish();
  EXPECT_GT(peak, 0u);
  expectPeakWithinBound(peak, bound);
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
  EXPECT_GT(ok.load(), 0);
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_EQ(other.load(), 0) << otherMessage << "\n" << o.err;
  EXPECT_EQ(unavailable.load() > 0, true);
  // The server counted at least every call that succeeded.
  EXPECT_GE(stopField(o.err, "completed"), ok.load()) << o.err;
}

// The slow calls below are small requests that each wait --test-call-delay-ms on the server's
// one worker first, so that the queue fills deterministically.
std::unique_ptr<Background> startSlow(v1::RotationService::Stub& stub, const v1::DeskewRequest& r,
                                      std::chrono::milliseconds deadline = 30000ms) {
  return startDeskew(stub, r, deadline);
}

TEST(ServiceLifecycle, DrainFinishesQueuedCallsAndRefusesNewOnes) {
  ServerProcess server(serverWith({"--backend", "cpu", "--workers", "1", "--test-call-delay-ms",
                                   "200", "--drain-timeout", "20s"}));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  auto channel = channelTo(server.unixAddress());
  auto stub = v1::RotationService::NewStub(channel);
  EXPECT_EQ(healthStatus(*channel), 1);
  const v1::DeskewRequest slow = slowRequest(1000);
  std::vector<std::unique_ptr<Background>> calls;
  for (int i = 0; i < 3; ++i) calls.push_back(startSlow(*stub, slow));
  std::this_thread::sleep_for(100ms);  // all three accepted: one running, two queued
  ::kill(server.pid(), SIGTERM);
  // Health goes NOT_SERVING and a new call is refused while the queue drains (~0.5 s).
  int health = 0;
  for (int i = 0; i < 100 && health != 2; ++i) {
    health = healthStatus(*channel);
    std::this_thread::sleep_for(2ms);
  }
  EXPECT_EQ(health, 2);
  grpc::ClientContext ctx;
  ctx.set_deadline(in(5s));
  v1::PointsResponse resp;
  const auto p = randomPoints(10, 1);
  const grpc::Status refused = stub->Rotate(&ctx, smallRotate(p), &resp);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAVAILABLE) << refused.error_message();
  for (auto& c : calls) {
    const grpc::Status s = c->status.get();
    EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
    EXPECT_EQ(c->response.count(), 1000u);
  }
  const Outcome& o = server.waitExit(20s);
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
  EXPECT_EQ(stopField(o.err, "accepted_at_signal"), 3) << o.err;
  EXPECT_EQ(stopField(o.err, "completed"), 3) << o.err;
  EXPECT_GE(stopField(o.err, "refused_draining"), 1) << o.err;
}

TEST(ServiceLifecycle, DrainTimeoutRefusesCallsNotStarted) {
  ServerProcess server(serverWith({"--backend", "cpu", "--workers", "1", "--test-call-delay-ms",
                                   "300", "--drain-timeout", "100ms"}));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
  const v1::DeskewRequest slow = slowRequest(1000);
  std::vector<std::unique_ptr<Background>> calls;
  for (int i = 0; i < 4; ++i) calls.push_back(startSlow(*stub, slow));
  std::this_thread::sleep_for(100ms);
  const Outcome& o = server.stop(20s);
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
  int ok = 0, unavailable = 0;
  for (auto& c : calls) {
    const grpc::Status s = c->status.get();
    if (s.ok()) ok++;
    else if (s.error_code() == grpc::StatusCode::UNAVAILABLE) unavailable++;
    else ADD_FAILURE() << s.error_code() << " " << s.error_message();
  }
  // The running one finished; the queued ones were refused at the timeout (or, on a busy
  // machine, a call that arrived after the signal was refused at once).
  EXPECT_GE(ok, 1);
  EXPECT_GE(unavailable, 1);
  EXPECT_EQ(ok + unavailable, 4);
  EXPECT_GE(stopField(o.err, "refused_at_drain_timeout") + stopField(o.err, "refused_draining"), 1) << o.err;
}

TEST(ServiceAdmission, FullQueueIsResourceExhaustedAtOnce) {
  // Each call's place: twice its ~12 KB request; room for one.
  ServerProcess server(serverWith({"--backend", "cpu", "--workers", "1", "--test-call-delay-ms",
                                   "400", "--max-queue-bytes", "40000"}));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
  const v1::DeskewRequest slow = slowRequest(1000);
  auto first = startSlow(*stub, slow);
  std::this_thread::sleep_for(100ms);
  grpc::ClientContext ctx;
  ctx.set_deadline(in(10s));
  v1::PointsResponse resp;
  const auto t0 = std::chrono::steady_clock::now();
  const grpc::Status s = stub->Deskew(&ctx, slow, &resp);
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
  EXPECT_NE(s.error_message().find("--max-queue-bytes"), std::string::npos) << s.error_message();
  // At once: not after the running call (a correctness property, not a speed one: the refusal
  // does not wait for a place).
  EXPECT_FALSE(first->status.wait_for(0ms) == std::future_status::ready && waited > 250ms);
  EXPECT_TRUE(first->status.get().ok());
  // Its place given back, the next one runs.
  grpc::ClientContext ctx2;
  ctx2.set_deadline(in(10s));
  EXPECT_TRUE(stub->Deskew(&ctx2, slow, &resp).ok());
  expectServingWithinBound(server, server.unixAddress(),
                           MemoryBound::forFlags({"--backend", "cpu", "--workers", "1", "--max-queue-bytes", "40000"}, 2, 20000));
}

TEST(ServiceAdmission, DeadlineInQueueIsNotRunAndCancelFreesThePlace) {
  // Room for the running call and one queued, not two.
  ServerProcess server(serverWith({"--backend", "cpu", "--workers", "1", "--test-call-delay-ms",
                                   "800", "--max-queue-bytes", "70000"}));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
  const v1::DeskewRequest slow = slowRequest(1000);
  auto running = startSlow(*stub, slow);
  std::this_thread::sleep_for(50ms);
  // Queued behind it with a short deadline: DEADLINE_EXCEEDED, never run.
  auto expiring = startSlow(*stub, slow, 100ms);
  EXPECT_EQ(expiring->status.get().error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  std::this_thread::sleep_for(20ms);
  // Queued, then cancelled by the client: its place is free at once for another call.
  auto cancelled = startSlow(*stub, slow);
  std::this_thread::sleep_for(50ms);
  cancelled->ctx->TryCancel();
  EXPECT_EQ(cancelled->status.get().error_code(), grpc::StatusCode::CANCELLED);
  std::this_thread::sleep_for(20ms);
  auto next = startSlow(*stub, slow);
  const grpc::Status s = next->status.get();
  EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  EXPECT_TRUE(running->status.get().ok());
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe();
  EXPECT_EQ(stopField(o.err, "completed"), 4) << o.err;  // running, expired, cancelled, next
  EXPECT_EQ(stopField(o.err, "expired_in_queue") + stopField(o.err, "cancelled_in_queue"), 2) << o.err;
  EXPECT_EQ(stopField(o.err, "refused_queue_full"), 0) << o.err;
}

TEST(ServiceAdmission, SixtyFourConcurrentSmallCallersAllCorrect) {
  ServerProcess server(serverWith({"--backend", "vulkan"}));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  auto channel = channelTo(server.unixAddress());
  std::atomic<int> good{0}, bad{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 64; ++t) {
    threads.emplace_back([&, t] {
      auto stub = v1::RotationService::NewStub(channel);
      for (int i = 0; i < 20; ++i) {
        const auto p = randomPoints(64, unsigned(t * 100 + i));
        grpc::ClientContext ctx;
        ctx.set_deadline(in(20s));
        v1::PointsResponse resp;
        const bool ok = stub->Rotate(&ctx, smallRotate(p), &resp).ok() && rotatedCorrectly(p, resp);
        (ok ? good : bad)++;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(bad.load(), 0);
  EXPECT_EQ(good.load(), 64 * 20);
  expectServingWithinBound(server, server.unixAddress(), MemoryBound::forFlags({"--backend", "vulkan"}, 64, 4096));
}

}  // namespace
}  // namespace vkrot::test
