// Deskew with its per-point times in a shared-memory region (DeskewRequest.shared_times,
// vkrot::RegionTimes), against a real `vkrot serve` child (the CPU fast path) on its Unix
// socket: the times travel by reference, and every encoding gives the bits of the same times
// sent inline (the server computes tau the same way from either), with the points inline or in
// a region, unary or streamed in chunks. The results are within the documented deskew bound of
// the long-double oracle. Refused: a range past the region's end, an unknown region, an unset
// encoding, TCP, and a time count that differs from the point count.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <random>

#include "service/client_suite.hpp"
#include "service/service_client.hpp"
#include "support/double_reference.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/client.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
constexpr double kEps = FLT_EPSILON;
constexpr std::size_t kN = 5000;

double len(const glm::dvec3& v) { return std::sqrt(glm::dot(v, v)); }

class SharedTimes : public ClientServerSuite<SharedTimes> {
 public:
  static constexpr const char* kBackend = "cpu-fast";

 protected:
  void SetUp() override {
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> u(-30.0f, 30.0f);
    points_.resize(kN);
    for (auto& p : points_) p = glm::vec3(u(rng), u(rng), u(rng));
    ns_.resize(kN);
    f32_.resize(kN);
    f64_.resize(kN);
    // Unsorted times across the sweep, as a spinning sensor's columns interleave.
    std::uniform_int_distribution<std::uint32_t> t(0, 100000000);
    for (std::size_t i = 0; i < kN; ++i) {
      ns_[i] = t(rng);
      f64_[i] = kT0 + ns_[i] * 1e-9;
      f32_[i] = static_cast<float>(ns_[i] * 1e-9);
    }
    spec_.start = Pose::fromRotation(ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0), glm::dvec3(0.1, 0.2, 0.3));
    spec_.end = Pose::fromRotation(axisAngleExact(glm::dvec3(0.2, 0.1, 1.0), 0.3), glm::dvec3(2.1, -0.2, 0.3));
  }

  // The spec for encoding `e` (0 f32 seconds from 0, 1 f64 absolute seconds, 2 u32 ns after
  // kT0) with inline times.
  DeskewSpec inlineSpec(int e) const {
    DeskewSpec s = spec_;
    s.startTime = e == 0 ? 0.0 : kT0;
    s.endTime = s.startTime + 0.1;
    if (e == 0) s.times.values = std::span<const float>(f32_);
    if (e == 1) s.times.values = std::span<const double>(f64_);
    if (e == 2) s.times.values = std::span<const std::uint32_t>(ns_), s.times.baseTime = kT0;
    return s;
  }
  // The same times copied into `region` at `offset`, and the spec naming them there.
  DeskewSpec regionSpec(int e, const Client::SharedRegion& region, std::uint64_t offset) const {
    DeskewSpec s = inlineSpec(e);
    const std::size_t bytes = e == 1 ? 8 : 4;
    const void* from = e == 0 ? static_cast<const void*>(f32_.data())
                              : e == 1 ? static_cast<const void*>(f64_.data()) : ns_.data();
    std::memcpy(region.data() + offset, from, kN * bytes);
    static constexpr TimeEncoding kEncoding[] = {TimeEncoding::F32Seconds, TimeEncoding::F64Seconds,
                                                 TimeEncoding::U32Nanoseconds};
    s.times.values = region.times(kEncoding[e], kN, offset);
    return s;
  }

  static constexpr double kT0 = 1700000000.25;  // a Unix time, as sensors stamp sweeps
  std::vector<glm::vec3> points_;
  std::vector<float> f32_;
  std::vector<double> f64_;
  std::vector<std::uint32_t> ns_;
  DeskewSpec spec_;
};

TEST_F(SharedTimes, EveryEncodingGivesTheInlineBitsWithinTheOracleBound) {
  Client c(options(server_->unixAddress()));
  // Times at an odd offset (no alignment is required), the points after them.
  const std::uint64_t timesAt = 3, pointsAt = 4096 + kN * 8;
  Client::SharedRegion region = c.createRegion(pointsAt + kN * sizeof(glm::vec3));
  auto inRegion = region.as<glm::vec3>(kN, pointsAt);
  for (int e = 0; e < 3; ++e) {
    SCOPED_TRACE("encoding " + std::to_string(e));
    std::vector<glm::vec3> expect(kN), got(kN);
    c.deskew(inlineSpec(e), points_, expect);
    const DeskewSpec shared = regionSpec(e, region, timesAt);
    // Inline points, times by reference.
    c.deskew(shared, points_, got);
    EXPECT_EQ(0, std::memcmp(expect.data(), got.data(), kN * sizeof(glm::vec3)));
    // Both by reference: no bytes on the socket; the points transformed in place.
    std::copy(points_.begin(), points_.end(), inRegion.begin());
    c.deskew(shared, region.points(PointLayout::XyzF32, kN, pointsAt));
    EXPECT_EQ(0, std::memcmp(expect.data(), inRegion.data(), kN * sizeof(glm::vec3)));
    // The documented bound against the oracle, with tau as the service defines it from the
    // stored values, in double (a float64 Unix time, and end_time - start_time near one, hold
    // about 2e-7 s only), rounded to float.
    const DeskewSpec given = inlineSpec(e);
    const double span = given.endTime - given.startTime;
    double worst = 0;
    for (std::size_t i = 0; i < kN; ++i) {
      const double s = e == 0 ? double(f32_[i]) : e == 1 ? f64_[i] - kT0 : ns_[i] * 1e-9;
      const double tau = double(static_cast<float>(s / span));
      const glm::dvec3 p(points_[i]);
      const glm::dvec3 exact = interpolatedExact(spec_.start.rotation, spec_.start.translation,
                                                 spec_.end.rotation, spec_.end.translation, tau, p);
      const double bound = (bounds::kDeskewRotation + 8.5 * kEps) * len(p) +
                           1.5 * kEps * len(spec_.start.translation) +
                           2 * kEps * std::abs(tau) * len(spec_.end.translation - spec_.start.translation) +
                           kEps * std::abs(tau) * (0.3 * len(p) + 2.1);
      const double err = len(glm::dvec3(inRegion[i]) - exact);
      worst = std::max(worst, err / bound);
      ASSERT_LE(err, bound) << "point " << i;
    }
    std::printf("[ shared   ] encoding %d: worst error %.3g of the bound\n", e, worst);
  }
}

