// A Vulkan device lost mid-run (tests/fault's VK_LAYER_VKROT_fault fails the k-th vkQueueSubmit
// with VK_ERROR_DEVICE_LOST, which then sticks on that device): the affected call gets
// UNAVAILABLE, health goes NOT_SERVING, the server recreates its engine on a new device and
// serves correct results again; its stop line counts the loss.
#include <cfloat>
#include <cmath>

#include <gtest/gtest.h>

#include "service/memory_check.hpp"
#include "service/server_process.hpp"
#include "service/service_client.hpp"
#include "support/double_reference.hpp"
#include "vkrot/bounds.hpp"

#ifndef VKROT_VK_FAULT_LAYER_DIR
#error "VKROT_VK_FAULT_LAYER_DIR: the directory of the fault layer's manifest"
#endif

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

grpc::Status rotateOnce(v1::RotationService::Stub& stub, const std::vector<glm::vec3>& p, bool* correct) {
  v1::RotateRequest r;
  r.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  r.mutable_points()->set_data(bytesOf(p));
  for (double a : {1.0, 0.0, 0.0}) r.mutable_axis_angle()->add_axis(a);
  r.mutable_axis_angle()->set_angle(0.75);
  grpc::ClientContext ctx;
  ctx.set_deadline(in(20s));
  v1::PointsResponse resp;
  const grpc::Status s = stub.Rotate(&ctx, r, &resp);
  *correct = false;
  if (s.ok()) {
    const auto out = arrayOf<glm::vec3>(resp.points().data());
    *correct = out.size() == p.size();
    for (std::size_t i = 0; *correct && i < p.size(); ++i) {
      const glm::dvec3 e = rodriguesExact(glm::dvec3(1, 0, 0), 0.75, glm::dvec3(p[i]));
      const glm::dvec3 d = glm::dvec3(out[i]) - e;
      *correct = std::sqrt(glm::dot(d, d)) <= bounds::kRotateEps * FLT_EPSILON * std::sqrt(glm::dot(e, e)) + 1e-30;
    }
  }
  return s;
}

TEST(ServiceDeviceLost, CallUnavailableThenEngineRecreated) {
  ServerOptions o;
  o.tcp = false;
  o.flags = {"--backend", "vulkan", "--workers", "2"};
  o.env = {{"VK_ADD_LAYER_PATH", VKROT_VK_FAULT_LAYER_DIR},
           {"VK_INSTANCE_LAYERS", "VK_LAYER_VKROT_fault"},
           {"VKROT_VK_FAULT_CALL", "vkQueueSubmit"},
           {"VKROT_VK_FAULT_NTH", "6"},
           {"VKROT_VK_FAULT_RESULT", "VK_ERROR_DEVICE_LOST"}};
  ServerProcess server(o);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  auto channel = channelTo(server.unixAddress());
  auto stub = v1::RotationService::NewStub(channel);
  const auto p = randomPoints(5000, 3);
  int okBefore = 0;
  grpc::Status lost;
  for (int i = 0; i < 40; ++i) {
    bool correct = false;
    const grpc::Status s = rotateOnce(*stub, p, &correct);
    if (!s.ok()) {
      lost = s;
      break;
    }
    EXPECT_TRUE(correct) << i;
    okBefore++;
  }
  ASSERT_EQ(lost.error_code(), grpc::StatusCode::UNAVAILABLE) << okBefore << " calls, then " << lost.error_message()
                                                              << "\n" << server.stderrText();
  EXPECT_NE(lost.error_message().find("device lost"), std::string::npos) << lost.error_message();
  // NOT_SERVING while the engine is recreated (it may already be back), then SERVING.
  int health = healthStatus(*channel);
  EXPECT_TRUE(health == 1 || health == 2) << health;
  for (int i = 0; i < 2000 && health != 1; ++i) {
    std::this_thread::sleep_for(10ms);
    health = healthStatus(*channel);
  }
  ASSERT_EQ(health, 1) << server.stderrText();
  for (int i = 0; i < 5; ++i) {
    bool correct = false;
    const grpc::Status s = rotateOnce(*stub, p, &correct);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_TRUE(correct);
  }
  EXPECT_NE(server.stderrText().find("\"event\":\"device-lost\""), std::string::npos);
  EXPECT_NE(server.stderrText().find("\"event\":\"device-recovered\""), std::string::npos);
  // The lost engine's memory is given back: one engine's staging in the bound.
  expectServingWithinBound(server, server.unixAddress(), MemoryBound::forFlags(o.flags, 1, 128 << 10));
  const Outcome& out = server.stop();
  EXPECT_TRUE(out.exited && out.code == 0) << out.describe() << "\n" << out.err;
  EXPECT_NE(out.err.find("\"device_losses\":1"), std::string::npos) << out.err;
}

TEST(ServiceDeviceLost, ExitsNonZeroWhenTheEngineCannotBeRecreated) {
  ServerOptions o;
  o.tcp = false;
  o.flags = {"--backend", "vulkan", "--test-fail-recreate"};
  o.env = {{"VK_ADD_LAYER_PATH", VKROT_VK_FAULT_LAYER_DIR},
           {"VK_INSTANCE_LAYERS", "VK_LAYER_VKROT_fault"},
           {"VKROT_VK_FAULT_CALL", "vkQueueSubmit"},
           {"VKROT_VK_FAULT_NTH", "3"},
           {"VKROT_VK_FAULT_RESULT", "VK_ERROR_DEVICE_LOST"}};
  ServerProcess server(o);
  ASSERT_TRUE(server.started()) << server.outcome().err;
  auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
  const auto p = randomPoints(5000, 4);
  grpc::Status lost;
  for (int i = 0; i < 40 && lost.ok(); ++i) {
    bool correct = false;
    lost = rotateOnce(*stub, p, &correct);
  }
  EXPECT_EQ(lost.error_code(), grpc::StatusCode::UNAVAILABLE) << lost.error_message();
  const Outcome& out = server.waitExit(20s);
  EXPECT_TRUE(out.exited) << out.describe();
  EXPECT_EQ(out.code, 4) << out.err;
  EXPECT_NE(out.err.find("\"event\":\"fatal\""), std::string::npos) << out.err;
}

}  // namespace
}  // namespace vkrot::test
