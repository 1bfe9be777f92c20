// vkrot::Client and the CLI's --remote against a real `vkrot serve` child (lavapipe) on a temp
// Unix socket and 127.0.0.1:0. Results are compared with the CPU reference (vkrot::ref) and the
// long-double oracle (support/double_reference.hpp) at the engine's documented bounds
// (vkrot/bounds.hpp): rotate 8 eps |p|, slerp 4e-7 rad, compose 8 eps, transform
// 8 eps |p| + eps |t|, deskew (8e-7 + 8.5 eps) |p| + 1.5 eps |t0| + 2 eps |tau| |dt|. Streamed
// and split calls must give the same bits as one unary call; --remote the same bytes as a local
// run on the same backend.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "service/cli_child.hpp"
#include "service/client_suite.hpp"
#include "service/server_process.hpp"
#include "support/double_reference.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/client.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::test {
namespace {

using namespace std::chrono_literals;
constexpr double kEps = FLT_EPSILON;

double len(const glm::dvec3& v) { return std::sqrt(glm::dot(v, v)); }

std::vector<glm::vec3> randomPoints(std::size_t n, unsigned seed, float scale = 10.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-scale, scale);
  std::vector<glm::vec3> p(n);
  for (auto& v : p) v = glm::vec3(u(rng), u(rng), u(rng));
  return p;
}

std::vector<glm::quat> randomQuats(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<glm::quat> q(n);
  for (auto& v : q) v = glm::normalize(ref::quatFromWxyz(u(rng), u(rng), u(rng), u(rng) + 1.5f));
  return q;
}

glm::dquat wide(const glm::quat& q) { return glm::dquat(q); }  // glm's component-wise conversion

// One server for the suite: the Vulkan backend (lavapipe in CI).
class ClientTest : public ClientServerSuite<ClientTest> {
 public:
  static constexpr const char* kBackend = "vulkan";

 protected:
  static Client unixClient() { return Client(options(server_->unixAddress())); }
  static Client tcpClient() { return Client(options(server_->tcpAddress())); }
  // Every point call streamed (Rotate/Transform/Deskew) or split (Slerp/Compose) in 4 KiB.
  static Client chunkedClient() {
    ClientOptions o = options(server_->unixAddress());
    o.maxUnaryBytes = 1;
    o.chunkBytes = 4096;
    return Client(o);
  }
};

const glm::quat kQ = glm::normalize(ref::quatFromWxyz(0.8f, 0.3f, -0.4f, 0.33f));

void expectRotated(const glm::dquat& q, const std::vector<glm::vec3>& in,
                   const std::vector<glm::vec3>& out) {
  ASSERT_EQ(out.size(), in.size());
  const glm::dquat unit = ref::normalize(q);
  double worst = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const double bound = bounds::kRotateEps * kEps * len(glm::dvec3(in[i])) + 1e-30;
    const double err = len(glm::dvec3(out[i]) - ref::rotate(unit, glm::dvec3(in[i])));
    worst = std::max(worst, err / bound);
    ASSERT_LE(err, bound) << "point " << i;
  }
  EXPECT_LE(worst, 1.0);
}

TEST_F(ClientTest, InfoNamesTheServersBackendAndLimits) {
  Client c = unixClient();
  const ServiceInfo info = c.info();
  EXPECT_EQ(info.backend, "vulkan");
  EXPECT_FALSE(info.description.empty());
  EXPECT_EQ(info.maxMessageBytes, 16u << 20);  // the documented default
  EXPECT_GT(info.maxQueueBytes, 0u);
  c.ping();
}

TEST_F(ClientTest, RotateOverUnixAndTcpMatchesReferenceAndOracle) {
  const auto p = randomPoints(3000, 1);
  for (const std::string& address : {server_->unixAddress(), server_->tcpAddress()}) {
    SCOPED_TRACE(address);
    Client c(options(address));
    std::vector<glm::vec3> out(p.size());
    c.rotate(kQ, p, out);
    expectRotated(wide(kQ), p, out);
    for (std::size_t i = 0; i < p.size(); ++i) {
      ASSERT_LE(len(glm::dvec3(out[i]) - rotateExact(kQ, p[i])),
                bounds::kRotateEps * kEps * len(glm::dvec3(p[i])))
          << i;
    }
  }
}

