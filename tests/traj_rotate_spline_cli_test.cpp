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
#include "support/trajectory_cli.hpp"
#include "vkrot/reference.hpp"

namespace {

using vkrot::test::readFile;
using vkrot::test::SplineOracle;
using vkrot::test::TempDir;
using vkrot::test::writeFile;
using namespace vkrot::test::trajectory_cli;  // Track, Pt, binaryPly, ...

constexpr double kEps = FLT_EPSILON;
constexpr double kSplineRotation = 4e-6;  // bounds::kDeskewSplineRotation
const char* const kBackends[] = {"cpu", "cpu-fast", "vulkan"};

using Result = vkrot::test::CliResult;

Result run(const TempDir& dir, const std::string& args, const std::string& input = "/dev/null") {
  return vkrot::test::runCli(dir.dir(), args, input);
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
  writeFile(dir / "in.ply", binaryPly(pts, "uint", "t"));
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
  writeFile(dir / "in.ply", binaryPly(pts, "double", "timestamp"));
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
  writeFile(dir / "in.ply", binaryPly(pts, "uint", "t"));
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
  writeFile(dir / "in.ply", binaryPly(pts, "uint", "t"));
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