TEST_F(SharedTimes, StreamedInChunksGivesTheUnaryBits) {
  Client unary(options(server_->unixAddress()));
  ClientOptions o = options(server_->unixAddress());
  o.maxUnaryBytes = 1;  // every call through DeskewStream, 4 KiB of points per chunk
  o.chunkBytes = 4096;
  Client chunked(o);
  Client::SharedRegion region = chunked.createRegion(16 + kN * 8);
  for (int e = 0; e < 3; ++e) {
    SCOPED_TRACE("encoding " + std::to_string(e));
    std::vector<glm::vec3> expect(kN), got(kN);
    unary.deskew(inlineSpec(e), points_, expect);
    chunked.deskew(regionSpec(e, region, 16), points_, got);
    EXPECT_EQ(0, std::memcmp(expect.data(), got.data(), kN * sizeof(glm::vec3)));
  }
}

TEST_F(SharedTimes, BadReferencesAreRefusedAndNothingIsWritten) {
  Client c(options(server_->unixAddress()));
  Client::SharedRegion region = c.createRegion(kN * 4);
  DeskewSpec spec = regionSpec(0, region, 0);
  std::vector<glm::vec3> out(kN, glm::vec3(7.0f));
  const auto codeOf = [&](Client& client, const DeskewSpec& s) {
    try {
      client.deskew(s, points_, out);
    } catch (const ServiceError& e) {
      EXPECT_NE(std::string(e.what()).find("shared_times"), std::string::npos) << e.what();
      return e.grpcCode();
    }
    return 0;
  };
  // One time past the region's end: OUT_OF_RANGE.
  spec.times.values = region.times(TimeEncoding::F32Seconds, kN, 4);
  EXPECT_EQ(codeOf(c, spec), 11);
  // float64 times need twice the bytes: OUT_OF_RANGE too.
  spec.times.values = region.times(TimeEncoding::F64Seconds, kN, 0);
  EXPECT_EQ(codeOf(c, spec), 11);
  // A region this server never registered: NOT_FOUND.
  RegionTimes unknown = region.times(TimeEncoding::F32Seconds, kN, 0);
  unknown.regionId += 1000;
  spec.times.values = unknown;
  EXPECT_EQ(codeOf(c, spec), 5);
  // Over TCP: PERMISSION_DENIED, whatever the region.
  Client tcp(options(server_->tcpAddress()));
  spec.times.values = region.times(TimeEncoding::F32Seconds, kN, 0);
  EXPECT_EQ(codeOf(tcp, spec), 7);
  for (const glm::vec3& p : out) ASSERT_EQ(p, glm::vec3(7.0f)) << "a refused call wrote its output";
  // A count that is not the point count: refused before anything is sent.
  spec.times.values = region.times(TimeEncoding::F32Seconds, kN - 1, 0);
  EXPECT_THROW(c.deskew(spec, points_, out), Error);

  // An unset encoding (only a raw request can send one): INVALID_ARGUMENT naming the field.
  auto stub = v1::RotationService::NewStub(channelTo(server_->unixAddress()));
  v1::DeskewRequest req;
  req.mutable_points()->set_layout(v1::POINT_LAYOUT_XYZ_F32);
  req.mutable_points()->set_data(points_.data(), 10 * sizeof(glm::vec3));
  req.mutable_start()->mutable_quaternion()->set_order(v1::QUAT_ORDER_XYZW);
  req.mutable_end()->mutable_quaternion()->set_order(v1::QUAT_ORDER_XYZW);
  for (double x : {0.0, 0.0, 0.0, 1.0}) {
    req.mutable_start()->mutable_quaternion()->add_components(x);
    req.mutable_end()->mutable_quaternion()->add_components(x);
  }
  req.set_end_time(1.0);
  req.mutable_shared_times()->set_region_id(region.id());
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 10s);
  v1::PointsResponse resp;
  const grpc::Status s = stub->Deskew(&ctx, req, &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  EXPECT_NE(s.error_message().find("shared_times.encoding"), std::string::npos) << s.error_message();
}

}  // namespace
}  // namespace vkrot::test
