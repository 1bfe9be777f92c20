// vkrot serve, end to end: a real server child (server_process.hpp) on lavapipe (--backend
// vulkan) and on the CPU fast path, called over its Unix socket and TCP loopback. Every RPC's
// results against the CPU reference (vkrot::ref, float: the formula the kernels evaluate) and
// the long-double oracle (support/double_reference.hpp) at the engine's documented bounds
// (vkrot/bounds.hpp); request checks; health; reflection; limits.
#include <cfloat>
#include <cmath>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "service/memory_check.hpp"
#include "service/server_process.hpp"
#include "service/suite_server.hpp"
#include "service/service_client.hpp"
#include "support/double_reference.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
namespace v1 = vkrot::v1;
constexpr double kEps = FLT_EPSILON;

ServerOptions serverWith(std::vector<std::string> flags, bool tcp = true) {
  ServerOptions o;
  o.flags = std::move(flags);
  o.tcp = tcp;
  return o;
}

double len(const glm::dvec3& v) { return std::sqrt(glm::dot(v, v)); }

// One server for the suite: lavapipe.
class ServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    startSuiteServer(server_, serverWith({"--backend", "vulkan"}));
  }
  static void TearDownTestSuite() { stopSuiteServer(server_); }
  void SetUp() override {
    channel_ = channelTo(server_->unixAddress());
    stub_ = v1::RotationService::NewStub(channel_);
  }
  grpc::Status rotate(const v1::RotateRequest& r, v1::PointsResponse* out) {
    grpc::ClientContext ctx;
    ctx.set_deadline(in(10s));
    return stub_->Rotate(&ctx, r, out);
  }
  static ServerProcess* server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::RotationService::Stub> stub_;
};
ServerProcess* ServiceTest::server_ = nullptr;

v1::Points pointsF32(const std::vector<glm::vec3>& p) {
  v1::Points out;
  out.set_layout(v1::POINT_LAYOUT_XYZ_F32);
  out.set_data(bytesOf(p));
  return out;
}

void setQuat(v1::Quaternion* q, const glm::dquat& v, v1::QuatOrder order) {
  q->set_order(order);
  if (order == v1::QUAT_ORDER_WXYZ) {
    for (double c : {v.w, v.x, v.y, v.z}) q->add_components(c);
  } else {
    for (double c : {v.x, v.y, v.z, v.w}) q->add_components(c);
  }
}

const glm::dquat kQ = glm::normalize(ref::quatFromWxyz(0.8, 0.3, -0.4, 0.33));

TEST_F(ServiceTest, RotateQuaternionMatchesReferenceAndOracle) {
  const auto p = randomPoints(3000, 1);
  for (const auto order : {v1::QUAT_ORDER_WXYZ, v1::QUAT_ORDER_XYZW}) {
    v1::RotateRequest req;
    *req.mutable_points() = pointsF32(p);
    setQuat(req.mutable_quaternion(), kQ, order);
    v1::PointsResponse resp;
    ASSERT_TRUE(rotate(req, &resp).ok());
    ASSERT_EQ(resp.count(), p.size());
    ASSERT_EQ(resp.points().layout(), v1::POINT_LAYOUT_XYZ_F32);
    const auto out = arrayOf<glm::vec3>(resp.points().data());
    ASSERT_EQ(out.size(), p.size());
    const glm::quat qf(kQ);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double norm = len(glm::dvec3(p[i]));
      // The float reference evaluates the kernel's formula: within a few eps of it.
      EXPECT_LE(len(glm::dvec3(out[i]) - glm::dvec3(ref::rotate(qf, p[i]))), 4 * kEps * norm + 1e-30) << i;
      EXPECT_LE(len(glm::dvec3(out[i]) - rotateExact(qf, p[i])), bounds::kRotateEps * kEps * norm) << i;
    }
  }
}

