// vkrot_pointcloud: transform a point-cloud file into another, streaming it chunk by chunk through
// a vkrot::Engine. Knows files (vkrot_io) and the Engine's public API, no Vulkan handle.
//
//   vkrot::Engine engine(options);                 // whatever backend the caller chose
//   vkrot::pointcloud::JobOptions job;
//   job.input = "scan.ply"; job.output = "out.ply";
//   job.transform = vkrot::pointcloud::RigidSpec{.rotation = q, .translation = t};
//   auto stats = vkrot::pointcloud::run(engine, job);
//
// What changes: vertex positions x, y, z (any scalar type) and, when the vertices have them,
// normals nx, ny, nz (rotated only, never translated or renormalised). Every other element,
// property, comment and face passes through unchanged (byte for byte when the output encoding is
// the input's).
//
// Precision: positions are doubles on the host. The points of a chunk are cut into runs of at
// most 256, each with an offset o in double; the device transforms r = float(p - o) with
// Pose::offsetFor(o), and the host adds the new offset R o + t in double. Float data: runs of
// 256, o the centre of the run's bounding box when it lies farther from the origin than twice
// the box's half-diagonal, else 0. Double data: a run is cut where the data jump, so that its
// half-diagonal stays within half the smallest |p| of the run (an outlier, or a far point among
// near ones, gets a run of its own). Every point thus has |p - o| <= |p| (double data:
// <= |p| / 2), and its error is at most (8 + 1/2) FLT_EPSILON |p - o| plus a few double
// roundings, whatever the data's layout: map coordinates near 4e6 m keep sub-millimetre
// accuracy. De-skew: the device applies the per-point
// interpolated rotation to r; the host adds R(tau) o + t(tau) in double per point (R(tau) o
// evaluated exactly as a rotation about the slerp's fixed axis), so far-from-origin data are as
// accurate as for a rigid pose (the device's slerp error, 8e-7 |r|, applies to r only).
//
// Memory: a reader thread, the calling thread (the only one to use the Engine) and a writer
// thread pass at most three chunks between them, so peak memory is a few chunks whatever the
// file size. Errors are vkrot::Error: Kind::Input for bad data (the message names the file and
// the line or byte offset, or the point), Kind::InvalidArgument for a bad job (exit code 2 in
// the tool), Kind::Io for OS errors. An input of no bytes is an empty point list (an empty
// output, or a PLY of zero vertices when the output is PLY), except that an empty input named
// *.ply is Error(Input) ("empty file"). On an error no output file remains and a pre-existing
// target is untouched; standard output may have received part of the data (the message says so).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "io/format_writer.hpp"
#include "vkrot/bounds.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/pose.hpp"

namespace vkrot::pointcloud {

// Output file formats (io::OutputFormat): Same, PlyAscii, PlyBinaryLittleEndian,
// PlyBinaryBigEndian, Xyz.
using OutputFormat = io::OutputFormat;

// A rotation given as an axis (any non-zero length) and an angle in radians.
struct AxisAngle {
  glm::dvec3 axis{0.0, 0.0, 1.0};
  double angle = 0;
};

// One rigid transform: p' = R (p - c) + c + t, with c the centre (origin by default, or the
// centroid of the input's points), then inverted as a whole when `inverse` is set.
struct RigidSpec {
  // The rotation, given once: a quaternion (any non-zero length; the device runs the q p q^-1
  // kernel) or an axis-angle (the Rodrigues kernel, Engine::rotateAxisAngle).
  std::variant<glm::dquat, AxisAngle> rotation = ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0);
  glm::dvec3 translation = glm::dvec3(0.0);
  std::optional<glm::dvec3> center;
  bool centerAtCentroid = false;  // needs a first pass: regular input files only
  bool inverse = false;

  // The rotation as a quaternion (ref::fromAxisAngle for an axis-angle).
  glm::dquat quaternion() const;
  // The pose, given the input's centroid (used only with centerAtCentroid).
  Pose resolve(const glm::dvec3& centroid = glm::dvec3(0.0)) const;
};

// Per-point pose interpolation (LiDAR de-skew): point i gets interpolate(start, end, tau_i), with
// tau_i = (time_i - t0) / (t1 - t0) in double, then rounded to float for the device.
struct DeskewSpec {
  Pose start;
  Pose end;
  std::string timeProperty;  // a scalar vertex property (PLY) or a named column (XYZ header)
  // [t0, t1]; nullopt: the min and max of the time property (a first pass: regular files only).
  std::optional<std::array<double, 2>> timeRange;
};