TEST_F(ClientTest, EveryRotationKindAndLayout) {
  Client c = unixClient();
  const auto p = randomPoints(700, 2);
  std::vector<glm::vec3> out(p.size());
  const glm::dvec3 axis(1, 2, -0.5);
  const double angle = 1.1;
  c.rotateAxisAngle(axis, angle, p, out);
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_LE(len(glm::dvec3(out[i]) - rodriguesExact(axis, angle, p[i])),
              bounds::kRotateEps * kEps * len(glm::dvec3(p[i])))
        << i;
  }
  // Euler zyx (intrinsic) and the same rotation as a 3x3 matrix.
  const glm::dvec3 angles(0.3, -0.7, 1.9);
  ref::EulerSequence seq;
  ASSERT_TRUE(ref::parseEulerSequence("zyx", true, seq));
  const glm::dquat qe = Pose::fromEuler(seq, angles).rotation;
  c.rotate(Client::Rotation(Client::Euler{"zyx", true, angles}), p, out);
  expectRotated(qe, p, out);
  const auto m = Pose::fromRotation(qe).toMatrix();
  c.rotate(Client::Rotation(Client::Matrix{{m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]}}), p, out);
  expectRotated(qe, p, out);
  // xyzw points: w is copied through.
  std::vector<glm::vec4> p4, out4(p.size());
  for (const auto& v : p) p4.emplace_back(v, 7.25f);
  c.rotate(kQ, p4, out4);
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(out4[i].w, 7.25f);
    ASSERT_LE(len(glm::dvec3(glm::vec3(out4[i])) - rotateExact(kQ, p[i])),
              bounds::kRotateEps * kEps * len(glm::dvec3(p[i])));
  }
  // Per-point quaternions and axis-angles.
  const auto q = randomQuats(p.size(), 3);
  c.rotate(std::span<const glm::quat>(q), p, out);
  std::vector<glm::vec4> aa(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_LE(len(glm::dvec3(out[i]) - rotateExact(q[i], p[i])),
              bounds::kRotateEps * kEps * len(glm::dvec3(p[i])))
        << i;
    aa[i] = glm::vec4(0.3f, -1.0f, 0.5f, 0.001f * float(i));
  }
  c.rotateAxisAngle(aa, p, out);
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_LE(len(glm::dvec3(out[i]) - rodriguesExact(glm::dvec3(glm::vec3(aa[i])), double(aa[i].w), p[i])),
              bounds::kRotateEps * kEps * len(glm::dvec3(p[i])) + 1e-30)
        << i;
  }
}

TEST_F(ClientTest, Float64PointsFarFromTheOriginKeepTheirPrecision) {
  Client c = unixClient();
  std::vector<glm::dvec3> p;
  for (const auto& v : randomPoints(500, 4)) p.push_back(glm::dvec3(4.0e6, -3.0e6, 120.0) + glm::dvec3(v));
  std::vector<glm::dvec3> out(p.size());
  const Pose pose = Pose::fromRotation(wide(kQ), glm::dvec3(10, -20, 0.5));
  c.transform(pose, p, out);
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Around an offset chosen in double: the float error scales with |p - o| (tens of metres),
    // not with |p| (millions): well under a millimetre.
    ASSERT_LE(len(out[i] - pose.apply(p[i])), 1e-3) << i;
  }
}

TEST_F(ClientTest, SlerpAndComposeMatchTheOracle) {
  Client c = unixClient();
  const std::size_t n = 1000;
  const auto q0 = randomQuats(n, 5), q1 = randomQuats(n, 6), a = randomQuats(n, 7);
  std::vector<float> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = -0.5f + 2.0f * float(i) / float(n);
  std::vector<glm::quat> out(n);
  c.slerp(q0, q1, t, out);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_LE(rotationAngleBetween(wide(out[i]), slerpExact(q0[i], q1[i], t[i], true)),
              bounds::kSlerpAngle + 2 * kEps)
        << i;
  }
  c.slerp(q0[0], q1[0], t, out, SlerpPath::Shortest);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_LE(rotationAngleBetween(wide(out[i]), slerpExact(q0[0], q1[0], t[i], true)),
              bounds::kSlerpAngle + 2 * kEps)
        << i;
    ASSERT_NEAR(ref::norm(wide(out[i])), 1.0, bounds::kSlerpNormEps * kEps);
  }
  c.compose(a, q0, out);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dquat e = composeExact(a[i], q0[i]);
    ASSERT_LE(std::abs(wide(out[i]).x - e.x) + std::abs(wide(out[i]).y - e.y) +
                  std::abs(wide(out[i]).z - e.z) + std::abs(wide(out[i]).w - e.w),
              4 * 8 * kEps)
        << i;
  }
  c.compose(a, q1[3], out);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dquat e = composeExact(a[i], q1[3]);
    ASSERT_LE(std::abs(wide(out[i]).w - e.w) + std::abs(wide(out[i]).x - e.x), 2 * 8 * kEps) << i;
  }
}