TEST_F(ServiceTest, RotateEveryRotationKindXyzw) {
  // xyzw points (w copied through) under each kind of rotation, against the oracle.
  std::vector<glm::vec4> p;
  for (const auto& v : randomPoints(500, 2)) p.emplace_back(v, 7.5f);
  const glm::dvec3 axis = glm::normalize(glm::dvec3(1, 2, -0.5));
  const double angle = 1.1;
  const glm::dquat qa = axisAngleExact(axis, angle);
  const Pose euler = Pose::fromEuler(ref::EulerSequence{{2, 1, 0}, true}, glm::dvec3(0.3, -0.2, 1.4));
  const auto matrix = Pose::fromRotation(qa).toMatrix();

  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<glm::quat> perQ(p.size());
  std::vector<glm::vec4> perA(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    perQ[i] = ref::quatFromXyzw(u(rng), u(rng), u(rng), u(rng) + 2.0f);
    perA[i] = glm::vec4(u(rng), u(rng), u(rng) + 1.5f, 3 * u(rng));
  }
  for (int kind = 0; kind < 6; ++kind) {
    SCOPED_TRACE(kind);
    v1::RotateRequest req;
    req.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZW_F32);
    req.mutable_points()->set_data(bytesOf(p));
    switch (kind) {
      case 0:
        req.mutable_axis_angle()->add_axis(axis.x), req.mutable_axis_angle()->add_axis(axis.y);
        req.mutable_axis_angle()->add_axis(axis.z), req.mutable_axis_angle()->set_angle(angle);
        break;
      case 1:
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) req.mutable_matrix()->add_row_major(matrix[4 * r + c]);
        break;
      case 2:
        for (double m : matrix) req.mutable_matrix()->add_row_major(m);
        break;
      case 3:
        req.mutable_euler()->set_sequence("zyx");
        req.mutable_euler()->set_intrinsic(true);
        for (double a : {0.3, -0.2, 1.4}) req.mutable_euler()->add_angles(a);
        break;
      case 4: {
        std::vector<float> wxyz;
        for (const auto& q : perQ) wxyz.insert(wxyz.end(), {q.w, q.x, q.y, q.z});
        req.mutable_per_point_quaternions()->set_order(v1::QUAT_ORDER_WXYZ);
        req.mutable_per_point_quaternions()->set_data(bytesOf(wxyz));
        break;
      }
      case 5: req.mutable_per_point_axis_angles()->set_data(bytesOf(perA)); break;
    }
    v1::PointsResponse resp;
    const grpc::Status s = rotate(req, &resp);
    ASSERT_TRUE(s.ok()) << s.error_message();
    const auto out = arrayOf<glm::vec4>(resp.points().data());
    ASSERT_EQ(out.size(), p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const glm::dvec3 pi(p[i]);
      glm::dvec3 expect;
      switch (kind) {
        case 0: case 1: case 2: expect = rigidExact(qa, glm::dvec3(0.0), pi); break;
        case 3: expect = rigidExact(euler.rotation, glm::dvec3(0.0), pi); break;
        case 4: expect = rotateExact(perQ[i], glm::vec3(p[i])); break;
        case 5: expect = rodriguesExact(glm::dvec3(perA[i]), perA[i].w, pi); break;
      }
      // Matrices and Euler angles pass through a double quaternion rounded to float: the
      // rounding (eps/2 per component) adds about 2 eps |p|.
      EXPECT_LE(len(glm::dvec3(glm::vec3(out[i])) - expect), (bounds::kRotateEps + 2) * kEps * len(pi)) << i;
      EXPECT_EQ(out[i].w, 7.5f);
    }
  }
}

