// `vkrot rotate --trajectory FILE --time-property t --spline` run as a program: de-skew along the
// cubic rotation spline through a TUM trajectory's poses (SciPy RotationSpline, translation
// linear in time), every output point and normal compared with the long-double spline oracle
// (tests/support/spline_oracle.hpp) at the point's own time, on every backend: binary PLY with
// uint32 ns after the first pose, and float64 seconds over 5 s in random order in small chunks
// (several device calls, each over all the poses). Then: the output differs from the slerp
// de-skew's where the path curves, --check with the spline's bound, --spline without
// --trajectory (exit 2), a point outside the trajectory (exit 3), --help.
//
// Bound per point (eps = FLT_EPSILON), from engine.hpp's spline de-skew (rotate only on the
// device) and the point-cloud job's offsets: (4e-6 + 8.5 eps) |r| with |r| = |p - o| <= |p|,
// plus 2 W |r| dt for the device's float time offset (dt <= span 2^-24; W the largest angular
// rate at the spline's knots, doubled for the rate between them), plus the output's rounding to
// float (0.87 eps |p'|), plus a few double roundings of the offset arithmetic.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/cli_run.hpp"
#include "support/double_reference.hpp"
#include "support/spline_oracle.hpp"
#include "support/temp_dir.hpp"
#include "vkrot/reference.hpp"

namespace {

using vkrot::test::readFile;
using vkrot::test::SplineOracle;
using vkrot::test::TempDir;
using vkrot::test::writeFile;
using Real = long double;

constexpr double kEps = FLT_EPSILON;
constexpr double kSplineRotation = 4e-6;  // bounds::kDeskewSplineRotation
const char* const kBackends[] = {"cpu", "cpu-fast", "vulkan"};

using Result = vkrot::test::CliResult;

Result run(const TempDir& dir, const std::string& args, const std::string& input = "/dev/null") {
  return vkrot::test::runCli(dir.dir(), args, input);
}

std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// K poses from t0 over `span` s, rotation steps up to maxStep rad about random axes (a curved
// path), translations near `origin`.
struct Track {
  std::vector<double> times, relTimes;
  std::vector<glm::dquat> rotations;
  std::vector<glm::dvec3> translations;
  double tMax = 0;