TEST_F(ClientTest, TransformAboutACentreAndDeskewMatchTheOracle) {
  Client c = tcpClient();
  const auto p = randomPoints(2000, 8);
  std::vector<glm::vec3> out(p.size());
  const Pose pose = Pose::fromRotation(wide(kQ), glm::dvec3(3, -2, 1));
  const glm::dvec3 centre(1, 2, 3);
  c.transform(pose, p, out, centre);
  const Pose full{pose.rotation, pose.translation + centre - pose.rotate(centre)};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double bound = bounds::kRotateEps * kEps * (len(glm::dvec3(p[i]) - centre) + len(glm::dvec3(p[i]))) +
                         4 * kEps * len(full.translation);
    ASSERT_LE(len(glm::dvec3(out[i]) - full.apply(glm::dvec3(p[i]))), bound) << i;
  }
  DeskewSpec spec;
  spec.start = Pose::fromRotation(ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0), glm::dvec3(0.5, 0, 0));
  spec.end = Pose::fromRotation(ref::fromAxisAngle(glm::dvec3(0, 0, 1), 0.3), glm::dvec3(2.5, 1, 0));
  spec.startTime = 10.0;
  spec.endTime = 10.1;
  std::vector<double> times(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) times[i] = 10.0 + 0.1 * double(i) / double(p.size());
  spec.times.values = std::span<const double>(times);
  c.deskew(spec, p, out);
  const glm::dvec3 dt = spec.end.translation - spec.start.translation;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double tau = (times[i] - spec.startTime) / (spec.endTime - spec.startTime);
    const glm::dvec3 exact = interpolate(spec.start, spec.end, tau).apply(glm::dvec3(p[i]));
    const double bound = (bounds::kDeskewRotation + 8.5 * kEps) * len(glm::dvec3(p[i])) +
                         1.5 * kEps * len(spec.start.translation) + 2 * kEps * std::abs(tau) * len(dt) +
                         1e-6;  // tau rounded to float: |dR/dtau| |p| + |dt| times 2^-24
    ASSERT_LE(len(glm::dvec3(out[i]) - exact), bound) << i;
  }
}

TEST_F(ClientTest, AsyncCallsGiveTheSyncBits) {
  Client c = unixClient();
  const auto p = randomPoints(5000, 9);
  std::vector<glm::vec3> sync(p.size());
  c.rotate(kQ, p, sync);
  std::vector<std::vector<glm::vec3>> outs(8, std::vector<glm::vec3>(p.size()));
  std::vector<std::future<void>> futures;
  for (auto& o : outs) futures.push_back(c.rotateAsync(kQ, p, o));
  for (auto& f : futures) f.get();
  for (auto& o : outs) EXPECT_EQ(0, std::memcmp(o.data(), sync.data(), sync.size() * sizeof(glm::vec3)));
  // Errors come through the future.
  std::vector<glm::vec3> shorter(3);
  auto bad = c.rotateAsync(kQ, p, shorter);
  EXPECT_THROW(bad.get(), Error);
}

TEST_F(ClientTest, SplitSlerpAndComposeGiveTheUnaryBits) {
  Client unary = unixClient(), split = chunkedClient();
  const std::size_t n = 3001;  // 36 B per element: 28 pieces of 113
  const auto q0 = randomQuats(n, 10), q1 = randomQuats(n, 11);
  std::vector<float> t(n, 0.375f);
  std::vector<glm::quat> a(n), b(n);
  unary.slerp(q0, q1, t, a);
  split.slerp(q0, q1, t, b);
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), n * sizeof(glm::quat)));
  unary.compose(q0, q1, a);
  split.compose(q0, q1, b);
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), n * sizeof(glm::quat)));
}

