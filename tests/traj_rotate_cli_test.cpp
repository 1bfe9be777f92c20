// `vkrot rotate --trajectory` run as a program: de-skew along a TUM trajectory of K poses, every
// output point (and normal) compared with the pose interpolated at the point's own time in long
// double (tests/support/trajectory_oracle.hpp), on every backend, for binary PLY with uint32
// nanoseconds after the sweep start (Ouster 't'), ascii PLY with float64 Unix seconds far from
// the origin (Hesai 'timestamp'), XYZ with relative seconds (--time-base first-pose), and a
// chunk spanning seconds in random time order. Then the errors: TUM lines (line and column,
// exit 3), a point outside the trajectory (exit 3 naming it, no output), conflicting flags
// (exit 2).
//
// Bound per point (eps = FLT_EPSILON), from engine.hpp's keyframe de-skew (rotate only on the
// device) and the point-cloud job's offsets: (1.6e-6 + 8.5 eps) |r| with |r| = |p - o| <= |p|
// (double data: <= the cloud's half-diagonal), plus |omega| |r| dt for the device's float time
// offset (dt <= span 2^-24), plus the output's rounding to float (0.87 eps |p'| for float
// properties), plus a few double roundings of the offset arithmetic.

#include <algorithm>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/cli_run.hpp"
#include "support/double_reference.hpp"
#include "support/temp_dir.hpp"
#include "support/trajectory_cli.hpp"
#include "support/trajectory_oracle.hpp"
#include "vkrot/reference.hpp"

namespace {

using vkrot::test::readFile;
using vkrot::test::TempDir;
using vkrot::test::writeFile;
using namespace vkrot::test::trajectory_cli;  // Track, Pt, binaryPly, ...

constexpr double kEps = FLT_EPSILON;
const char* const kBackends[] = {"cpu", "cpu-fast", "vulkan"};

using Result = vkrot::test::CliResult;

// Runs the tool with `args`, standard input from `input` (default: nothing).
Result run(const TempDir& dir, const std::string& args, const std::string& input = "/dev/null") {
  return vkrot::test::runCli(dir.dir(), args, input);
}

std::string floatText(float v) {
  char b[32];
  return std::string(b, std::to_chars(b, b + sizeof b, v).ptr);
}

// The maxima of one run, printed with the test's results.
struct Measure {
  double maxAbs = 0, maxUse = 0, maxNormalUse = -1;  // -1: no normals
  void print(const std::string& what) const {
    std::printf("[ measured ] %s: max |error| %.3g m, %.3g of the bound", what.c_str(), maxAbs, maxUse);
    if (maxNormalUse >= 0) std::printf("; normals %.3g of theirs", maxNormalUse);
    std::printf("\n");
  }
};

// Checks one output point against the oracle; r is the residual's bound |p - o|, dt the device's
// time resolution, outFloat whether the output property is float32.
void checkPoint(const Track& tr, const Pt& in, const glm::dvec3& got, double r, double dt, bool outFloat,
                Measure& m, const std::string& what, std::size_t i, int& failures) {
  const glm::dvec3 exact = tr.exact(in.time, in.p, false);
  const double e = glm::length(got - exact);
  const double bound = (1.6e-6 + 8.5 * kEps) * r + tr.maxOmega * r * dt +
                       (outFloat ? 0.87 * kEps * glm::length(exact) : 0.0) +
                       8 * DBL_EPSILON * (glm::length(in.p) + tr.tMax + glm::length(exact)) + 1e-30;
  m.maxAbs = std::max(m.maxAbs, e);
  m.maxUse = std::max(m.maxUse, e / bound);
  if (!(e <= bound) && failures++ < 5) {
    ADD_FAILURE() << what << " point " << i << ": error " << e << " > bound " << bound << " (got " << got.x << " "
                  << got.y << " " << got.z << ", exact " << exact.x << " " << exact.y << " " << exact.z << ")";
  }
}

void checkBinaryRun(const std::string& what, const Track& tr, const std::vector<Pt>& pts, const std::string& bytes,
                    bool isUint, double span) {
  const std::vector<Pt> got = readBinaryPly(bytes, isUint, pts.size());
  ASSERT_EQ(got.size(), pts.size()) << what << ": the output is not the expected PLY";
  Measure m;
  int failures = 0;
  const double dt = std::min(span, 1.0) * 0x1p-24;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(got[i].value, pts[i].value) << what << ": the time property changed at " << i;
    checkPoint(tr, pts[i], got[i].p, glm::length(pts[i].p), dt, true, m, what, i, failures);
    const glm::dvec3 exactN = tr.exact(pts[i].time, pts[i].n, true);
    const double e = glm::length(got[i].n - exactN);
    const double bound = (1.6e-6 + 8.87 * kEps) + tr.maxOmega * dt;
    m.maxNormalUse = std::max(m.maxNormalUse, e / bound);
    if (!(e <= bound) && failures++ < 5) ADD_FAILURE() << what << " normal " << i << ": error " << e;
  }
  EXPECT_EQ(failures, 0) << what;
  m.print(what);
}

