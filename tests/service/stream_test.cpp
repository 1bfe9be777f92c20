// The streaming RPCs of vkrot serve (lavapipe): response i answers request i, each checked
// against the long-double oracle; a bad chunk ends the stream naming its index and field;
// clients that cancel or vanish mid-stream leave the server serving.
#include <cfloat>
#include <cmath>

#include <gtest/gtest.h>

#include "service/memory_check.hpp"
#include "service/server_process.hpp"
#include "service/service_client.hpp"
#include "service/suite_server.hpp"
#include "support/double_reference.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;

class StreamTest : public UnixServerSuite<StreamTest> {};

double len(const glm::dvec3& v) { return std::sqrt(glm::dot(v, v)); }

v1::RotateRequest chunk(const std::vector<glm::vec3>& p, double angle) {
  v1::RotateRequest r;
  r.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  r.mutable_points()->set_data(bytesOf(p));
  for (double a : {0.0, 1.0, 0.0}) r.mutable_axis_angle()->add_axis(a);
  r.mutable_axis_angle()->set_angle(angle);
  return r;
}

TEST_F(StreamTest, RotateStreamAnswersEachChunkInOrder) {
  grpc::ClientContext ctx;
  ctx.set_deadline(in(30s));
  auto stream = stub_->RotateStream(&ctx);
  for (int i = 0; i < 12; ++i) {
    const auto p = randomPoints(std::size_t(1000 + 997 * i), unsigned(i));
    const double angle = 0.1 * (i + 1);
    ASSERT_TRUE(stream->Write(chunk(p, angle)));
    v1::PointsResponse resp;
    ASSERT_TRUE(stream->Read(&resp));
    const auto out = arrayOf<glm::vec3>(resp.points().data());
    ASSERT_EQ(out.size(), p.size()) << i;
    for (std::size_t k = 0; k < p.size(); ++k) {
      const glm::dvec3 e = rodriguesExact(glm::dvec3(0, 1, 0), angle, glm::dvec3(p[k]));
      ASSERT_LE(len(glm::dvec3(out[k]) - e), bounds::kRotateEps * FLT_EPSILON * len(glm::dvec3(p[k]))) << i << " " << k;
    }
  }
  stream->WritesDone();
  v1::PointsResponse extra;
  EXPECT_FALSE(stream->Read(&extra));
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(StreamTest, TransformAndDeskewStreams) {
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(in(30s));
    auto stream = stub_->TransformStream(&ctx);
    for (int i = 0; i < 4; ++i) {
      const auto p = randomPoints(3000, unsigned(100 + i));
      v1::TransformRequest r;
      r.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
      r.mutable_points()->set_data(bytesOf(p));
      auto* q = r.mutable_pose()->mutable_quaternion();
      q->set_order(v1::QUAT_ORDER_WXYZ);
      for (double c : {1.0, 0.0, 0.0, 0.0}) q->add_components(c);
      for (double t : {double(i), 2.0, -1.0}) r.mutable_pose()->add_translation(t);
      ASSERT_TRUE(stream->Write(r));
      v1::PointsResponse resp;
      ASSERT_TRUE(stream->Read(&resp));
      const auto out = arrayOf<glm::vec3>(resp.points().data());
      ASSERT_EQ(out.size(), p.size());
      for (std::size_t k = 0; k < p.size(); ++k) {
        const glm::dvec3 e = glm::dvec3(p[k]) + glm::dvec3(i, 2.0, -1.0);
        ASSERT_LE(len(glm::dvec3(out[k]) - e), FLT_EPSILON * (len(glm::dvec3(p[k])) + len(e)));
      }
    }
    stream->WritesDone();
    EXPECT_TRUE(stream->Finish().ok());
  }
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(in(30s));
    auto stream = stub_->DeskewStream(&ctx);
    const glm::dquat q1 = axisAngleExact(glm::dvec3(0, 0, 1), 0.2);
    for (int i = 0; i < 3; ++i) {
      const std::size_t n = 2000;
      const auto p = randomPoints(n, unsigned(200 + i));
      std::vector<float> t(n);
      for (std::size_t k = 0; k < n; ++k) t[k] = float(k) / float(n);
      v1::DeskewRequest r;
      r.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
      r.mutable_points()->set_data(bytesOf(p));
      r.mutable_start()->mutable_quaternion()->set_order(v1::QUAT_ORDER_XYZW);
      for (double c : {0.0, 0.0, 0.0, 1.0}) r.mutable_start()->mutable_quaternion()->add_components(c);
      r.mutable_end()->mutable_quaternion()->set_order(v1::QUAT_ORDER_XYZW);
      for (double c : {q1.x, q1.y, q1.z, q1.w}) r.mutable_end()->mutable_quaternion()->add_components(c);
      r.set_start_time(0);
      r.set_end_time(1);
      r.set_times_f32(bytesOf(t));
      r.set_rotate_only(true);
      ASSERT_TRUE(stream->Write(r));
      v1::PointsResponse resp;
      ASSERT_TRUE(stream->Read(&resp));
      const auto out = arrayOf<glm::vec3>(resp.points().data());
      ASSERT_EQ(out.size(), n);
      for (std::size_t k = 0; k < n; ++k) {
        const glm::dvec3 e = interpolatedExact(glm::dquat(1, 0, 0, 0), glm::dvec3(0.0), q1, glm::dvec3(0.0),
                                               double(t[k]), glm::dvec3(p[k]), true);
        ASSERT_LE(len(glm::dvec3(out[k]) - e),
                  (bounds::kDeskewRotation + bounds::kRotateEps * FLT_EPSILON) * len(glm::dvec3(p[k])));
      }
    }
    stream->WritesDone();
    EXPECT_TRUE(stream->Finish().ok());
  }
}