TEST_F(ClientTest, StreamedRotateTransformDeskewGiveTheUnaryBits) {
  Client unary = unixClient(), stream = chunkedClient();
  const auto p = randomPoints(10000, 12);  // 12 B per point: 30 chunks of 341
  std::vector<glm::vec3> a(p.size()), b(p.size());
  unary.rotate(kQ, p, a);
  stream.rotate(kQ, p, b);
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), p.size() * sizeof(glm::vec3)));
  const Pose pose = Pose::fromRotation(wide(kQ), glm::dvec3(1, 2, 3));
  unary.transform(pose, p, a);
  stream.transform(pose, p, b);
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), p.size() * sizeof(glm::vec3)));
  std::vector<float> times(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) times[i] = float(i) / float(p.size());
  DeskewSpec spec;
  spec.end = pose;
  spec.times.values = std::span<const float>(times);
  unary.deskew(spec, p, a);
  stream.deskew(spec, p, b);
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), p.size() * sizeof(glm::vec3)));
}

// Unary point calls of 64 KiB or more go at the wire level (src/client/wire.hpp), smaller ones
// and streamed chunks as messages: every kind of large call must give the streamed bits.
TEST_F(ClientTest, LargeUnaryCallsOfEveryKindGiveTheStreamedBits) {
  Client unary = tcpClient(), stream = chunkedClient();
  const std::size_t n = 9000;  // 108 KB of xyz points
  const auto p = randomPoints(n, 21);
  const auto same = [](const auto& a, const auto& b, const char* call) {
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0]))) << call;
  };
  std::vector<glm::vec4> p4, a4(n), b4(n);
  for (const auto& v : p) p4.emplace_back(v, -3.5f);
  unary.rotate(kQ, p4, a4);
  stream.rotate(kQ, p4, b4);
  same(a4, b4, "rotate xyzw");
  EXPECT_EQ(a4[17].w, -3.5f);
  std::vector<glm::dvec3> pd, ad(n), bd(n);
  for (const auto& v : p) pd.emplace_back(glm::dvec3(v) + glm::dvec3(4e6, -2e6, 1e3));
  // (Float64 points are not the same bits in other chunks: each run of nearby points is
  // rotated about an offset of its own. Both are within the float error of |p - o|.)
  unary.rotate(Client::Rotation(wide(kQ)), pd, ad);
  stream.rotate(Client::Rotation(wide(kQ)), pd, bd);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 exact = ref::rotate(wide(kQ), pd[i]);
    ASSERT_LE(len(ad[i] - exact), 1e-3) << i;
    ASSERT_LE(len(bd[i] - exact), 1e-3) << i;
  }
  // Per-point quaternions and axis-angles: the second array travels beside the points.
  const auto q = randomQuats(n, 22);
  std::vector<glm::vec3> a(n), b(n);
  unary.rotate(q, p, a);
  stream.rotate(q, p, b);
  same(a, b, "per-point quaternions");
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_LE(len(glm::dvec3(a[i]) - rotateExact(q[i], p[i])),
              bounds::kRotateEps * kEps * len(glm::dvec3(p[i])))
        << i;
  }
  std::vector<glm::vec4> aa(n);
  for (std::size_t i = 0; i < n; ++i) aa[i] = glm::vec4(q[i].x, q[i].y, q[i].z, 0.001f * float(i));
  unary.rotateAxisAngle(aa, p, a);
  stream.rotateAxisAngle(aa, p, b);
  same(a, b, "per-point axis-angles");
  const Pose pose = Pose::fromRotation(wide(kQ), glm::dvec3(1, 2, 3));
  unary.transform(pose, p, a, glm::dvec3(5, 6, 7));
  stream.transform(pose, p, b, glm::dvec3(5, 6, 7));
  same(a, b, "transform about a centre");
  // Deskew with float64 seconds and uint32 nanoseconds after a base.
  DeskewSpec spec;
  spec.end = pose;
  spec.startTime = 100.0;
  spec.endTime = 100.1;
  std::vector<double> seconds(n);
  std::vector<std::uint32_t> ns(n);
  for (std::size_t i = 0; i < n; ++i) {
    ns[i] = std::uint32_t(100000000.0 * double(i) / double(n));
    seconds[i] = 100.0 + 1e-9 * double(ns[i]);
  }
  spec.times.values = std::span<const double>(seconds);
  unary.deskew(spec, p, a);
  stream.deskew(spec, p, b);
  same(a, b, "deskew float64 seconds");
  spec.times.values = std::span<const std::uint32_t>(ns);
  spec.times.baseTime = 100.0;
  unary.deskew(spec, p, a);
  stream.deskew(spec, p, b);
  same(a, b, "deskew uint32 nanoseconds");
  // A wire-level call the server refuses carries the server's message, and writes nothing.
  spec.endTime = spec.startTime;
  std::fill(a.begin(), a.end(), glm::vec3(0.5f));
  try {
    unary.deskew(spec, p, a);
    ADD_FAILURE() << "a zero time span was accepted";
  } catch (const ServiceError& e) {
    EXPECT_EQ(e.grpcCode(), 3) << e.what();
    EXPECT_NE(std::string(e.what()).find("Deskew: INVALID_ARGUMENT"), std::string::npos) << e.what();
  }
  EXPECT_EQ(a[n - 1], glm::vec3(0.5f));
}