  std::string tum() const {
    std::string s = "# timestamp tx ty tz qx qy qz qw\n";
    for (std::size_t i = 0; i < times.size(); ++i) {
      const glm::dquat& q = rotations[i];
      const glm::dvec3& t = translations[i];
      s += g17(times[i]) + " " + g17(t.x) + " " + g17(t.y) + " " + g17(t.z) + " " + g17(q.x) + " " + g17(q.y) + " " +
           g17(q.z) + " " + g17(q.w) + "\n";
    }
    return s;
  }
};

Track makeTrack(std::mt19937_64& rng, double t0, double span, std::size_t k, double maxStep, glm::dvec3 origin,
                double metres) {
  std::uniform_real_distribution<double> u(-1, 1), gap(0.6, 1.4);
  Track tr;
  glm::dquat q = glm::normalize(vkrot::ref::quatFromWxyz(0.9, 0.1, -0.2, 0.3));
  glm::dvec3 t = origin;
  std::vector<double> gaps;
  double sum = 0;
  for (std::size_t i = 0; i + 1 < k; ++i) sum += gaps.emplace_back(gap(rng));
  double time = t0;
  for (std::size_t i = 0; i < k; ++i) {
    tr.times.push_back(time);
    tr.rotations.push_back(q);
    tr.translations.push_back(t);
    tr.tMax = std::max(tr.tMax, glm::length(t));
    if (i + 1 == k) break;
    q = glm::normalize(vkrot::ref::fromAxisAngle<double>(glm::normalize(glm::dvec3(u(rng), u(rng), u(rng))),
                                                         maxStep * (0.5 + 0.5 * u(rng))) * q);
    t += glm::dvec3(u(rng), u(rng), u(rng)) * (metres / double(k));
    time += gaps[i] / sum * span;
  }
  for (const double v : tr.times) tr.relTimes.push_back(v - tr.times.front());
  return tr;
}

// The exact spline de-skew at relative time t (long double spline of the relative times; the
// translation linear on the spline's segment).
glm::dvec3 exact(const Track& tr, const SplineOracle& oracle, Real t, const glm::dvec3& p, bool rotateOnly) {
  const std::size_t k = tr.relTimes.size();
  std::size_t i = 0;
  while (i + 2 < k && Real(tr.relTimes[i + 1]) <= t) ++i;
  const Real u = (t - Real(tr.relTimes[i])) / (Real(tr.relTimes[i + 1]) - Real(tr.relTimes[i]));
  const Real v[3] = {p.x, p.y, p.z};
  Real o[3];
  vkrot::test::detail::rotateByMatrix(vkrot::test::detail::widen(oracle.at(t).rotation), v, o);
  glm::dvec3 out;
  for (int c = 0; c < 3; ++c) {
    const Real a = tr.translations[i][c], b = tr.translations[i + 1][c];
    out[c] = static_cast<double>(o[c] + (rotateOnly ? Real(0) : a + u * (b - a)));
  }
  return out;
}

struct Pt {
  glm::dvec3 p, n;
  double value = 0;
  Real time = 0;  // seconds after the first pose
};

std::string binaryPly(const std::vector<Pt>& pts, bool isUint, const char* timeName) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(pts.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
                  "property float nz\nproperty " + (isUint ? "uint " : "double ") + timeName + "\nend_header\n";
  for (const Pt& p : pts) {
    const float v[6] = {float(p.p.x), float(p.p.y), float(p.p.z), float(p.n.x), float(p.n.y), float(p.n.z)};
    s.append(reinterpret_cast<const char*>(v), sizeof v);
    if (isUint) {
      const auto t = static_cast<std::uint32_t>(p.value);
      s.append(reinterpret_cast<const char*>(&t), 4);
    } else {
      s.append(reinterpret_cast<const char*>(&p.value), 8);
    }
  }
  return s;
}

// Positions and normals of a binary PLY written like binaryPly's input (empty when it is not).
std::vector<Pt> readBinaryPly(const std::string& bytes, bool isUint, std::size_t n) {
  std::vector<Pt> out;
  const std::size_t head = bytes.find("end_header\n");
  const std::size_t record = 24 + (isUint ? 4 : 8);
  if (head == std::string::npos || bytes.size() != head + 11 + n * record) return out;
  const char* d = bytes.data() + head + 11;
  for (std::size_t i = 0; i < n; ++i, d += record) {
    float v[6];
    std::memcpy(v, d, sizeof v);
    Pt p;
    p.p = glm::dvec3(v[0], v[1], v[2]);
    p.n = glm::dvec3(v[3], v[4], v[5]);
    out.push_back(p);
  }
  return out;
}

template <class F>
std::vector<Pt> floatPoints(std::mt19937_64& rng, std::size_t n, F time) {
  std::uniform_real_distribution<double> u(-1, 1), r(std::log(0.05), std::log(60.0));
  std::vector<Pt> pts(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i].p = glm::dvec3(glm::vec3(glm::normalize(glm::dvec3(u(rng), u(rng), u(rng))) * std::exp(r(rng))));
    pts[i].n = glm::dvec3(glm::vec3(glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)))));
    time(i, pts[i]);
  }
  return pts;
}