TEST_F(ServiceTest, Float64FarFromOriginKeepsItsPrecision) {
  // Map coordinates near 4e6 m: float32 steps are 0.25 m there; the offset runs keep the error
  // at the float error of the local coordinates, (8 + 1/2) eps |p - o| (|p - o| <= 87 m here),
  // plus double rounding.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-50, 50);
  std::vector<double> p;
  for (int i = 0; i < 2000; ++i) p.insert(p.end(), {4.0e6 + u(rng), -3.2e6 + u(rng), 120 + u(rng)});
  const double localBound = 8.5 * kEps * 87 + 1e-8;
  const glm::dvec3 t(10.5, -3.25, 0.125), c(4.0e6, -3.2e6, 0.0);
  for (int op = 0; op < 2; ++op) {
    grpc::ClientContext ctx;
    ctx.set_deadline(in(10s));
    v1::PointsResponse resp;
    grpc::Status s;
    if (op == 0) {
      v1::RotateRequest req;
      req.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F64);
      req.mutable_points()->set_data(bytesOf(p));
      setQuat(req.mutable_quaternion(), kQ, v1::QUAT_ORDER_XYZW);
      s = stub_->Rotate(&ctx, req, &resp);
    } else {
      v1::TransformRequest req;
      req.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F64);
      req.mutable_points()->set_data(bytesOf(p));
      setQuat(req.mutable_pose()->mutable_quaternion(), kQ, v1::QUAT_ORDER_WXYZ);
      for (int k = 0; k < 3; ++k) req.mutable_pose()->add_translation(t[k]), req.add_center(c[k]);
      s = stub_->Transform(&ctx, req, &resp);
    }
    ASSERT_TRUE(s.ok()) << s.error_message();
    ASSERT_EQ(resp.points().layout(), v1::POINT_LAYOUT_XYZ_F64);
    const auto out = arrayOf<double>(resp.points().data());
    ASSERT_EQ(out.size(), p.size());
    double worst = 0;
    for (std::size_t i = 0; i < p.size() / 3; ++i) {
      const glm::dvec3 pi(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
      const glm::dvec3 expect = op == 0 ? rigidExact(kQ, glm::dvec3(0.0), pi)
                                        : rigidExact(kQ, glm::dvec3(0.0), pi - c) + c + t;
      worst = std::max(worst, len(glm::dvec3(out[3 * i], out[3 * i + 1], out[3 * i + 2]) - expect));
    }
    EXPECT_LE(worst, localBound + 1e-15 * 5e6) << "op " << op;
  }
}

TEST_F(ServiceTest, TransformWithCentreMatchesOracle) {
  const auto p = randomPoints(1500, 5);
  const glm::dvec3 t(1.5, -2.0, 0.75), c(3.0, 1.0, -2.0);
  v1::TransformRequest req;
  *req.mutable_points() = pointsF32(p);
  auto* aa = req.mutable_pose()->mutable_axis_angle();
  for (double a : {0.0, 1.0, 1.0}) aa->add_axis(a);
  aa->set_angle(-0.7);
  for (int k = 0; k < 3; ++k) req.mutable_pose()->add_translation(t[k]), req.add_center(c[k]);
  grpc::ClientContext ctx;
  v1::PointsResponse resp;
  ASSERT_TRUE(stub_->Transform(&ctx, req, &resp).ok());
  const auto out = arrayOf<glm::vec3>(resp.points().data());
  ASSERT_EQ(out.size(), p.size());
  const glm::dquat q = axisAngleExact(glm::dvec3(0, 1, 1), -0.7);
  // The pose the engine gets: R, t' = t + c - R c; bound 8 eps |p| + eps |t'| (+ the rounding
  // of the double quaternion, 2 eps |p|).
  const glm::dvec3 tp = t + c - rigidExact(q, glm::dvec3(0.0), c);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const glm::dvec3 pi(p[i]);
    const glm::dvec3 expect = rigidExact(q, glm::dvec3(0.0), pi - c) + c + t;
    EXPECT_LE(len(glm::dvec3(out[i]) - expect), (bounds::kRotateEps + 2) * kEps * len(pi) + 2 * kEps * len(tp)) << i;
  }
}