// Several threads making large (wire-level) calls on one Client at once: each gets its own
// call's bits, the same as made alone.
TEST_F(ClientTest, ConcurrentLargeUnaryCallsOnOneClientGiveTheirOwnBits) {
  Client c = tcpClient();
  constexpr int kThreads = 4;
  const std::size_t n = 20000;
  std::vector<std::vector<glm::vec3>> in, alone(kThreads), together(kThreads);
  std::vector<glm::quat> q;
  for (int k = 0; k < kThreads; ++k) {
    in.push_back(randomPoints(n, 30 + unsigned(k)));
    q.push_back(randomQuats(1, 40 + unsigned(k))[0]);
    alone[k].resize(n);
    together[k].resize(n);
    c.rotate(q[k], in[k], alone[k]);
  }
  std::vector<std::thread> threads;
  for (int k = 0; k < kThreads; ++k) {
    threads.emplace_back([&, k] {
      for (int round = 0; round < 5; ++round) c.rotate(q[k], in[k], together[k]);
    });
  }
  for (auto& t : threads) t.join();
  for (int k = 0; k < kThreads; ++k) {
    EXPECT_EQ(0, std::memcmp(alone[k].data(), together[k].data(), n * sizeof(glm::vec3))) << k;
    expectRotated(wide(q[k]), in[k], together[k]);
  }
}

TEST_F(ClientTest, SharedRegionRotatesInPlace) {
  Client c = unixClient();
  const auto p = randomPoints(4096, 13);
  Client::SharedRegion region = c.createRegion(64 + p.size() * sizeof(glm::vec3));
  EXPECT_NE(region.id(), 0u);
  auto view = region.as<glm::vec3>(p.size(), 64);
  std::copy(p.begin(), p.end(), view.begin());
  c.rotate(Client::Rotation(wide(kQ)), region.points(PointLayout::XyzF32, p.size(), 64));
  expectRotated(wide(kQ), p, std::vector<glm::vec3>(view.begin(), view.end()));
  // Past the region's end: refused, nothing written.
  EXPECT_THROW(c.rotate(Client::Rotation(wide(kQ)), region.points(PointLayout::XyzF32, p.size() + 10, 64)),
               ServiceError);
  // The same region again: no new registration needed.
  std::copy(p.begin(), p.end(), view.begin());
  c.transform(Pose::fromRotation(wide(kQ)), region.points(PointLayout::XyzF32, p.size(), 64));
  expectRotated(wide(kQ), p, std::vector<glm::vec3>(view.begin(), view.end()));
}