TEST(RotateTrajectoryCli, BinaryPlyUint32NanosecondsAfterTheSweepStart) {
  TempDir dir;
  std::mt19937_64 rng(101);
  const double t0 = 1700000000.0;
  const Track tr = makeTrack(rng, t0, 0.1, 12, 0.05, glm::dvec3(3, -2, 0.5), 2.0);
  writeFile(dir / "odom.tum", tr.tum());
  const double base = t0 + 0.002;  // the sweep starts 2 ms after the first pose
  std::uniform_int_distribution<std::uint32_t> ns(0, 97'000'000);
  std::vector<Pt> pts = floatPoints(rng, 3000, [&](std::size_t i, Pt& p) {
    p.value = i == 0 ? 0.0 : i == 1 ? 97'999'000.0 : double(ns(rng));  // the sweep's ends
    p.time = (Real(base) - Real(t0)) + Real(p.value) * Real(1e-9);
  });
  writeFile(dir / "in.ply", binaryPly(pts, "uint", "t"));
  for (const char* backend : kBackends) {
    const Result r = run(dir, std::string("rotate --backend ") + backend + " --trajectory '" + (dir / "odom.tum").string() +
                                  "' --time-property t --time-unit ns --time-base " + g17(base) + " '" +
                                  (dir / "in.ply").string() + "' -o '" + (dir / "out.ply").string() + "'");
    ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
    checkBinaryRun(std::string(backend) + " binary PLY, uint32 ns", tr, pts, readFile(dir / "out.ply"), true, 0.1);
  }
}

TEST(RotateTrajectoryCli, ChunksSpanningSecondsInRandomTimeOrder) {
  TempDir dir;
  std::mt19937_64 rng(102);
  const double t0 = 1700000100.25;
  const Track tr = makeTrack(rng, t0, 5.0, 40, 0.2, glm::dvec3(-40, 10, 2), 30.0);
  writeFile(dir / "odom.tum", tr.tum());
  std::uniform_real_distribution<double> u(0, 4.9999);
  std::vector<Pt> pts = floatPoints(rng, 5000, [&](std::size_t, Pt& p) {
    p.value = t0 + u(rng);  // absolute float64 seconds, in no particular order
    p.time = Real(p.value) - Real(t0);
  });
  writeFile(dir / "in.ply", binaryPly(pts, "double", "timestamp"));
  for (const char* backend : kBackends) {
    // Small chunks: several per file, each sorted by time and cut into 1 s windows.
    const Result r = run(dir, std::string("rotate --backend ") + backend + " --chunk-points 1500 --trajectory '" +
                                  (dir / "odom.tum").string() + "' --time-property timestamp '" +
                                  (dir / "in.ply").string() + "' -o '" + (dir / "out.ply").string() + "'");
    ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
    checkBinaryRun(std::string(backend) + " 5 s in random order", tr, pts, readFile(dir / "out.ply"), false, 5.0);
  }
}

// ---- ascii PLY, double x y z near 4e6 m, float64 Unix seconds

