// vkrot._core._transform_file: the CLI's streaming file job (vkrot::pointcloud::run) for Python,
// with the GIL released while it runs and taken back only for the progress callback. The
// user-facing vkrot.transform_file (python/vkrot/files.py) turns rotations, poses and progress
// objects into the plain values taken here. read_points / write_points: points_file_bindings.cpp.
#include <array>
#include <cmath>
#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "points_file_bindings.hpp"
#include "pointcloud/job.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/error.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference.hpp"

namespace py = pybind11;

namespace vkrot::python {
namespace {

// A pose as files.py passes it: ("quat", [x, y, z, w], [tx, ty, tz]) or
// ("matrix", 9 or 16 row-major values, [tx, ty, tz]) — the translation added to the matrix's.
struct PoseArg {
  std::string kind;
  std::vector<double> values;
  std::array<double, 3> translation{0.0, 0.0, 0.0};
};

PoseArg poseArg(const py::tuple& t, const std::string& what) {
  if (t.size() != 3) badArgument(what + ": expected (kind, values, translation)");
  PoseArg arg;
  arg.kind = t[0].cast<std::string>();
  arg.values = t[1].cast<std::vector<double>>();
  arg.translation = t[2].cast<std::array<double, 3>>();
  return arg;
}

Pose toPose(const py::tuple& tuple, const std::string& what) {
  const PoseArg arg = poseArg(tuple, what);
  Pose pose;
  if (arg.kind == "quat") {
    if (arg.values.size() != 4) badArgument(what + ": a quaternion has 4 components (x, y, z, w)");
    const auto& v = arg.values;
    const double norm2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
    if (!std::isfinite(norm2) || norm2 == 0) {
      badArgument(what + ": the quaternion is zero or not finite");
    }
    // As the CLI's --quat-xyzw: normalised in double (the same operations, so the same bits).
    pose.rotation = ref::normalize(ref::quatFromXyzw(v[0], v[1], v[2], v[3]));
  } else if (arg.kind == "matrix") {
    if (arg.values.size() != 9 && arg.values.size() != 16) {
      badArgument(what + ": a matrix is 3x3 or 4x4");
    }
    try {
      pose = Pose::fromMatrix(arg.values);
    } catch (const Error& e) {
      badArgument(what + ": " + e.what());
    }
  } else {
    badArgument(what + ": unknown pose kind '" + arg.kind + "'");
  }
  pose.translation += glm::dvec3(arg.translation[0], arg.translation[1], arg.translation[2]);
  return pose;
}

// A de-skew pose, as the CLI's --start-* / --end-* flags make it.
Pose toDeskewPose(const py::tuple& tuple, const std::string& what) {
  const Pose pose = toPose(tuple, what);
  return Pose::fromRotation(pose.rotation, pose.translation);
}

pointcloud::OutputFormat parseFormat(const std::string& name) {
  using F = pointcloud::OutputFormat;
  if (name == "same") return F::Same;
  if (name == "ascii") return F::PlyAscii;
  if (name == "binary" || name == "binary_little_endian") return F::PlyBinaryLittleEndian;
  if (name == "binary_big_endian") return F::PlyBinaryBigEndian;
  if (name == "xyz") return F::Xyz;
  badArgument("format '" + name + "' is not one of: same, ascii, binary (= binary_little_endian), "
              "binary_big_endian, xyz");
}

py::object vec3(const glm::dvec3& v) { return py::make_tuple(v.x, v.y, v.z); }

py::dict statsDict(const pointcloud::JobStats& s) {
  py::dict d;
  d["input"] = s.inputName;
  d["output"] = s.outputName;
  d["points"] = s.points;
  d["bytes_read"] = s.bytesRead;
  d["bytes_written"] = s.bytesWritten;
  d["has_normals"] = s.hasNormals;
  d["input_format"] = s.inputFormat;
  d["output_format"] = s.outputFormat;
  const auto& q = s.pose.rotation;
  d["pose_quat_xyzw"] = py::make_tuple(q.x, q.y, q.z, q.w);
  d["pose_translation"] = vec3(s.pose.translation);
  d["centroid"] = s.centroid ? vec3(*s.centroid) : py::none();
  d["time_range"] =
      s.timeRange ? py::object(py::make_tuple((*s.timeRange)[0], (*s.timeRange)[1])) : py::none();
  d["first_pass_seconds"] = s.firstPassSeconds;
  d["read_seconds"] = s.readSeconds;
  d["transform_seconds"] = s.transformSeconds;
  d["check_seconds"] = s.checkSeconds;
  d["write_seconds"] = s.writeSeconds;
  d["seconds"] = s.totalSeconds;
  d["check_max_abs"] = s.checkMaxAbs;
  d["check_max_rel"] = s.checkMaxRel;
  d["check_max_bound_use"] = s.checkMaxBoundUse;
  d["check_worst"] = s.checkWorst;
  return d;
}

// Thrown through the job when the progress callback raised (or Ctrl-C arrived): the job stops,
// removes its output, and the Python exception is raised once the GIL is back.
struct CallbackAborted {};

py::dict transformFile(Engine& engine, const std::string& src, const std::string& dst,
                       const std::optional<py::tuple>& rigid,
                       const std::optional<std::array<double, 3>>& center, bool centroid,
                       const std::optional<std::tuple<py::tuple, py::tuple, std::string,
                                                      std::optional<std::array<double, 2>>>>&
                           deskew,
                       bool check, const py::object& progress, const std::string& format) {
  pointcloud::JobOptions job;
  job.input = src;
  job.output = dst;
  job.format = parseFormat(format);
  job.check = check;
  if (deskew) {
    if (rigid || center || centroid) {
      badArgument("deskew is its own transform: do not combine it with rotation, translation "
                  "or center");
    }
    const auto& [start, end, property, range] = *deskew;
    pointcloud::DeskewSpec spec;
    spec.start = toDeskewPose(start, "deskew start_pose");
    spec.end = toDeskewPose(end, "deskew end_pose");
    if (property.empty()) badArgument("deskew needs the name of the per-point time property");
    spec.timeProperty = property;
    if (range) {
      if ((*range)[0] == (*range)[1]) badArgument("deskew time_range: T0 and T1 must differ");
      spec.timeRange = *range;
    }
    job.transform = spec;
  } else {
    pointcloud::RigidSpec spec;
    if (rigid) {
      const Pose pose = toPose(*rigid, "rotation");
      spec.rotation = pose.rotation;
      spec.translation = pose.translation;
    }
    if (centroid) {
      spec.centerAtCentroid = true;
    } else if (center) {
      spec.center = glm::dvec3((*center)[0], (*center)[1], (*center)[2]);
    }
    job.transform = spec;
  }

  // Called on this thread (the job's engine thread) about five times a second: the GIL is taken
  // only here. Ctrl-C (PyErr_CheckSignals) and an exception in the callback abort the job.
  std::optional<py::error_already_set> pending;
  job.progress = [&](const pointcloud::Progress& p) {
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!progress.is_none()) {
        progress(p.points, p.totalPoints ? py::int_(*p.totalPoints) : py::object(py::none()));
      }
    } catch (py::error_already_set& e) {
      pending.emplace(std::move(e));
      throw CallbackAborted{};
    }
  };

  pointcloud::JobStats stats;
  try {
    py::gil_scoped_release release;
    stats = pointcloud::run(engine, job);
  } catch (const CallbackAborted&) {
    if (pending) throw std::move(*pending);
    throw;
  } catch (const pointcloud::CheckFailed& e) {
    py::object cls = py::module_::import("vkrot.errors").attr("Error");
    PyErr_SetObject(cls.ptr(), cls(std::string("check failed: ") + e.what()).ptr());
    throw py::error_already_set();
  }
  return statsDict(stats);
}

}  // namespace

void bindFiles(py::module_& m) {
  m.def("_transform_file", &transformFile, py::arg("engine"), py::arg("src"), py::arg("dst"),
        py::arg("rigid"), py::arg("center"), py::arg("centroid"), py::arg("deskew"),
        py::arg("check"), py::arg("progress"), py::arg("format"),
        "Internal: vkrot.transform_file (python/vkrot/files.py) after its argument conversion.");
  bindPointFiles(m);
}

}  // namespace vkrot::python
