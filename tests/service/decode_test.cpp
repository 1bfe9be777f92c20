// src/service's pure parts without a server: request decoding (decode.hpp: the field named in
// every message, float64 offsets) and the admission budget (admission.hpp).
#include <cmath>
#include <cstring>
#include <thread>

#include <random>

#include <gtest/gtest.h>

#include "admission.hpp"
#include "decode.hpp"
#include "vkrot/error.hpp"

namespace vkrot::service {
namespace {

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
    return e.what();
  }
  return "(no error)";
}

TEST(Decode, Float64PointsGetAnOffsetPerRunFarFromTheOrigin) {
  std::vector<double> p;
  for (std::size_t i = 0; i < 600; ++i) p.insert(p.end(), {4e6 + double(i % 10), -2e6, 5.0});
  v1::Points points;
  points.set_layout(v1::POINT_LAYOUT_XYZ_F64);
  points.set_data(std::string(reinterpret_cast<const char*>(p.data()), p.size() * 8));
  const PointBuffer b = decodePoints(points, "points");
  EXPECT_EQ(b.count, 600u);
  ASSERT_EQ(b.offsets.size(), 3u);  // runs of 256
  for (std::size_t i = 0; i < b.count; ++i) {
    const glm::dvec3& o = b.offsetOf(i);
    EXPECT_NEAR(o.x, 4e6 + 4.5, 1e-9);
    // r = p - o, exactly representable here.
    EXPECT_EQ(double(b.input[3 * i]) + o.x, p[3 * i]);
  }
  // Near the origin: no offset.
  std::vector<double> q = {1.0, 2.0, 3.0, -1.0, -2.0, -3.0};
  points.set_data(std::string(reinterpret_cast<const char*>(q.data()), q.size() * 8));
  EXPECT_EQ(decodePoints(points, "points").offsets.at(0), glm::dvec3(0.0));
}

TEST(Decode, MessagesNameTheField) {
  v1::Points points;
  points.set_layout(v1::POINT_LAYOUT_XYZW_F32);
  points.set_data(std::string(20, '\0'));
  EXPECT_EQ(messageOf([&] { decodePoints(points, "points"); }),
            "points.data: byte length 20 is not a multiple of 16 (POINT_LAYOUT_XYZW_F32)");
  v1::Matrix m;
  for (double v : {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0}) m.add_row_major(v);
  EXPECT_NE(messageOf([&] { decodeMatrix(m, "pose.matrix", true); }).find("pose.matrix.row_major: "), std::string::npos);
  v1::Euler e;
  e.set_sequence("abc");
  EXPECT_NE(messageOf([&] { decodeEuler(e, "euler"); }).find("euler.sequence: unknown Euler sequence"), std::string::npos);
  v1::AxisAngle a;
  for (double v : {0.0, 0.0, 0.0}) a.add_axis(v);
  a.set_angle(1);
  EXPECT_EQ(messageOf([&] { decodeAxisAngle(a, "axis_angle"); }), "axis_angle.axis: zero axis with a non-zero angle");
  v1::Pose pose;
  pose.add_translation(1);
  EXPECT_EQ(messageOf([&] { decodePose(pose, "start"); }), "start.translation: needs 0 or 3 values, got 1");
  EXPECT_EQ(messageOf([&] { checkOrder(static_cast<v1::QuatOrder>(7), "order"); }), "order: unknown value 7");
}

TEST(Decode, DeskewTimesAllEncodingsGiveTheSameTau) {
  v1::DeskewRequest r;
  r.set_start_time(10.0);
  r.set_end_time(10.1);
  const std::vector<double> f64 = {10.0, 10.05, 10.1, 10.2};
  r.set_times_f64(std::string(reinterpret_cast<const char*>(f64.data()), 32));
  const std::vector<float> a = decodeDeskewTimes(r, 4);
  const std::vector<std::uint32_t> ns = {0, 50000000, 100000000, 200000000};
  r.set_times_u32_ns(std::string(reinterpret_cast<const char*>(ns.data()), 16));
  r.set_base_time(10.0);
  const std::vector<float> b = decodeDeskewTimes(r, 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(a[i], 0.5f * i + (i == 3 ? 0.5f : 0.0f), 1e-5f);
    EXPECT_NEAR(a[i], b[i], 1e-6f);
  }
  EXPECT_EQ(messageOf([&] { decodeDeskewTimes(r, 5); }), "times_u32_ns: 4 times for 5 points");
}