TEST(RotateTrajectoryCli, AsciiPlyFloat64UnixSecondsFarFromTheOrigin) {
  TempDir dir;
  std::mt19937_64 rng(103);
  const double t0 = 1700000200.5;
  const Track tr = makeTrack(rng, t0, 0.1, 20, 0.05, glm::dvec3(1200, -800, 40), 2.0);
  writeFile(dir / "odom.tum", tr.tum());
  const glm::dvec3 centre(4.0e6, -3.0e6, 120.0);
  std::uniform_real_distribution<double> u(-1, 1), when(0, 0.0999);
  std::uniform_int_distribution<std::uint32_t> ns(0, 99'900'000);
  // Two clocks per point: 'timestamp' (float64 Unix seconds, which resolve 2.4e-7 s there) and
  // 't' (uint32 ns after the first pose, which a float offset does not resolve: the far-away
  // part R(t) o must be evaluated at the exact time).
  std::vector<Pt> pts(2000), nsPts(pts.size());
  glm::dvec3 lo(1e300), hi(-1e300);
  std::string text = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(pts.size()) +
                     "\nproperty double x\nproperty double y\nproperty double z\nproperty double timestamp\n"
                     "property uint t\nend_header\n";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts[i].p = centre + glm::dvec3(u(rng), u(rng), u(rng)) * 15.0;
    pts[i].value = i == 0 ? t0 : i == 1 ? tr.times.back() : t0 + when(rng);
    pts[i].time = Real(pts[i].value) - Real(t0);
    nsPts[i].p = pts[i].p;
    nsPts[i].value = double(ns(rng));
    nsPts[i].time = Real(nsPts[i].value) * Real(1e-9);
    lo = glm::min(lo, pts[i].p);
    hi = glm::max(hi, pts[i].p);
    text += g17(pts[i].p.x) + " " + g17(pts[i].p.y) + " " + g17(pts[i].p.z) + " " + g17(pts[i].value) + " " +
            g17(nsPts[i].value) + "\n";
  }
  writeFile(dir / "in.ply", text);
  // Each run's offset is the centre of its box, inside the cloud's box.
  const double halfDiagonal = 0.5 * glm::length(hi - lo);
  for (const char* backend : kBackends) {
    for (const bool nanoseconds : {false, true}) {
      const std::string what =
          std::string(backend) + " ascii PLY at 5e6 m, " + (nanoseconds ? "uint32 ns" : "float64 s");
      const std::vector<Pt>& in = nanoseconds ? nsPts : pts;
      const Result r = run(dir, std::string("rotate --backend ") + backend + " --trajectory '" +
                                    (dir / "odom.tum").string() + "' --time-property " +
                                    (nanoseconds ? "t --time-unit ns --time-base first-pose '" : "timestamp '") +
                                    (dir / "in.ply").string() + "' -o '" + (dir / "out.ply").string() + "'");
      ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
      const std::string out = readFile(dir / "out.ply");
      const std::size_t head = out.find("end_header\n");
      ASSERT_NE(head, std::string::npos);
      std::istringstream lines(out.substr(head + 11));
      Measure m;
      int failures = 0;
      for (std::size_t i = 0; i < in.size(); ++i) {
        glm::dvec3 got;
        double ts = 0, t = 0;
        ASSERT_TRUE(lines >> got.x >> got.y >> got.z >> ts >> t) << what << " line " << i;
        EXPECT_EQ(ts, pts[i].value) << what;
        EXPECT_EQ(t, nsPts[i].value) << what;
        checkPoint(tr, in[i], got, halfDiagonal, 0.1 * 0x1p-24, false, m, what, i, failures);
      }
      EXPECT_EQ(failures, 0) << what;
      // Sub-millimetre at 5e6 m (a float step there is 0.5 m).
      EXPECT_LT(m.maxAbs, 1e-3) << what;
      m.print(what);
    }
  }
}

// ---- XYZ with a header, relative seconds, --time-base first-pose

TEST(RotateTrajectoryCli, XyzRelativeSecondsFromTheFirstPose) {
  TempDir dir;
  std::mt19937_64 rng(104);
  const double t0 = 1700000300.0;
  const Track tr = makeTrack(rng, t0, 0.1, 8, 0.05, glm::dvec3(0.5, 0.5, 0), 1.5);
  writeFile(dir / "odom.tum", tr.tum());
  std::uniform_real_distribution<float> when(0.0f, 0.0999f);
  // The time column as short text; the tool reads it as double.
  std::vector<std::string> timeText;
  std::vector<Pt> pts = floatPoints(rng, 2000, [&](std::size_t, Pt& p) {
    timeText.push_back(floatText(when(rng)));
    p.value = std::strtod(timeText.back().c_str(), nullptr);
    p.time = Real(p.value);
  });
  std::string text = "x y z time\n";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Pt& p = pts[i];
    text += floatText(float(p.p.x)) + " " + floatText(float(p.p.y)) + " " + floatText(float(p.p.z)) + " " +
            timeText[i] + "\n";
  }
  writeFile(dir / "in.xyz", text);
  for (const char* backend : kBackends) {
    const std::string what = std::string(backend) + " XYZ, relative s";
    const Result r = run(dir, std::string("rotate --backend ") + backend + " --trajectory '" + (dir / "odom.tum").string() +
                                  "' --time-property time --time-base first-pose '" + (dir / "in.xyz").string() + "'");
    ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
    std::istringstream lines(r.out);
    std::string header;
    std::getline(lines, header);
    EXPECT_EQ(header, "x y z time");
    Measure m;
    int failures = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      glm::dvec3 got;
      double t = 0;
      ASSERT_TRUE(lines >> got.x >> got.y >> got.z >> t) << what << " line " << i;
      EXPECT_EQ(t, pts[i].value) << what;
      checkPoint(tr, pts[i], got, glm::length(pts[i].p), 0.1 * 0x1p-24, true, m, what, i, failures);
    }
    EXPECT_EQ(failures, 0) << what;
    m.print(what);
  }
}