// Checks every output point and normal against the oracle; returns the largest fraction of the bound.
double checkRun(const std::string& what, const Track& tr, const std::vector<Pt>& pts, const std::string& bytes,
                bool isUint, double span) {
  const SplineOracle oracle(tr.relTimes, tr.rotations);
  const std::vector<Pt> got = readBinaryPly(bytes, isUint, pts.size());
  EXPECT_EQ(got.size(), pts.size()) << what << ": the output is not the expected PLY";
  if (got.size() != pts.size()) return INFINITY;
  const double dt = std::min(span, 1.0) * 0x1p-24;
  const double w = 2 * oracle.rateScale();
  double worst = 0, worstNormal = 0, maxAbs = 0;
  int failures = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const glm::dvec3 e = exact(tr, oracle, pts[i].time, pts[i].p, false);
    const double r = glm::length(pts[i].p);
    const double bound = (kSplineRotation + 8.5 * kEps) * r + w * r * dt + 0.87 * kEps * glm::length(e) +
                         8 * DBL_EPSILON * (r + tr.tMax + glm::length(e));
    const double err = glm::length(got[i].p - e);
    maxAbs = std::max(maxAbs, err);
    worst = std::max(worst, err / bound);
    if (!(err <= bound) && failures++ < 5) ADD_FAILURE() << what << " point " << i << ": error " << err << " > " << bound;
    const glm::dvec3 en = exact(tr, oracle, pts[i].time, pts[i].n, true);
    const double nb = kSplineRotation + 8.87 * kEps + w * dt;
    const double ne = glm::length(got[i].n - en);
    worstNormal = std::max(worstNormal, ne / nb);
    if (!(ne <= nb) && failures++ < 5) ADD_FAILURE() << what << " normal " << i << ": error " << ne << " > " << nb;
  }
  std::printf("[ measured ] %s: max |error| %.3g m, %.3g of the bound; normals %.3g of theirs\n", what.c_str(), maxAbs,
              worst, worstNormal);
  return worst;
}

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