TEST_F(ServiceTest, SlerpElementWiseAndArc) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> u(-1, 1);
  const std::size_t n = 800;
  std::vector<glm::quat> q0(n), q1(n);
  std::vector<float> t(n);
  for (std::size_t i = 0; i < n; ++i) {
    q0[i] = glm::normalize(ref::quatFromXyzw(u(rng), u(rng), u(rng), u(rng)));
    q1[i] = glm::normalize(ref::quatFromXyzw(u(rng), u(rng), u(rng), u(rng)));
    t[i] = 0.5f + 0.75f * u(rng);
  }
  for (const bool direct : {false, true}) {
    v1::SlerpRequest req;
    req.set_order(v1::QUAT_ORDER_XYZW);
    req.set_path(direct ? v1::SLERP_PATH_DIRECT : v1::SLERP_PATH_SHORTEST);
    req.mutable_element_wise()->set_q0(bytesOf(q0));
    req.mutable_element_wise()->set_q1(bytesOf(q1));
    req.mutable_element_wise()->set_t(bytesOf(t));
    grpc::ClientContext ctx;
    v1::QuaternionsResponse resp;
    ASSERT_TRUE(stub_->Slerp(&ctx, req, &resp).ok());
    const auto out = arrayOf<glm::quat>(resp.data());
    ASSERT_EQ(out.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
      const glm::quat r = ref::slerp(q0[i], q1[i], t[i], direct ? ref::SlerpPath::Direct : ref::SlerpPath::Shortest);
      EXPECT_LE(rotationAngleBetween(glm::dquat(out[i]), glm::dquat(r)), 4 * kEps) << i;
      // Direct with nearly antipodal ends is ill-conditioned; the oracle is checked on the
      // shortest path and on direct arcs shorter than a right angle.
      if (!direct || glm::dot(q0[i], q1[i]) > 0) {
        EXPECT_LE(rotationAngleBetween(glm::dquat(out[i]), slerpExact(q0[i], q1[i], t[i], !direct)),
                  bounds::kSlerpAngle) << i;
      }
    }
  }
  // One pair at many t, the quaternions given scalar first, the arrays returned w x y z.
  v1::SlerpRequest req;
  req.set_order(v1::QUAT_ORDER_WXYZ);
  const glm::dquat a = glm::normalize(ref::quatFromWxyz(0.9, 0.1, 0.2, 0.3));
  const glm::dquat b = glm::normalize(ref::quatFromWxyz(0.2, -0.5, 0.6, 0.1));
  setQuat(req.mutable_arc()->mutable_q0(), a, v1::QUAT_ORDER_WXYZ);
  setQuat(req.mutable_arc()->mutable_q1(), b, v1::QUAT_ORDER_XYZW);
  req.mutable_arc()->set_t(bytesOf(t));
  grpc::ClientContext ctx;
  v1::QuaternionsResponse resp;
  ASSERT_TRUE(stub_->Slerp(&ctx, req, &resp).ok());
  EXPECT_EQ(resp.order(), v1::QUAT_ORDER_WXYZ);
  const auto raw = arrayOf<float>(resp.data());
  ASSERT_EQ(raw.size(), 4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dquat got = ref::quatFromWxyz<double>(raw[4 * i], raw[4 * i + 1], raw[4 * i + 2], raw[4 * i + 3]);
    EXPECT_LE(rotationAngleBetween(got, slerpExact(a, b, t[i], true)), bounds::kSlerpAngle + 2 * kEps) << i;
  }
}

TEST_F(ServiceTest, ComposeBothForms) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  const std::size_t n = 600;
  std::vector<glm::quat> a(n), b(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = ref::quatFromXyzw(u(rng), u(rng), u(rng), u(rng));
    b[i] = ref::quatFromXyzw(u(rng), u(rng), u(rng), u(rng));
  }
  for (const bool one : {false, true}) {
    v1::ComposeRequest req;
    req.set_order(v1::QUAT_ORDER_XYZW);
    req.set_a(bytesOf(a));
    const glm::dquat bOne = glm::normalize(ref::quatFromWxyz(0.5, 0.5, -0.5, 0.5));
    if (one) setQuat(req.mutable_b_one(), bOne, v1::QUAT_ORDER_WXYZ);
    else req.set_b(bytesOf(b));
    grpc::ClientContext ctx;
    v1::QuaternionsResponse resp;
    ASSERT_TRUE(stub_->Compose(&ctx, req, &resp).ok());
    const auto out = arrayOf<glm::quat>(resp.data());
    ASSERT_EQ(out.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
      const glm::quat bi = one ? glm::quat(bOne) : b[i];
      const glm::dquat e = composeExact(a[i], bi);
      const glm::quat r = ref::multiply(a[i], bi);
      // The float formula (the device may fuse multiply-adds: a few eps of difference).
      EXPECT_LE(lengthExact(glm::dquat(out[i]) - glm::dquat(r)), 2 * kEps * lengthExact(e)) << i;
      EXPECT_LE(lengthExact(glm::dquat(out[i]) - e), 4 * kEps * lengthExact(e)) << i;
    }
  }
}