// De-skew along a trajectory of K >= 2 poses (vkrot rotate --trajectory, a TUM file): each point
// gets the pose at its own time, between the two poses around it (segment s: the largest with
// t_s < t, else the first), the rotation slerped on the shortest path and the translation linear
// in time, as Engine::transformInterpolated's keyframe form. A point's time in seconds is
//   time = timeBase + value * timeUnit,
// value its timeProperty as read (exactly, as double: uint32 nanoseconds, float64 seconds, ...).
// A point whose time is outside [times.front(), times.back()] is Error(Input) naming the point,
// its time and the trajectory's range. Precision: times are taken relative to the first pose in
// double (timeBase - times[0] first, so absolute float64 seconds near 1.7e9 lose nothing), and
// each chunk's device call gets the poses around its points with a time origin at the first of
// them, so the float offsets the device sees stay short. Far-from-origin points as for a rigid
// pose: the device rotates r = p - o by R(t), the host adds R(t) o + T(t) in double
// (ref::PoseTrack).
struct TrajectorySpec {
  std::vector<double> times;  // the poses' times in seconds, strictly increasing, finite
  std::vector<Pose> poses;    // one per time
  std::string name;           // where the poses came from, for messages (the TUM file's name)
  std::string timeProperty;   // a scalar vertex property (PLY) or a named column (XYZ header)
  double timeUnit = 1.0;      // seconds per unit of the property (1: seconds, 1e-9: nanoseconds)
  double timeBase = 0.0;      // seconds added to every scaled value
  // R(t): the keyframe slerp, or the cubic rotation spline through all the poses (the
  // translation is linear in time either way).
  KeyframeRotation rotation = KeyframeRotation::Slerp;
};

// What a progress callback sees, about five times a second and once at the end (done, before
// the output is committed: a callback that throws stops the job and leaves no output).
struct Progress {
  std::uint64_t points = 0;
  std::optional<std::uint64_t> totalPoints;  // PLY: the vertex count
  std::uint64_t bytesRead = 0;
  std::optional<std::uint64_t> totalBytes;  // a regular input file
  double seconds = 0;
  bool done = false;
};

struct JobOptions {
  std::string input;   // path, or empty / "-" for standard input
  std::string output;  // path, or empty / "-" for standard output
  OutputFormat format = OutputFormat::Same;
  std::variant<RigidSpec, DeskewSpec, TrajectorySpec> transform;
  // Points per chunk (also records per chunk of other elements). Small values exercise chunk
  // boundaries; the default keeps a chunk near 25 MB.
  std::size_t chunkPoints = std::size_t{1} << 16;
  // Measure every point's error against its documented bound and fail beyond it (JobStats).
  bool check = false;
  // Accept integer x, y, z (PLY char ... uint) when the output keeps their types: each result is
  // rounded to the nearest integer (JobStats::integerRoundingMax). Without it such a file is
  // Error(Input); a result beyond its integer type's range is Error(Input) either way.
  bool roundIntegerPositions = false;
  std::function<void(const Progress&)> progress;
  // Called with each warning about the input (io::PointReader::warnings: a PLY header line of an
  // old exporter kept as a comment) before any point is read.
  std::function<void(const std::string&)> warning;
};

struct JobStats {
  std::string inputName;
  std::string outputName;
  std::uint64_t points = 0;
  std::uint64_t bytesRead = 0;
  std::uint64_t bytesWritten = 0;
  bool hasNormals = false;
  std::string inputFormat;   // "ply binary_little_endian", "xyz", ...
  std::string outputFormat;
  Pose pose;                 // the rigid pose applied (RigidSpec)
  std::optional<glm::dvec3> centroid;
  std::optional<std::array<double, 2>> timeRange;  // de-skew: T0, T1; trajectory: the points' times (s)
  double firstPassSeconds = 0;
  double readSeconds = 0;       // reader thread busy
  double transformSeconds = 0;  // engine and host arithmetic
  double checkSeconds = 0;
  double writeSeconds = 0;      // writer thread busy
  double totalSeconds = 0;
  // --check: rigid transforms compare every output point with R p + t in long double (from the
  // double input and pose); de-skew (two poses or a trajectory) compares the device's rotated
  // residuals with the CPU reference's. The largest difference, absolute and in FLT_EPSILON * |p|, the largest
  // fraction of the point's own bound (> 1 fails), and the index of the worst point.
  double checkMaxAbs = 0;
  double checkMaxRel = 0;
  double checkMaxBoundUse = 0;
  std::uint64_t checkWorst = 0;
  // Integer positions (JobOptions::roundIntegerPositions): the largest |rounded - exact value|
  // and the index of its point.
  bool integerPositions = false;
  double integerRoundingMax = 0;
  std::uint64_t integerRoundingWorst = 0;
};

// The bound --check asserts for de-skew, in FLT_EPSILON |r|: the device part is
// transformInterpolated's rotateOnly form, each of the two results within
// (kDeskewRotation + kRotateEps FLT_EPSILON) |r| of the exact rotation (vkrot/bounds.hpp).
inline constexpr double kDeskewCheckBoundEps =
    bounds::kRotateEps + bounds::kDeskewRotation / bounds::kEps;

// The bound --check asserts for de-skew along a trajectory, in FLT_EPSILON |r|: the device's and
// the CPU reference's rotateOnly results are each within (2 kDeskewRotation + kRotateEps eps) |r|
// of the exact rotation (engine.hpp, the keyframe form), so they differ by at most twice that.
inline constexpr double kTrajectoryCheckBoundEps =
    2 * (bounds::kRotateEps + 2 * bounds::kDeskewRotation / bounds::kEps);
// The same with KeyframeRotation::Spline: each result within (kDeskewSplineRotation + kRotateEps
// eps) |r| of the exact spline rotation.
inline constexpr double kTrajectorySplineCheckBoundEps =
    2 * (bounds::kRotateEps + bounds::kDeskewSplineRotation / bounds::kEps);

// --check found a result beyond its documented bound; nothing was committed.
class CheckFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs the job. Throws vkrot::Error as described above, CheckFailed for --check.
JobStats run(Engine& engine, const JobOptions& options);

}  // namespace vkrot::pointcloud
