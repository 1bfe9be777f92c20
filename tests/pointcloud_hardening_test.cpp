// vkrot_pointcloud against layouts that once gave wrong points with exit 0 (issue 7): double
// data with outliers, jumps and alternating near/far points inside one 256-point run; --check
// measured against the exact result; non-finite results and de-skew times named per point.
// Runs on the CPU backends (the offsets are host arithmetic); results are compared with the
// long-double oracle (support/double_reference.hpp).
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pointcloud/job.hpp"
#include "support/double_reference.hpp"
#include "support/io_helpers.hpp"
#include "support/ply_files.hpp"
#include "support/temp_dir.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/error.hpp"

namespace {

using ::testing::HasSubstr;
using vkrot::Engine;
using vkrot::Error;
using vkrot::pointcloud::DeskewSpec;
using vkrot::pointcloud::JobOptions;
using vkrot::pointcloud::JobStats;
using vkrot::pointcloud::RigidSpec;
using vkrot::test::PlyElem;
using vkrot::test::PlyFile;
using vkrot::test::readAll;

Engine makeEngine(vkrot::Backend backend) {
  vkrot::EngineOptions options;
  options.backend = backend;
  return Engine(options);
}

Engine& engineFor(vkrot::Backend backend) {
  static Engine cpu = makeEngine(vkrot::Backend::Cpu);
  static Engine fast = makeEngine(vkrot::Backend::CpuFast);
  return backend == vkrot::Backend::Cpu ? cpu : fast;
}

// A binary double PLY of these points (x, y, z) and, when given, a double time per point.
std::string doublePly(const std::vector<glm::dvec3>& points, const std::vector<double>& times = {}) {
  PlyFile f;
  PlyElem v{"vertex", {{"double", "x"}, {"double", "y"}, {"double", "z"}}, {}};
  if (!times.empty()) v.props.push_back({"double", "t"});
  for (std::size_t i = 0; i < points.size(); ++i) {
    v.rows.push_back({points[i].x, points[i].y, points[i].z});
    if (!times.empty()) v.rows.back().push_back(times[i]);
  }
  f.elements = {v};
  return vkrot::test::plyText(f);
}

RigidSpec turn30() {
  RigidSpec spec;
  spec.rotation = vkrot::ref::fromAxisAngle(glm::dvec3(0.3, -0.2, 1), std::numbers::pi / 6);
  spec.translation = glm::dvec3(2.5, -1, 0.25);
  return spec;
}

class HardeningJob : public vkrot::test::TempDirTest,
                     public ::testing::WithParamInterface<vkrot::Backend> {
 protected:
  Engine& engine() { return engineFor(GetParam()); }

  JobStats run(const std::string& text, JobOptions job) {
    write(path("in.ply"), text);
    job.input = path("in.ply");
    job.output = path("out.ply");
    return vkrot::pointcloud::run(engine(), job);
  }

  // Runs the rigid job with --check and asserts every point within (8 + 1/2) eps |p| (plus a few
  // double roundings) of R p + t in long double; returns the largest error found here.
  double expectEveryPointWithinBound(const std::vector<glm::dvec3>& points) {
    const RigidSpec spec = turn30();
    JobOptions job;
    job.transform = spec;
    job.check = true;
    const JobStats stats = run(doublePly(points), job);
    const auto out = readAll(contents(path("out.ply"))).positions;
    EXPECT_EQ(out.size(), points.size());
    const vkrot::Pose pose = spec.resolve();
    double worst = 0, largest = 0;
    for (std::size_t i = 0; i < std::min(out.size(), points.size()); ++i) {
      const glm::dvec3 want = vkrot::test::rigidExact(pose.rotation, pose.translation, points[i]);
      const double err = glm::length(out[i] - want);
      const double bound = (vkrot::bounds::kRotateEps + 0.5) * FLT_EPSILON * glm::length(points[i]) +
                           16 * DBL_EPSILON * (glm::length(want) + glm::length(pose.translation));
      EXPECT_LE(err, bound) << "point " << i << " at " << points[i].x;
      worst = std::max(worst, err);
      largest = std::max(largest, glm::length(want));
    }
    // --check measured the same errors (against the exact result, not a second float run on
    // the CPU, which agrees with the CPU backends bit for bit): up to the rounding of the exact
    // value to double here.
    EXPECT_GT(stats.checkMaxAbs, 0);
    EXPECT_NEAR(stats.checkMaxAbs, worst, 4 * DBL_EPSILON * largest);
    EXPECT_LE(stats.checkMaxBoundUse, 1.0);
    return worst;
  }
};

TEST_P(HardeningJob, AnOutlierLeavesItsNeighboursAccurate) {
  for (const double far : {1e7, 1e12}) {
    std::vector<glm::dvec3> points;
    for (int i = 0; i < 1000; ++i) {
      points.emplace_back(10 + 0.001 * i, 10 - 0.002 * i, 3 + 0.0005 * i);
    }
    points[300] = glm::dvec3(far, 1, 2);  // inside the run 256..511
    expectEveryPointWithinBound(points);
  }
}

TEST_P(HardeningJob, ARunThatJumpsFromTheOriginTo4e6IsAccurate) {
  std::vector<glm::dvec3> points;
  for (int i = 0; i < 512; ++i) {
    const double d = 0.01 * i;
    if (i % 256 < 100) {
      points.emplace_back(0.5 + d, -0.25 + d, 1 + d);
    } else {
      points.emplace_back(4e6 + d, 5e6 - d, 100 + d);
    }
  }
  // Far points keep sub-millimetre accuracy, near ones their own relative bound.
  EXPECT_LT(expectEveryPointWithinBound(points), 1e-3);
}

TEST_P(HardeningJob, AlternatingNearAndFarPoints) {
  std::vector<glm::dvec3> points;
  for (int i = 0; i < 700; ++i) {
    points.push_back(i % 2 == 0 ? glm::dvec3(1 + 1e-3 * i, 2, 3) : glm::dvec3(-4e6, 3e6 + i, 12));
  }
  EXPECT_LT(expectEveryPointWithinBound(points), 1e-3);
}

TEST_P(HardeningJob, DoubleValueBeyondFloatRangeIsTransformedInDouble) {
  std::vector<glm::dvec3> points(1000, glm::dvec3(1, 2, 3));
  points[700] = glm::dvec3(1e39, -2e39, 5);
  expectEveryPointWithinBound(points);
}

TEST_P(HardeningJob, NonFiniteResultNamesItsOwnVertex) {
  std::vector<glm::dvec3> points(1000, glm::dvec3(1, 2, 3));
  points[700] = glm::dvec3(1.7e308, 1.7e308, 0);  // 45 degrees about z: y' = 2.4e308
  RigidSpec spec;
  spec.rotation = vkrot::ref::fromAxisAngle(glm::dvec3(0, 0, 1), std::numbers::pi / 4);
  JobOptions job;
  job.transform = spec;
  try {
    run(doublePly(points), job);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::Input);
    EXPECT_THAT(e.what(), HasSubstr("in.ply: vertex 700: "));
    EXPECT_THAT(e.what(), HasSubstr("not finite"));
  }
  EXPECT_EQ(fileCount(), 1u);  // in.ply only
}