TEST_F(ServiceTest, DeskewEveryTimeEncoding) {
  const std::size_t n = 1200;
  const auto p = randomPoints(n, 8, 20.0f);
  const Pose start = Pose::fromRotation(ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0), glm::dvec3(0.1, 0.2, 0.3));
  const Pose end = Pose::fromRotation(axisAngleExact(glm::dvec3(0, 0, 1), 0.3), glm::dvec3(2.1, -0.2, 0.3));
  const double t0 = 100.0, t1 = 100.1;
  std::vector<float> f32(n);
  std::vector<double> f64(n);
  std::vector<std::uint32_t> ns(n);
  for (std::size_t i = 0; i < n; ++i) {
    ns[i] = static_cast<std::uint32_t>(i * 100000000ull / n);  // 0 .. 0.1 s after the base
    f64[i] = t0 + ns[i] * 1e-9;
    f32[i] = static_cast<float>(ns[i] * 1e-9);  // seconds since a start_time of 0
  }
  for (int enc = 0; enc < 3; ++enc) {
    SCOPED_TRACE(enc);
    v1::DeskewRequest req;
    *req.mutable_points() = pointsF32(p);
    setQuat(req.mutable_start()->mutable_quaternion(), start.rotation, v1::QUAT_ORDER_XYZW);
    setQuat(req.mutable_end()->mutable_quaternion(), end.rotation, v1::QUAT_ORDER_XYZW);
    for (int k = 0; k < 3; ++k) {
      req.mutable_start()->add_translation(start.translation[k]);
      req.mutable_end()->add_translation(end.translation[k]);
    }
    double s0 = t0, s1 = t1;
    if (enc == 0) s0 = 0, s1 = 0.1, req.set_times_f32(bytesOf(f32));
    if (enc == 1) req.set_times_f64(bytesOf(f64));
    if (enc == 2) req.set_times_u32_ns(bytesOf(ns)), req.set_base_time(t0);
    req.set_start_time(s0);
    req.set_end_time(s1);
    grpc::ClientContext ctx;
    v1::PointsResponse resp;
    const grpc::Status s = stub_->Deskew(&ctx, req, &resp);
    ASSERT_TRUE(s.ok()) << s.error_message();
    const auto out = arrayOf<glm::vec3>(resp.points().data());
    ASSERT_EQ(out.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
      const double tau = double(static_cast<float>(ns[i] * 1e-9 / 0.1));
      const glm::dvec3 expect = interpolatedExact(start.rotation, start.translation, end.rotation,
                                                  end.translation, tau, glm::dvec3(p[i]));
      const double bound = (bounds::kDeskewRotation + 8.5 * kEps) * len(glm::dvec3(p[i])) +
                           1.5 * kEps * len(start.translation) +
                           2 * kEps * std::abs(tau) * len(end.translation - start.translation) +
                           // tau itself is rounded to float from the double time: eps/2 |tau| of the motion
                           kEps * std::abs(tau) * (0.3 * len(glm::dvec3(p[i])) + 2.1);
      EXPECT_LE(len(glm::dvec3(out[i]) - expect), bound) << i;
    }
  }
}

TEST_F(ServiceTest, InfoAndEmpty) {
  grpc::ClientContext ctx;
  v1::InfoResponse info;
  ASSERT_TRUE(stub_->Info(&ctx, v1::InfoRequest(), &info).ok());
  EXPECT_EQ(info.backend(), "vulkan");
  EXPECT_NE(info.description().find("Vulkan"), std::string::npos);
  EXPECT_EQ(info.limits().max_message_bytes(), 16u << 20);
  EXPECT_EQ(info.limits().max_queue_bytes(), 256u << 20);
  bool chosen = false;
  for (const auto& d : info.devices()) chosen = chosen || d.chosen();
  EXPECT_TRUE(chosen);
  grpc::ClientContext ctx2;
  v1::EmptyResponse empty;
  EXPECT_TRUE(stub_->Empty(&ctx2, v1::EmptyRequest(), &empty).ok());
}

TEST_F(ServiceTest, TcpLoopbackAnswersToo) {
  auto stub = v1::RotationService::NewStub(channelTo(server_->tcpAddress()));
  v1::RotateRequest req;
  *req.mutable_points() = pointsF32({glm::vec3(1, 0, 0)});
  setQuat(req.mutable_quaternion(), ref::quatFromWxyz(std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)), v1::QUAT_ORDER_WXYZ);
  grpc::ClientContext ctx;
  ctx.set_deadline(in(10s));
  v1::PointsResponse resp;
  ASSERT_TRUE(stub->Rotate(&ctx, req, &resp).ok());
  const auto out = arrayOf<glm::vec3>(resp.points().data());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].x, 0.0f, 4 * kEps);
  EXPECT_NEAR(out[0].y, 1.0f, 4 * kEps);
}