TEST(RotateSplineCli, BinaryPlyUint32NanosecondsOnEveryBackend) {
  TempDir dir;
  std::mt19937_64 rng(201);
  const double t0 = 1700000000.0;
  const Track tr = makeTrack(rng, t0, 0.1, 12, 0.3, glm::dvec3(3, -2, 0.5), 2.0);
  writeFile(dir / "odom.tum", tr.tum());
  std::uniform_int_distribution<std::uint32_t> ns(0, 99'999'999);
  const std::vector<Pt> pts = floatPoints(rng, 3000, [&](std::size_t i, Pt& p) {
    p.value = i == 0 ? 0.0 : double(ns(rng));
    p.time = Real(p.value) * Real(1e-9);
  });
  writeFile(dir / "in.ply", binaryPly(pts, true, "t"));
  const std::string flags = " --trajectory " + quoted(dir / "odom.tum") +
                            " --time-property t --time-unit ns --time-base first-pose " + quoted(dir / "in.ply");
  for (const char* backend : kBackends) {
    const Result r = run(dir, std::string("rotate --backend ") + backend + " --spline" + flags + " -o " +
                                  quoted(dir / "spline.ply"));
    ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
    checkRun(std::string(backend) + " --spline, binary PLY, uint32 ns", tr, pts, readFile(dir / "spline.ply"), true,
             0.1);
  }
  // The slerp de-skew of the same file differs by far more than the bound (the path curves).
  const Result r = run(dir, std::string("rotate --backend cpu") + flags + " -o " + quoted(dir / "slerp.ply"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<Pt> a = readBinaryPly(readFile(dir / "spline.ply"), true, pts.size());
  const std::vector<Pt> b = readBinaryPly(readFile(dir / "slerp.ply"), true, pts.size());
  ASSERT_EQ(a.size(), pts.size());
  ASSERT_EQ(b.size(), pts.size());
  double gap = 0, use = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d = glm::length(a[i].p - b[i].p);
    gap = std::max(gap, d);
    use = std::max(use, d / ((kSplineRotation + 1.6e-6 + 20 * kEps) * glm::length(pts[i].p) + 1e-6));
  }
  std::printf("[ measured ] spline - slerp outputs: up to %.3g m, %.3g of both bounds\n", gap, use);
  EXPECT_GT(use, 100.0);
}

TEST(RotateSplineCli, ChunksSpanningSecondsInRandomTimeOrder) {
  TempDir dir;
  std::mt19937_64 rng(202);
  const double t0 = 1700000100.25;
  const Track tr = makeTrack(rng, t0, 5.0, 40, 0.4, glm::dvec3(-40, 10, 2), 30.0);
  writeFile(dir / "odom.tum", tr.tum());
  std::uniform_real_distribution<double> u(0, 4.9999);
  const std::vector<Pt> pts = floatPoints(rng, 5000, [&](std::size_t, Pt& p) {
    p.value = t0 + u(rng);
    p.time = Real(p.value) - Real(t0);
  });
  writeFile(dir / "in.ply", binaryPly(pts, false, "timestamp"));
  for (const char* backend : kBackends) {
    const Result r = run(dir, std::string("rotate --backend ") + backend + " --chunk-points 1500 --spline --trajectory " +
                                  quoted(dir / "odom.tum") + " --time-property timestamp " + quoted(dir / "in.ply") +
                                  " -o " + quoted(dir / "out.ply"));
    ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
    checkRun(std::string(backend) + " --spline, 5 s in random order", tr, pts, readFile(dir / "out.ply"), false, 5.0);
  }
}

TEST(RotateSplineCli, CheckUsesTheSplineBound) {
  TempDir dir;
  std::mt19937_64 rng(203);
  const Track tr = makeTrack(rng, 1700000400.0, 0.1, 10, 0.3, glm::dvec3(1, 2, 3), 2.0);
  writeFile(dir / "odom.tum", tr.tum());
  std::uniform_int_distribution<std::uint32_t> ns(0, 99'000'000);
  const std::vector<Pt> pts = floatPoints(rng, 2000, [&](std::size_t, Pt& p) { p.value = double(ns(rng)); });
  writeFile(dir / "in.ply", binaryPly(pts, true, "t"));
  for (const char* backend : kBackends) {
    const Result r = run(dir, std::string("rotate --backend ") + backend + " --check --stats --spline --trajectory " +
                                  quoted(dir / "odom.tum") + " --time-property t --time-unit ns --time-base first-pose " +
                                  quoted(dir / "in.ply") + " -o " + quoted(dir / "out.ply"));
    ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
    EXPECT_NE(r.err.find("bound 83.1: ok"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("rotation spline"), std::string::npos) << r.err;
  }
}

TEST(RotateSplineCli, SplineWithoutTrajectoryIsAUsageError) {
  TempDir dir;
  writeFile(dir / "in.xyz", "1 2 3\n");
  const std::string in = " " + quoted(dir / "in.xyz") + " -o " + quoted(dir / "out.xyz");
  for (const std::string& args : {"rotate --spline" + in, "rotate --spline --time-property t" + in,
                                 "rotate --spline --quat-wxyz 1,0,0,0" + in}) {
    const Result r = run(dir, args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("--spline interpolates the rotations of a trajectory: it needs --trajectory"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.xyz"));
  }
}

TEST(RotateSplineCli, APointOutsideTheTrajectoryIsExit3) {
  TempDir dir;
  writeFile(dir / "k.tum",
            "1700000000.0 0 0 0 0 0 0 1\n1700000000.05 0.5 0 0 0 0 0.0998334 0.9950042\n"
            "1700000000.1 1 0 0 0.3 0 0.1986693 0.9800666\n");
  std::vector<Pt> pts(6);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts[i].p = glm::dvec3(1, 2, 3);
    pts[i].n = glm::dvec3(0, 0, 1);
    pts[i].value = i == 4 ? 150'000'000 : 50'000'000;
  }
  writeFile(dir / "in.ply", binaryPly(pts, true, "t"));
  const Result r = run(dir, "rotate --backend cpu --spline --trajectory " + quoted(dir / "k.tum") +
                                " --time-property t --time-unit ns --time-base first-pose " + quoted(dir / "in.ply") +
                                " -o " + quoted(dir / "out.ply"));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("vertex 4"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.ply"));
}

TEST(RotateSplineCli, HelpDescribesSpline) {
  TempDir dir;
  const Result r = run(dir, "rotate --help");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* text : {"--spline", "C2 cubic rotation spline", "--time-property t --spline"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << text;
  }
}

}  // namespace