TEST_P(HardeningJob, DeskewTimesBeyondRangeNameTheTimeProperty) {
  std::vector<glm::dvec3> points(600, glm::dvec3(1, 2, 3));
  std::vector<double> times(600, 0.5);
  DeskewSpec spec;
  spec.end = vkrot::Pose::fromRotation(vkrot::ref::fromAxisAngle(glm::dvec3(0, 0, 1), 0.1));
  spec.timeProperty = "t";
  struct Case {
    const char* what;
    double time;
    std::optional<std::array<double, 2>> range;
    const char* message;
  };
  const Case cases[] = {
      {"tau beyond float", 1e308, std::array<double, 2>{0, 1}, "vertex 517: time 't' = 1e+308"},
      {"tau beyond float, negative", -1e308, std::array<double, 2>{0, 1},
       "vertex 517: time 't' = -1e+308"},
      {"a span beyond double", 1e308, std::nullopt, "the times of 't' span"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    times[517] = c.time;
    if (!c.range) times[3] = -1e308;
    spec.timeRange = c.range;
    JobOptions job;
    job.transform = spec;
    try {
      run(doublePly(points, times), job);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::Input);
      EXPECT_THAT(e.what(), HasSubstr(c.message));
      EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("coordinates too large")));
    }
    EXPECT_EQ(fileCount(), 1u);
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, HardeningJob,
                         ::testing::Values(vkrot::Backend::Cpu, vkrot::Backend::CpuFast),
                         [](const auto& info) {
                           return std::string(info.param == vkrot::Backend::Cpu ? "Cpu"
                                                                                 : "CpuFast");
                         });

}  // namespace