// tau is computed with the reciprocal of the span (decode_times.cpp): each float tau must be the
// exact quotient of the stored time (long double) rounded to float, or its neighbour (float32
// times / 0.1 often sit on a float tie, which rounding through double can break either way).
// Printed: how many are the neighbour, and how many differ from the division in double.
TEST(Decode, DeskewTauIsTheQuotientWithinOneFloatUlp) {
  std::mt19937_64 rng(31);
  const std::size_t n = 1 << 20;
  std::uniform_real_distribution<double> u(-0.05, 0.15);
  std::vector<float> f32(n);
  std::vector<double> f64(n);
  std::vector<std::uint32_t> ns(n);
  for (std::size_t i = 0; i < n; ++i) {
    f32[i] = static_cast<float>(u(rng));
    f64[i] = 1700000000.0 + u(rng);
    ns[i] = static_cast<std::uint32_t>(rng() % 150000000u);
  }
  for (int e = 0; e < 3; ++e) {
    SCOPED_TRACE(e);
    v1::DeskewRequest r;
    r.set_start_time(e == 0 ? 0.0 : 1700000000.0);
    r.set_end_time(e == 0 ? 0.1 : 1700000000.1);
    r.set_base_time(1700000000.0 - 0.01);
    if (e == 0) r.set_times_f32(std::string(reinterpret_cast<const char*>(f32.data()), n * 4));
    if (e == 1) r.set_times_f64(std::string(reinterpret_cast<const char*>(f64.data()), n * 8));
    if (e == 2) r.set_times_u32_ns(std::string(reinterpret_cast<const char*>(ns.data()), n * 4));
    const std::vector<float> tau = decodeDeskewTimes(r, n);
    const long double span = (long double)r.end_time() - (long double)r.start_time();
    std::size_t neighbours = 0, notQuotient = 0;
    for (std::size_t i = 0; i < n; ++i) {
      // The division in double (what tau was before the reciprocal), for the count printed.
      const double sd = e == 0 ? double(f32[i]) - r.start_time()
                        : e == 1 ? f64[i] - r.start_time()
                                 : (r.base_time() - r.start_time()) + double(ns[i]) * 1e-9;
      notQuotient += tau[i] != static_cast<float>(sd / (r.end_time() - r.start_time()));
      const long double s = e == 0   ? (long double)f32[i] - (long double)r.start_time()
                            : e == 1 ? (long double)f64[i] - (long double)r.start_time()
                                     : ((long double)r.base_time() - (long double)r.start_time()) +
                                           (long double)ns[i] * 1e-9L;
      const float exact = static_cast<float>(s / span);
      if (tau[i] == exact) continue;
      ++neighbours;
      ASSERT_TRUE(tau[i] == std::nextafter(exact, 1e30f) || tau[i] == std::nextafter(exact, -1e30f))
          << i << ": tau " << tau[i] << ", quotient " << exact;
    }
    std::printf("[ tau      ] encoding %d: %zu of %zu a float ulp from the rounded quotient, %zu "
                "from the division in double\n", e, neighbours, n, notQuotient);
  }
}

TEST(Admission, BudgetRefusesWhatDoesNotFitAndTicketsGiveBack) {
  Admission a(100);
  auto t1 = a.tryAdmit(60);
  ASSERT_TRUE(t1);
  EXPECT_FALSE(a.tryAdmit(50));
  EXPECT_FALSE(a.tryAdmit(101));
  auto t2 = a.tryAdmit(40);
  ASSERT_TRUE(t2);
  EXPECT_EQ(a.bytesInUse(), 100u);
  t1->release();
  EXPECT_EQ(a.bytesInUse(), 40u);
  { auto t3 = a.tryAdmit(60); EXPECT_TRUE(t3); }
  EXPECT_EQ(a.bytesInUse(), 40u);
  EXPECT_EQ(a.requests(), 1);
}

TEST(Admission, PoolRunsInOrderAndRefusesQueuedTasks) {
  WorkPool pool(1);
  std::atomic<bool> release{false};
  std::vector<int> order;
  std::mutex m;
  pool.submit(Task{[&] { while (!release) std::this_thread::yield(); }, {}});
  int refused = 0;
  for (int i = 0; i < 3; ++i) {
    pool.submit(Task{[&, i] { std::lock_guard l(m); order.push_back(i); }, [&] { ++refused; }});
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(pool.refuseQueued(), 3u);
  EXPECT_EQ(refused, 3);
  for (int i = 0; i < 3; ++i) pool.submit(Task{[&, i] { std::lock_guard l(m); order.push_back(i); }, {}});
  release = true;
  pool.stop();
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2}));
}

}  // namespace
}  // namespace vkrot::service