TEST_F(ServiceTest, HealthAndReflection) {
  EXPECT_EQ(healthStatus(*channel_), 1);  // SERVING
  const std::string services = reflectionListServices(*channel_);
  EXPECT_NE(services.find("vkrot.v1.RotationService"), std::string::npos);
  EXPECT_NE(services.find("grpc.health.v1.Health"), std::string::npos);
}

// Each malformed request: INVALID_ARGUMENT whose message names the field.
TEST_F(ServiceTest, MalformedRequestsNameTheField) {
  const auto p = bytesOf(randomPoints(4, 9));
  auto base = [&] {
    v1::RotateRequest r;
    r.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
    r.mutable_points()->set_data(p);
    setQuat(r.mutable_quaternion(), kQ, v1::QUAT_ORDER_XYZW);
    return r;
  };
  struct Case {
    const char* what;
    std::function<void(v1::RotateRequest&)> edit;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"length", [&](auto& r) { r.mutable_points()->set_data(p.substr(0, 13)); }, "points.data: byte length 13 is not a multiple of 12"},
      {"layout", [](auto& r) { r.mutable_points()->set_layout(v1::POINT_LAYOUT_UNSPECIFIED); }, "points.layout: unset"},
      {"enum", [](auto& r) { r.mutable_points()->set_layout(static_cast<v1::PointLayout>(9)); }, "points.layout: unknown value 9"},
      {"order", [](auto& r) { r.mutable_quaternion()->set_order(v1::QUAT_ORDER_UNSPECIFIED); }, "quaternion.order: unset"},
      {"zero", [](auto& r) { for (int i = 0; i < 4; ++i) r.mutable_quaternion()->set_components(i, 0); }, "quaternion.components: zero quaternion"},
      {"nan", [](auto& r) { r.mutable_quaternion()->set_components(1, NAN); }, "quaternion.components: not finite"},
      {"count", [](auto& r) { r.mutable_quaternion()->add_components(1); }, "quaternion.components: needs 4 values, got 5"},
      {"matrix", [](auto& r) { for (double m : {2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}) r.mutable_matrix()->add_row_major(m); }, "matrix.row_major:"},
      {"euler", [](auto& r) { r.mutable_euler()->set_sequence("xxy"); for (int i = 0; i < 3; ++i) r.mutable_euler()->add_angles(0.1); }, "euler.sequence: unknown Euler sequence \"xxy\""},
      {"perpoint", [](auto& r) { r.mutable_per_point_quaternions()->set_order(v1::QUAT_ORDER_XYZW); r.mutable_per_point_quaternions()->set_data(std::string(48, '\0')); }, "per_point_quaternions.data: 3 quaternions for 4 points"},
      {"none", [](auto& r) { r.clear_quaternion(); }, "rotation: none set"},
      {"input", [](auto& r) { r.clear_points(); }, "input: none set"},
  };
  for (const Case& c : cases) {
    v1::RotateRequest r = base();
    c.edit(r);
    v1::PointsResponse resp;
    const grpc::Status s = rotate(r, &resp);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.what;
    EXPECT_NE(s.error_message().find(c.message), std::string::npos) << c.what << ": " << s.error_message();
  }
  // The other RPCs' own fields.
  v1::SlerpRequest slerp;
  slerp.set_order(v1::QUAT_ORDER_XYZW);
  slerp.mutable_element_wise()->set_q0(std::string(32, '\0'));
  slerp.mutable_element_wise()->set_q1(std::string(32, '\0'));
  slerp.mutable_element_wise()->set_t(std::string(4, '\0'));
  grpc::ClientContext c1;
  v1::QuaternionsResponse qr;
  grpc::Status s = stub_->Slerp(&c1, slerp, &qr);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("element_wise.t: 1 values for 2 quaternions"), std::string::npos) << s.error_message();
  v1::DeskewRequest deskew;
  *deskew.mutable_points() = pointsF32({glm::vec3(1, 2, 3)});
  setQuat(deskew.mutable_start()->mutable_quaternion(), kQ, v1::QUAT_ORDER_XYZW);
  setQuat(deskew.mutable_end()->mutable_quaternion(), kQ, v1::QUAT_ORDER_XYZW);
  deskew.set_start_time(1);
  deskew.set_end_time(1);
  deskew.set_times_f32(std::string(4, '\0'));
  grpc::ClientContext c2;
  v1::PointsResponse pr;
  s = stub_->Deskew(&c2, deskew, &pr);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("end_time: must differ from start_time"), std::string::npos) << s.error_message();
  expectServingWithinBound(*server_, server_->unixAddress(), MemoryBound::forFlags({"--backend", "vulkan"}));
}