// --check (the device's rotation against the CPU reference's) and standard streams: from
// standard input to standard output, the bytes of the file run.
TEST(RotateTrajectoryCli, CheckAndStandardStreams) {
  TempDir dir;
  std::mt19937_64 rng(105);
  const double t0 = 1700000400.0;
  const Track tr = makeTrack(rng, t0, 0.1, 10, 0.05, glm::dvec3(1, 2, 3), 2.0);
  writeFile(dir / "odom.tum", tr.tum());
  std::uniform_int_distribution<std::uint32_t> ns(0, 99'000'000);
  const std::vector<Pt> pts = floatPoints(rng, 5000, [&](std::size_t, Pt& p) { p.value = double(ns(rng)); });
  writeFile(dir / "in.ply", binaryPly(pts, "uint", "t"));
  const std::string flags = " --trajectory '" + (dir / "odom.tum").string() +
                            "' --time-property t --time-unit ns --time-base first-pose";
  for (const char* backend : kBackends) {
    Result r = run(dir, std::string("rotate --backend ") + backend + " --check" + flags + " '" +
                            (dir / "in.ply").string() + "' -o '" + (dir / "out.ply").string() + "'");
    ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
    EXPECT_NE(r.err.find("bound 42.8: ok"), std::string::npos) << r.err;
    const std::string file = readFile(dir / "out.ply");
    r = run(dir, std::string("rotate --backend ") + backend + flags, (dir / "in.ply").string());
    ASSERT_EQ(r.code, 0) << backend << ": " << r.err;
    EXPECT_TRUE(r.out == file) << backend << ": standard output differs from the file output";
  }
}

// ---- errors

const char* kTum =
    "# timestamp tx ty tz qx qy qz qw\n"
    "1700000000.0 0 0 0 0 0 0 1\n"
    "1700000000.05 0.5 0 0 0 0 0.0998334 0.9950042\n"
    "1700000000.1 1 0 0 0 0 0.1986693 0.9800666\n";

std::string smallPly(const std::vector<std::uint32_t>& ns) {
  std::vector<Pt> pts;
  for (std::uint32_t t : ns) {
    Pt p;
    p.p = glm::dvec3(1, 2, 3);
    p.n = glm::dvec3(0, 0, 1);
    p.value = t;
    pts.push_back(p);
  }
  return binaryPly(pts, "uint", "t");
}