TEST_F(ClientTest, ServerErrorsCarryTheServersMessage) {
  Client c = unixClient();
  const auto p = randomPoints(10, 14);
  std::vector<glm::vec3> out(p.size());
  try {
    c.rotate(Client::Rotation(glm::dquat(0.0, 0.0, 0.0, 0.0)), p, out);
    FAIL() << "a zero quaternion was accepted";
  } catch (const ServiceError& e) {
    EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
    EXPECT_EQ(e.grpcCode(), 3);  // INVALID_ARGUMENT
    EXPECT_NE(std::string(e.what()).find("quaternion"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Rotate"), std::string::npos) << e.what();
  }
  // Checked here, before any call.
  std::vector<glm::vec3> shorter(3);
  EXPECT_THROW(c.rotate(kQ, p, shorter), Error);
  // Nothing listens there: UNAVAILABLE within the deadline.
  ClientOptions o = options("unix:" + (server_->dir() / "nobody.sock").string());
  o.timeout = 2s;
  Client nobody(o);
  try {
    nobody.rotate(kQ, p, out);
    FAIL() << "a call to nowhere succeeded";
  } catch (const ServiceError& e) {
    EXPECT_EQ(e.kind(), Error::Kind::Io);
    EXPECT_EQ(e.grpcCode(), 14) << e.what();  // UNAVAILABLE
  }
  EXPECT_THROW(Client("no-port-here"), Error);
}

// ---- the CLI: --remote gives the bytes of a local run on the same backend.

std::string fileText(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// XYZ text written as PLY gets the comment "written by vkrot from the XYZ file NAME": NAME is
// the input's path locally, but the server reads the stream from a pipe of its own and names
// that. Known difference (the protocol has no field for the client's file name): that one line
// is compared only for its presence.
std::string withoutXyzSourceComment(std::string text) {
  const std::string key = "comment written by vkrot from the XYZ file ";
  const std::size_t at = text.find(key);
  if (at != std::string::npos) text.erase(at, text.find('\n', at) - at);
  return text;
}

TEST_F(ClientTest, CliRotateRemoteIsByteIdenticalToLocal) {
  TempDir dir("vkrot-client-cli");
  const auto xyz = dir.dir() / "in.xyz";
  {
    std::ofstream f(xyz);
    f << "# a comment\nx y z intensity\n";
    for (const auto& v : randomPoints(5000, 15, 100.0f)) f << v.x << ' ' << v.y << ' ' << v.z << " 7\n";
  }
  // The same points as a binary PLY (with normals-free vertices and the header comment).
  const auto ply = dir.dir() / "in.ply";
  {
    const Outcome o = runCli({"rotate", "--backend", "cpu", "--quat-wxyz", "1,0,0,0", "--format", "binary",
                              xyz.string(), "-o", ply.string()}, dir.dir());
    ASSERT_TRUE(o.exited && o.code == 0) << o.describe() << o.err;
  }
  const std::vector<std::vector<std::string>> transforms = {
      {"--quat-wxyz", "0.7071068,0,0,0.7071068"},
      {"--axis-angle-deg", "1,2,3,40", "--translate", "1,2,3"},
      {"--euler-deg", "zyx:30,10,-5", "--center", "1,1,1"},
      {"--matrix", "0,-1,0,10,1,0,0,20,0,0,1,0,0,0,0,1"},
  };
  for (const auto& input : {xyz, ply}) {
    for (const auto& t : transforms) {
      for (const std::string format : {"", "ascii", "binary", "xyz"}) {
        SCOPED_TRACE(input.filename().string() + " " + t[0] + " " + format);
        std::vector<std::string> args = {"rotate", "--backend", "vulkan"};
        args.insert(args.end(), t.begin(), t.end());
        if (!format.empty()) args.insert(args.end(), {"--format", format});
        args.push_back(input.string());
        std::vector<std::string> local = args, remote = args;
        local.insert(local.end(), {"-o", (dir.dir() / "local.out").string()});
        remote.insert(remote.end(), {"-o", (dir.dir() / "remote.out").string(), "--remote", server_->unixAddress()});
        const Outcome l = runCli(local, dir.dir());
        ASSERT_TRUE(l.exited && l.code == 0) << l.describe() << l.err;
        const Outcome r = runCli(remote, dir.dir());
        ASSERT_TRUE(r.exited && r.code == 0) << r.describe() << r.err;
        std::string a = fileText(dir.dir() / "local.out"), b = fileText(dir.dir() / "remote.out");
        ASSERT_FALSE(a.empty());
        const bool xyzToPly = input == xyz && (format == "ascii" || format == "binary");
        if (xyzToPly) {
          EXPECT_NE(b.find("comment written by vkrot from the XYZ file "), std::string::npos);
          a = withoutXyzSourceComment(a);
          b = withoutXyzSourceComment(b);
        }
        EXPECT_TRUE(a == b) << "remote output differs (" << a.size() << " vs " << b.size() << " bytes)";
      }
    }
  }
  // Standard input to standard output, over TCP.
  const Outcome l = runCli({"rotate", "--backend", "vulkan", "--quat-wxyz", "0.5,0.5,0.5,0.5"}, dir.dir(), xyz);
  const Outcome r = runCli({"rotate", "--quat-wxyz", "0.5,0.5,0.5,0.5", "--remote", server_->tcpAddress()},
                           dir.dir(), xyz);
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe() << r.err;
  ASSERT_FALSE(l.out.empty());
  EXPECT_TRUE(l.out == r.out);
}

TEST_F(ClientTest, CliRotateRemoteRejectsBadInputAndUnsupportedFlags) {
  TempDir dir("vkrot-client-cli");
  const auto bad = dir.dir() / "bad.xyz";
  { std::ofstream(bad) << "1 2 3\n4 five 6\n"; }
  const auto out = dir.dir() / "out.xyz";
  const Outcome r = runCli({"rotate", "--quat-wxyz", "1,0,0,0", bad.string(), "-o", out.string(),
                            "--remote", server_->unixAddress()}, dir.dir());
  EXPECT_TRUE(r.exited && r.code == 3) << r.describe() << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  // The server's message names this file (sent as CloudOptions.input_name), not its own pipe.
  EXPECT_NE(r.err.find(bad.string() + ": line 2"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("<input stream>"), std::string::npos) << r.err;
  const Outcome inv = runCli({"rotate", "--quat-wxyz", "1,0,0,0", "--inverse", bad.string(),
                              "--remote", server_->unixAddress()}, dir.dir());
  EXPECT_TRUE(inv.exited && inv.code == 2) << inv.describe() << inv.err;
  EXPECT_NE(inv.err.find("--inverse"), std::string::npos) << inv.err;
}

TEST_F(ClientTest, CliSlerpRemoteIsByteIdenticalToLocal) {
  TempDir dir("vkrot-client-cli");
  const auto lines = dir.dir() / "pairs.txt";
  {
    std::ofstream f(lines);
    const auto q0 = randomQuats(300, 16), q1 = randomQuats(300, 17);
    for (std::size_t i = 0; i < q0.size(); ++i) {
      f << q0[i].w << ' ' << q0[i].x << ' ' << q0[i].y << ' ' << q0[i].z << ' ' << q1[i].w << ' '
        << q1[i].x << ' ' << q1[i].y << ' ' << q1[i].z << ' ' << (float(i) / 299.0f) << '\n';
    }
  }
  const std::vector<std::vector<std::string>> cases = {
      {"slerp", "--from-wxyz", "1,0,0,0", "--to-wxyz", "0,0,0,1", "--t", "0,0.25,0.5,0.75,1,1.5"},
      {"slerp", "--direct", "--xyzw", lines.string()},
      {"slerp", "--check", lines.string()},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.back());
    std::vector<std::string> local = c, remote = c;
    local.insert(local.end(), {"--backend", "vulkan"});
    remote.insert(remote.end(), {"--remote", server_->unixAddress()});
    const Outcome l = runCli(local, dir.dir());
    ASSERT_TRUE(l.exited && l.code == 0) << l.describe() << l.err;
    const Outcome r = runCli(remote, dir.dir());
    ASSERT_TRUE(r.exited && r.code == 0) << r.describe() << r.err;
    ASSERT_FALSE(l.out.empty());
    EXPECT_EQ(l.out, r.out);
  }
}

TEST_F(ClientTest, LoadgenChecksEveryResponse) {
  TempDir dir("vkrot-client-loadgen");
  const Outcome r = runCli({"loadgen", "--remote", server_->unixAddress(), "--clients", "3",
                            "--calls", "150", "--sizes", "1,64,3000", "--quiet",
                            "--ops", "rotate,axis-angle,euler,slerp,slerp-arc,compose,transform,deskew,per-point"},
                           dir.dir());
  EXPECT_TRUE(r.exited && r.code == 0) << r.describe() << r.out << r.err;
  EXPECT_NE(r.out.find("150 calls"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 errors, 0 mismatches"), std::string::npos) << r.out;
}

TEST_F(ClientTest, LoadgenSharedMemoryChecksEveryResponse) {
  TempDir dir("vkrot-client-loadgen");
  const Outcome r = runCli({"loadgen", "--remote", server_->unixAddress(), "--clients", "2",
                            "--calls", "60", "--sizes", "1,64,3000", "--quiet", "--ops", "shared"},
                           dir.dir());
  EXPECT_TRUE(r.exited && r.code == 0) << r.describe() << r.out << r.err;
  EXPECT_NE(r.out.find("60 calls"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 errors, 0 mismatches"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace vkrot::test