// The CPU fast path serves the same results.
TEST(ServiceCpuFast, RotateMatchesReference) {
  ServerProcess server(serverWith({"--backend", "cpu-fast"}, false));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  EXPECT_NE(server.startLine().find("\"backend\":\"cpu-fast\""), std::string::npos);
  auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
  const auto p = randomPoints(100000, 10);
  v1::RotateRequest req;
  *req.mutable_points() = pointsF32(p);
  setQuat(req.mutable_quaternion(), kQ, v1::QUAT_ORDER_WXYZ);
  grpc::ClientContext ctx;
  ctx.set_deadline(in(20s));
  v1::PointsResponse resp;
  ASSERT_TRUE(stub->Rotate(&ctx, req, &resp).ok());
  const auto out = arrayOf<glm::vec3>(resp.points().data());
  ASSERT_EQ(out.size(), p.size());
  const glm::quat qf(kQ);
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_LE(len(glm::dvec3(out[i]) - rotateExact(qf, p[i])), bounds::kRotateEps * kEps * len(glm::dvec3(p[i]))) << i;
  }
  const Outcome& o = server.stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << o.err;
  EXPECT_NE(o.err.find("{\"event\":\"stop\""), std::string::npos) << o.err;
}

TEST(ServiceLimits, OversizedUnaryNamesTheFlag) {
  ServerProcess server(serverWith({"--backend", "cpu", "--max-message-bytes", "4096"}, false));
  ASSERT_TRUE(server.started()) << server.outcome().err;
  auto stub = v1::RotationService::NewStub(channelTo(server.unixAddress()));
  v1::RotateRequest req;
  *req.mutable_points() = pointsF32(randomPoints(1000, 11));  // 12,000 B
  setQuat(req.mutable_quaternion(), kQ, v1::QUAT_ORDER_WXYZ);
  grpc::ClientContext ctx;
  ctx.set_deadline(in(10s));
  v1::PointsResponse resp;
  const grpc::Status s = stub->Rotate(&ctx, req, &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(s.error_message().find("--max-message-bytes"), std::string::npos) << s.error_message();
  // A small one still passes.
  *req.mutable_points() = pointsF32(randomPoints(100, 12));
  grpc::ClientContext ctx2;
  EXPECT_TRUE(stub->Rotate(&ctx2, req, &resp).ok());
  expectServingWithinBound(server, server.unixAddress(),
                           MemoryBound::forFlags({"--backend", "cpu", "--max-message-bytes", "4096"}));
}

TEST(ServiceLimits, NonLoopbackNeedsTlsOrInsecure) {
  ServerProcess refused(serverWith({"--backend", "cpu", "--listen", "0.0.0.0:0"}, false));
  EXPECT_FALSE(refused.started());
  EXPECT_TRUE(refused.outcome().exited && refused.outcome().code == 2) << refused.outcome().describe();
  EXPECT_NE(refused.outcome().err.find("--tls-cert"), std::string::npos) << refused.outcome().err;
  ServerProcess insecure(serverWith({"--backend", "cpu", "--listen", "0.0.0.0:0", "--insecure"}, false));
  ASSERT_TRUE(insecure.started()) << insecure.outcome().err;
  EXPECT_NE(insecure.stderrText().find("\"event\":\"warning\""), std::string::npos);
  EXPECT_NE(insecure.stderrText().find("--insecure"), std::string::npos);
}

}  // namespace
}  // namespace vkrot::test