TEST(RotateTrajectoryCli, APointOutsideTheTrajectoryIsExit3NamingItWithNoOutput) {
  TempDir dir;
  writeFile(dir / "k.tum", kTum);
  std::vector<std::uint32_t> ns(10, 50'000'000);
  ns[7] = 150'000'000;  // 0.15 s after the first pose: 0.05 s after the last
  writeFile(dir / "in.ply", smallPly(ns));
  for (const char* backend : kBackends) {
    const std::string flags = std::string("rotate --backend ") + backend + " --trajectory '" + (dir / "k.tum").string() +
                              "' --time-property t --time-unit ns --time-base first-pose '" + (dir / "in.ply").string() + "'";
    Result r = run(dir, flags + " -o '" + (dir / "out.ply").string() + "'");
    EXPECT_EQ(r.code, 3) << backend << ": " << r.err;
    EXPECT_NE(r.err.find("vertex 7"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("150000000 ns"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("1700000000.15 s"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("[1700000000, 1700000000.1]"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.ply")) << backend;
    // To standard output: every time is checked before anything is written.
    r = run(dir, flags);
    EXPECT_EQ(r.code, 3) << backend << ": " << r.err;
    EXPECT_EQ(r.out, "") << backend;
    EXPECT_NE(r.err.find("vertex 7"), std::string::npos) << r.err;
  }
  // Before the first pose: a relative time without --time-base is on the trajectory's clock (0 s).
  writeFile(dir / "in.ply", smallPly({0}));
  const Result r = run(dir, "rotate --backend cpu --trajectory '" + (dir / "k.tum").string() +
                                "' --time-property t '" + (dir / "in.ply").string() + "' -o '" +
                                (dir / "out.ply").string() + "'");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("vertex 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("before its first pose"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--time-base"), std::string::npos) << r.err;
}

TEST(RotateTrajectoryCli, BadTumLinesAreExit3NamingLineAndColumn) {
  TempDir dir;
  writeFile(dir / "in.ply", smallPly({1}));
  const auto rotate = [&](const std::string& tum) {
    writeFile(dir / "k.tum", tum);
    return run(dir, "rotate --backend cpu --trajectory '" + (dir / "k.tum").string() + "' --time-property t '" +
                        (dir / "in.ply").string() + "' -o '" + (dir / "out.ply").string() + "'");
  };
  const std::string k = (dir / "k.tum").string();
  struct Case {
    const char* tum;
    std::string where, what;
  };
  const Case cases[] = {
      {"0 0 0 0 0 0 0 1\n1 0 0 0 0 0 x 1\n", k + ":2:13:", "qz 'x' is not a finite number"},
      {"# poses\n0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n", k + ":3:14:", "expected 8 fields"},
      {"0 0 0 0 0 0 0 1 9\n", k + ":1:17:", "expected 8 fields"},
      {"0 0 0 0 0 0 0 1\n0 0 0 0 0 0 0 1\n", k + ":2:1:", "not after the previous pose"},
      {"0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 0\n", k + ":2:9:", "quaternion qx qy qz qw is zero"},
      {"0 0 0 0 0 0 0 1\n1 nan 0 0 0 0 0 1\n", k + ":2:3:", "tx 'nan' is not a finite number"},
      {"# one pose\n0 0 0 0 0 0 0 1\n", k + ": a trajectory needs at least 2 poses", "found 1"},
  };
  for (const Case& c : cases) {
    const Result r = rotate(c.tum);
    EXPECT_EQ(r.code, 3) << c.tum << r.err;
    EXPECT_NE(r.err.find(c.where), std::string::npos) << c.where << " not in: " << r.err;
    EXPECT_NE(r.err.find(c.what), std::string::npos) << c.what << " not in: " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.ply"));
  }
}

TEST(RotateTrajectoryCli, ConflictingFlagsAreRejected) {
  TempDir dir;
  writeFile(dir / "k.tum", kTum);
  writeFile(dir / "in.ply", smallPly({1}));
  const std::string traj = "rotate --backend cpu --trajectory '" + (dir / "k.tum").string() + "' ";
  const std::string in = " '" + (dir / "in.ply").string() + "' -o '" + (dir / "out.ply").string() + "'";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {traj + "--time-property t --quat-wxyz 1,0,0,0" + in, "do not combine it with --quat-wxyz"},
      {traj + "--time-property t --matrix 1,0,0,0,1,0,0,0,1" + in, "do not combine it with --matrix"},
      {traj + "--time-property t --translate 1,2,3 --inverse" + in, "--translate and --inverse"},
      {traj + "--time-property t --start-quat-wxyz 1,0,0,0 --end-quat-wxyz 1,0,0,0" + in,
       "--start-quat-wxyz and --end-quat-wxyz"},
      {traj + "--time-property t --time-range 0,1" + in, "do not combine it with --time-range"},
      {traj + in, "--trajectory needs --time-property NAME"},
      {traj + "--time-property t --time-unit min" + in, "--time-unit: 'min' is not a unit"},
      {traj + "--time-property t --time-base soon" + in, "--time-base: 'soon' is neither"},
      {"rotate --backend cpu --time-property t --time-unit ns" + in, "need --trajectory FILE"},
      {"rotate --backend cpu --quat-wxyz 1,0,0,0 --time-base 5" + in, "need --trajectory FILE"},
  };
  for (const Case& c : cases) {
    const Result r = run(dir, c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.message << " not in: " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out.ply"));
  }
  // A time property the file lacks.
  const Result r = run(dir, traj + "--time-property time" + in);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("'time'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("it has: nx, ny, nz, t"), std::string::npos) << r.err;
}

TEST(RotateTrajectoryCli, HelpDescribesTheTrajectoryFlags) {
  TempDir dir;
  const Result r = run(dir, "rotate --help");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* text : {"--trajectory FILE", "--time-unit s|ms|us|ns", "--time-base SECONDS|first-pose",
                           "TIME_BASE + value x TIME_UNIT", "vkrot rotate --trajectory odom.tum"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << text;
  }
}

}  // namespace