TEST_F(StreamTest, BadChunkEndsTheStreamNamingItsIndex) {
  grpc::ClientContext ctx;
  ctx.set_deadline(in(30s));
  auto stream = stub_->RotateStream(&ctx);
  v1::PointsResponse resp;
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(stream->Write(chunk(randomPoints(100, 1), 0.5)));
    ASSERT_TRUE(stream->Read(&resp));
  }
  v1::RotateRequest bad = chunk(randomPoints(100, 1), 0.5);
  bad.mutable_points()->mutable_data()->resize(1199);
  stream->Write(bad);
  EXPECT_FALSE(stream->Read(&resp));
  const grpc::Status s = stream->Finish();
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("request 2: points.data: byte length 1199"), std::string::npos) << s.error_message();
}

TEST_F(StreamTest, ClientsThatCancelOrVanishLeaveTheServerServing) {
  for (int round = 0; round < 20; ++round) {
    auto channel = channelTo(server_->unixAddress());
    auto stub = v1::RotationService::NewStub(channel);
    grpc::ClientContext ctx;
    auto stream = stub->RotateStream(&ctx);
    stream->Write(chunk(randomPoints(5000, unsigned(round)), 0.3));
    if (round % 2 == 0) {
      v1::PointsResponse resp;
      stream->Read(&resp);
    }
    ctx.TryCancel();  // mid-stream, a write perhaps still running
    stream->Finish();
  }
  grpc::ClientContext ctx;
  ctx.set_deadline(in(10s));
  v1::InfoResponse info;
  EXPECT_TRUE(stub_->Info(&ctx, v1::InfoRequest(), &info).ok());
  EXPECT_EQ(healthStatus(*channelTo(server_->unixAddress())), 1);
  EXPECT_TRUE(server_->running());
  expectServingWithinBound(*server_, server_->unixAddress(), MemoryBound::forFlags({"--backend", "vulkan"}, 1, 128 << 10));
}

}  // namespace
}  // namespace vkrot::test
