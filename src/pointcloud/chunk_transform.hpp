// Internal to vkrot_pointcloud: what the engine's thread does to each chunk — cut the points
// into runs with offsets in double (job.hpp, Precision), run the device on the float residuals,
// add the new offsets back in double, check every result (finite, fits its property, --check
// against its bound), round integer positions.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "io/chunk.hpp"
#include "pointcloud/job.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference_spline.hpp"
#include "vkrot/reference_trajectory.hpp"

namespace vkrot::pointcloud::detail {

using Clock = std::chrono::steady_clock;
// Seconds from t to now.
double secondsSince(Clock::time_point t);
// The shortest text that reads back as v.
std::string shortText(double v);

// One run of points [begin, end) and its offset o: the device transforms float(p - o).
struct Run {
  std::size_t begin = 0;
  std::size_t end = 0;
  glm::dvec3 offset{0.0};
};

// A trajectory's clock (TrajectorySpec): the poses' times relative to the first, and each
// point's time on that scale, checked against the trajectory's range.
struct TrajectoryClock {
  explicit TrajectoryClock(const TrajectorySpec& s);

  const TrajectorySpec& spec;
  std::vector<double> keyTimes;  // spec.times - spec.times[0]
  double shift = 0;              // spec.timeBase - spec.times[0]

  // rel[i] = shift + value[i] * timeUnit for the chunk's points, values[i] the time property;
  // Error(Input) "<input>: <where>: ..." for the first point whose time is not finite or lies
  // outside the trajectory (naming its value, its time in seconds and the range).
  void pointTimes(const std::string& inputName, const io::Chunk& chunk, std::vector<double>& values,
                  std::vector<double>& rel) const;
};

// The per-chunk work of one job, set up by run() (job.cpp) and used by the engine's thread only.
struct ChunkTransform {
  ChunkTransform(Engine& e, std::string name, const io::PointLayout& l, bool xyzInput, JobStats& st)
      : engine(e), inputName(std::move(name)), layout(l), xyz(xyzInput), stats(st) {
    for (int c = 0; c < 3; ++c) {
      float32[c] = layout.positionTypes[c] == io::ScalarType::Float32;
      if (!float32[c]) doubleData = true;
    }
    if (xyz) doubleData = false;  // decided per run, from the text (see allFloatText)
  }

  Engine& engine;
  std::string inputName;
  io::PointLayout layout;
  bool xyz = false;
  std::optional<Pose> rigid;
  // The device's rotation as an axis-angle (Rodrigues kernel) when the user gave one.
  std::optional<std::pair<glm::dvec3, double>> axisAngle;
  const DeskewSpec* deskew = nullptr;
  std::optional<PoseArc> deskewHost;  // R(tau) o + t(tau) in double
  const TrajectorySpec* trajectory = nullptr;
  std::optional<TrajectoryClock> clock;  // trajectory: the point times
  std::optional<ref::PoseTrack> track;   // trajectory: R(t) o + T(t) in double (relative times)
  // trajectory with KeyframeRotation::Spline: the spline through all the poses (relative times).
  std::optional<ref::RotationSplineSolution> spline;
  std::array<double, 2> timeRange{0, 1};
  bool check = false;
  bool roundIntegers = false;   // some of x, y, z are integers, rounded in the output
  std::unique_ptr<Engine> cpu;  // --check of de-skew: the CPU reference
  JobStats& stats;

  bool doubleData = false;  // any of x, y, z stored wider than float32
  std::array<bool, 3> float32{false, false, false};  // x, y, z stored as float32
  std::vector<glm::vec3> r, normals, reference;
  std::vector<Run> runs;
  std::vector<glm::dvec3> input;  // --check: the positions as read
  std::vector<float> tau;
  std::vector<double> times;
  std::vector<double> relTimes;  // trajectory: the point times relative to the first pose
  std::vector<std::uint32_t> order;  // trajectory: the points by time (or as they are)
  std::vector<glm::vec3> windowPoints, windowReference;
  std::vector<float> windowTimes;

  // Error(Input): "<file>: <where the point is>: <what>".
  [[noreturn]] void badPoint(const io::Chunk& chunk, std::size_t i, const std::string& what) const;

  // Whether the device's result r is finite and the output position p is finite and fits the
  // position properties (float32 ones: float(p) finite, i.e. |p| below 2^128 - 2^103, where
  // rounding reaches infinity). Branch-free, so that the loops that call it stay cheap.
  bool fits(const glm::vec3& rr, const glm::dvec3& p) const;

  // Splits the chunk's points into runs and picks each run's offset (floatOffset, doubleRunEnd).
  void chooseRuns(const std::vector<glm::dvec3>& positions);

  // process() for a trajectory: the residuals rotated by R(t) on the device (over the poses
  // around the chunk's times), R(t) o + T(t) added in double; `finite` as fits().
  void alongTrajectory(io::Chunk& chunk, bool& finite);

  // Transforms the chunk's positions (and normals) in place; Error(Input) naming the point for
  // a result that is not finite or does not fit its property; CheckFailed for --check.
  void process(io::Chunk& chunk);

  // Integer x, y, z (--round-integer-positions): each result rounded to the nearest integer
  // here, as the writer stores it; one beyond the type's range is bad data, named.
  void roundIntegerPositions(io::Chunk& chunk);

  // The values an integer type holds, as doubles.
  static std::pair<double, double> integerRange(io::ScalarType type);

  // --check, rigid: every output point against R p + t evaluated in long double from the double
  // input p and the double pose. The bound is the device's (kRotateEps + 1/2 for rounding the
  // residual to float) eps |r|, r = p - o (|r| <= |p|), plus a few double roundings of the
  // offset arithmetic.
  void compareWithExact(const io::Chunk& chunk);

  // --check, de-skew: the device's rotated residuals against the CPU reference's, within
  // boundEps FLT_EPSILON |r|.
  void compareWithReference(const io::Chunk& chunk, double boundEps);

  // Notes one point's --check figures in stats.
  void record(const io::Chunk& chunk, std::size_t i, double abs, double rel, double use);

  // A bound use beyond 1 comes from this chunk: earlier chunks passed.
  void failIfBeyond(const io::Chunk& chunk, const char* what) const;

  // Points smaller than this are compared in absolute terms (a device may flush denormals).
  static constexpr double kTinyNorm = 0x1p-100;
  std::size_t worstInChunk = 0;
};

}  // namespace vkrot::pointcloud::detail
