// vkrot.Engine and vkrot.devices(): the engine's public API (vkrot/engine.hpp) for numpy arrays.
// Every call that may take time releases the GIL. Engine.rotate's common call goes through
// rotate_fast.cpp first.
#include <chrono>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "call.hpp"
#include "docs.hpp"
#include "ops.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/reference.hpp"

namespace py = pybind11;

namespace vkrot::python {
namespace {

Backend parseBackend(const std::string& name) {
  for (Backend b : {Backend::Auto, Backend::Vulkan, Backend::CpuFast, Backend::Cpu}) {
    if (name == toString(b)) return b;
  }
  throw Error(Error::Kind::InvalidArgument,
              "backend '" + name + "' is not one of: auto, vulkan, cpu-fast, cpu");
}

py::dict deviceDict(const DeviceInfo& d) {
  py::dict out;
  out["index"] = d.index;
  out["name"] = d.name;
  out["type"] = d.type;
  out["driver"] = d.driver;
  out["api_version"] = apiVersionString(d.apiVersion);
  out["max_storage_buffer_range"] = d.maxStorageBufferRange;
  out["max_workgroup_count"] = d.maxWorkGroupCount;
  out["max_workgroup_invocations"] = d.maxWorkGroupInvocations;
  out["subgroup_size"] = d.subgroupSize;
  out["device_local_bytes"] = d.deviceLocalBytes;
  out["usable"] = d.usable;
  out["rejected"] = d.rejected;
  out["chosen"] = d.chosen;
  return out;
}

py::dict statsDict(const EngineStats& s) {
  py::dict out;
  out["calls"] = s.calls;
  out["submits"] = s.submits;
  out["calls_per_submit"] = s.callsPerSubmit;
  out["bytes_in"] = s.bytesIn;
  out["bytes_out"] = s.bytesOut;
  out["queue_waits"] = s.queueWaits;
  out["staging_bytes"] = s.stagingBytes;
  out["peak_staging_bytes"] = s.peakStagingBytes;
  return out;
}

std::string withAsync(const char* doc) { return std::string(doc) + docs::kConventions + docs::kAsync; }

// Seconds per call of engine.rotate(q, points) on n packed xyz points (`data`, or a vector of
// its own when null), looped `reps` times in C++ with nothing in between (the benchmark's
// baseline for the Python call's overhead).
double timeRotateCpp(Engine& e, glm::vec3* data, std::size_t n, std::size_t reps) {
  std::vector<glm::vec3> own;
  if (!data) {
    own.resize(n);
    for (std::size_t i = 0; i < n; ++i) own[i] = glm::vec3(float(i % 97), float(i % 89), 1.0f);
    data = own.data();
  }
  const std::span<glm::vec3> points(data, n);
  const glm::quat q = ref::quatFromXyzw(0.0f, 0.0f, 0.38268343f, 0.92387953f);
  e.rotate(q, points);  // warm-up
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t r = 0; r < reps; ++r) e.rotate(q, points);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() /
         static_cast<double>(std::max<std::size_t>(reps, 1));
}

void bindOperations(py::class_<Engine>& cls);

}  // namespace

void bindEngine(py::module_& m) {
  using namespace pybind11::literals;
  // Every docstring starts with its Python signature (pybind11's would name C++ types).
  py::options options;
  options.disable_function_signatures();
  bindFuture(m);
  m.def(
      "_time_rotate_cpp",
      [](Engine& e, std::size_t n, std::size_t reps, py::handle points) {
        glm::vec3* data = nullptr;
        if (!points.is_none()) {
          if (!isInPlacePoints(points) || py::reinterpret_borrow<py::array>(points).shape(1) != 3) {
            typeError("points", "expected float32 (N, 3) C-contiguous writeable points");
          }
          py::array a = py::reinterpret_borrow<py::array>(points);
          data = static_cast<glm::vec3*>(a.mutable_data());
          n = static_cast<std::size_t>(a.shape(0));
        }
        py::gil_scoped_release release;
        return timeRotateCpp(e, data, n, reps);
      },
      "engine"_a, "n"_a, "reps"_a, "points"_a = py::none(),
      "_time_rotate_cpp(engine, n, reps, points=None) -> float\n\nPrivate (bench/python_bench.py): "
      "seconds per Engine::rotate(q, points) call on n float32\nxyz points (the buffer of "
      "`points` when given: n is then its length), looped reps times in C++.");

  m.def(
      "devices",
      [](const std::optional<std::string>& selector) {
        std::vector<DeviceInfo> list;
        {
          py::gil_scoped_release release;
          list = listDevices(selector.value_or(""));
        }
        py::list out;
        for (const DeviceInfo& d : list) out.append(deviceDict(d));
        return out;
      },
      py::arg("selector") = py::none(),
      "devices(selector=None) -> list of dict\n\nEvery Vulkan device as a dict (index, name, type, driver, api_version, limits, usable,\n"
      "rejected, chosen); `chosen` marks the one Engine(device=selector) would use. Raises\n"
      "vkrot.NoDeviceError when there is no Vulkan driver at all.");

  py::class_<Engine> engine(m, "Engine", R"(A compute device (or the CPU fast path, or the scalar reference) running vkrot's kernels.

Engine(backend="auto", device=None, threads=0)
  backend: "auto" (a hardware GPU when there is one, else the CPU fast path), "vulkan",
           "cpu-fast" or "cpu" (the scalar reference).
  device:  a Vulkan device selector: an index into vkrot.devices() or a case-insensitive
           substring of its name ("llvmpipe"); None: $VKROT_DEVICE, else automatic.
  threads: CPU fast path threads for large calls (0: one per core).

An Engine is thread-safe: threads may share one, and every call releases the GIL (but a rotate
of at most 1024 points on a CPU backend, which takes about a microsecond).

Array operations: rotate, rotate_axis_angle, rotate_rotvec, slerp, compose, transform, deskew
(each with an *_async twin returning a vkrot.Future); see help(vkrot.Engine.rotate) for the
conventions (xyzw storage, order, in place, p' = q p q^-1) and error bounds.)");
  engine
      .def(py::init([](const std::string& backend, const std::optional<std::string>& device,
                       unsigned threads) {
             EngineOptions eo;
             eo.backend = parseBackend(backend);
             eo.device = device.value_or("");
             eo.threads = threads;
             py::gil_scoped_release release;
             return new Engine(eo);
           }),
           py::arg("backend") = "auto", py::arg("device") = py::none(), py::arg("threads") = 0,
           "__init__(backend=\"auto\", device=None, threads=0)\n\nSee help(vkrot.Engine).")
      .def_property_readonly(
          "backend", [](const Engine& e) { return std::string(toString(e.backend())); },
          "The backend in use (str): \"vulkan\", \"cpu-fast\" or \"cpu\" (\"auto\" is resolved).")
      .def("describe", &Engine::describe,
           "describe() -> str\n\nOne line for humans: the device or CPU path in use and, for backend=\"auto\", why.")
      .def("stats", [](const Engine& e) { return statsDict(e.stats()); },
           "stats() -> dict\n\nCounters since the Engine was made, as a dict: calls, submits, calls_per_submit,\n"
           "bytes_in, bytes_out, queue_waits, staging_bytes, peak_staging_bytes.")
      .def("__repr__", [](const Engine& e) { return "<vkrot.Engine " + e.describe() + ">"; });
  bindOperations(engine);
  installFastRotate(engine);
}

}  // namespace vkrot::python

namespace vkrot::python {
namespace {

Engine& engineOf(py::handle self) { return self.cast<Engine&>(); }

void bindOperations(py::class_<Engine>& cls) {
  using namespace pybind11::literals;
  const auto none = py::none();
  // --- rotate
  auto rotate = [](py::handle self, py::handle points, py::handle quat, const std::string& order,
                   py::handle out, bool copy) {
    return prepareRotate(engineOf(self), points, quat, order, out, copy);
  };
  cls.def(
      "rotate",
      [rotate](py::object self, py::handle points, py::handle quat, const std::string& order,
               py::handle out, bool copy) -> py::object {
        // The common in-place call does not come here: rotate_fast.cpp runs it.
        Call c = rotate(self, points, quat, order, out, copy);
        return runSync(c);
      },
      "points"_a, "quat"_a, py::kw_only(), "order"_a = "xyzw", "out"_a = none, "copy"_a = false,
      withAsync(docs::kRotate).c_str());
  cls.def(
      "rotate_async",
      [rotate](py::object self, py::handle points, py::handle quat, const std::string& order,
               py::handle out, bool copy) {
        return runAsync(rotate(self, points, quat, order, out, copy), self);
      },
      "points"_a, "quat"_a, py::kw_only(), "order"_a = "xyzw", "out"_a = none, "copy"_a = false,
      "rotate_async(points, quat, *, order=\"xyzw\", out=None, copy=False) -> vkrot.Future\n\nrotate() as a vkrot.Future (see help(vkrot.Engine.rotate)).");
  // --- rotate_axis_angle
  auto axisAngle = [](py::handle self, py::handle points, py::handle axis, py::handle angle,
                      py::handle out, bool copy) {
    return prepareRotateAxisAngle(engineOf(self), points, axis, angle, out, copy);
  };
  cls.def(
      "rotate_axis_angle",
      [axisAngle](py::object self, py::handle points, py::handle axis, py::handle angle,
                  py::handle out, bool copy) {
        Call c = axisAngle(self, points, axis, angle, out, copy);
        return runSync(c);
      },
      "points"_a, "axis"_a, "angle"_a = none, py::kw_only(), "out"_a = none, "copy"_a = false,
      withAsync(docs::kRotateAxisAngle).c_str());
  cls.def(
      "rotate_axis_angle_async",
      [axisAngle](py::object self, py::handle points, py::handle axis, py::handle angle,
                  py::handle out, bool copy) {
        return runAsync(axisAngle(self, points, axis, angle, out, copy), self);
      },
      "points"_a, "axis"_a, "angle"_a = none, py::kw_only(), "out"_a = none, "copy"_a = false,
      "rotate_axis_angle_async(points, axis, angle=None, *, out=None, copy=False) -> vkrot.Future\n\nrotate_axis_angle() as a vkrot.Future.");
  // --- rotate_rotvec
  auto rotvec = [](py::handle self, py::handle points, py::handle v, py::handle out, bool copy) {
    return prepareRotateRotvec(engineOf(self), points, v, out, copy);
  };
  cls.def(
      "rotate_rotvec",
      [rotvec](py::object self, py::handle points, py::handle v, py::handle out, bool copy) {
        Call c = rotvec(self, points, v, out, copy);
        return runSync(c);
      },
      "points"_a, "rotvec"_a, py::kw_only(), "out"_a = none, "copy"_a = false,
      withAsync(docs::kRotateRotvec).c_str());
  cls.def(
      "rotate_rotvec_async",
      [rotvec](py::object self, py::handle points, py::handle v, py::handle out, bool copy) {
        return runAsync(rotvec(self, points, v, out, copy), self);
      },
      "points"_a, "rotvec"_a, py::kw_only(), "out"_a = none, "copy"_a = false,
      "rotate_rotvec_async(points, rotvec, *, out=None, copy=False) -> vkrot.Future\n\nrotate_rotvec() as a vkrot.Future.");
  // --- slerp
  auto slerp = [](py::handle self, py::handle q0, py::handle q1, py::handle t,
                  const std::string& order, py::handle out, const std::string& path) {
    return prepareSlerp(engineOf(self), q0, q1, t, order, out, path);
  };
  cls.def(
      "slerp",
      [slerp](py::object self, py::handle q0, py::handle q1, py::handle t, const std::string& order,
              py::handle out, const std::string& path) {
        Call c = slerp(self, q0, q1, t, order, out, path);
        return runSync(c);
      },
      "q0"_a, "q1"_a, "t"_a, py::kw_only(), "order"_a = "xyzw", "out"_a = none,
      "path"_a = "shortest", withAsync(docs::kSlerp).c_str());
  cls.def(
      "slerp_async",
      [slerp](py::object self, py::handle q0, py::handle q1, py::handle t, const std::string& order,
              py::handle out, const std::string& path) {
        return runAsync(slerp(self, q0, q1, t, order, out, path), self);
      },
      "q0"_a, "q1"_a, "t"_a, py::kw_only(), "order"_a = "xyzw", "out"_a = none,
      "path"_a = "shortest", "slerp_async(q0, q1, t, *, order=\"xyzw\", out=None, path=\"shortest\") -> vkrot.Future\n\nslerp() as a vkrot.Future.");
  // --- compose
  auto compose = [](py::handle self, py::handle a, py::handle b, const std::string& order,
                    py::handle out) { return prepareCompose(engineOf(self), a, b, order, out); };
  cls.def(
      "compose",
      [compose](py::object self, py::handle a, py::handle b, const std::string& order,
                py::handle out) {
        Call c = compose(self, a, b, order, out);
        return runSync(c);
      },
      "a"_a, "b"_a, py::kw_only(), "order"_a = "xyzw", "out"_a = none,
      withAsync(docs::kCompose).c_str());
  cls.def(
      "compose_async",
      [compose](py::object self, py::handle a, py::handle b, const std::string& order,
                py::handle out) { return runAsync(compose(self, a, b, order, out), self); },
      "a"_a, "b"_a, py::kw_only(), "order"_a = "xyzw", "out"_a = none,
      "compose_async(a, b, *, order=\"xyzw\", out=None) -> vkrot.Future\n\ncompose() as a vkrot.Future.");
  // --- transform
  auto transform = [](py::handle self, py::handle points, py::handle pose, py::handle center,
                      const std::string& order, py::handle out, bool copy) {
    return prepareTransform(engineOf(self), points, pose, center, order, out, copy);
  };
  cls.def(
      "transform",
      [transform](py::object self, py::handle points, py::handle pose, py::handle center,
                  const std::string& order, py::handle out, bool copy) {
        Call c = transform(self, points, pose, center, order, out, copy);
        return runSync(c);
      },
      "points"_a, "pose"_a, py::kw_only(), "center"_a = none, "order"_a = "xyzw", "out"_a = none,
      "copy"_a = false, withAsync(docs::kTransform).c_str());
  cls.def(
      "transform_async",
      [transform](py::object self, py::handle points, py::handle pose, py::handle center,
                  const std::string& order, py::handle out, bool copy) {
        return runAsync(transform(self, points, pose, center, order, out, copy), self);
      },
      "points"_a, "pose"_a, py::kw_only(), "center"_a = none, "order"_a = "xyzw", "out"_a = none,
      "copy"_a = false, "transform_async(points, pose, *, center=None, order=\"xyzw\", out=None, copy=False) -> vkrot.Future\n\ntransform() as a vkrot.Future.");
  // --- deskew
  auto deskew = [](py::handle self, py::handle points, py::handle times, py::handle start,
                   py::handle end, py::handle range, bool rotateOnly, const std::string& order,
                   py::handle out, bool copy) {
    return prepareDeskew(engineOf(self), points, times, start, end, range, rotateOnly, order, out,
                         copy);
  };
  cls.def(
      "deskew",
      [deskew](py::object self, py::handle points, py::handle times, py::handle start,
               py::handle end, py::handle range, bool rotateOnly, const std::string& order,
               py::handle out, bool copy) {
        Call c = deskew(self, points, times, start, end, range, rotateOnly, order, out, copy);
        return runSync(c);
      },
      "points"_a, "times"_a, "start_pose"_a, "end_pose"_a, py::kw_only(), "time_range"_a = none,
      "rotate_only"_a = false, "order"_a = "xyzw", "out"_a = none, "copy"_a = false,
      withAsync(docs::kDeskew).c_str());
  cls.def(
      "deskew_async",
      [deskew](py::object self, py::handle points, py::handle times, py::handle start,
               py::handle end, py::handle range, bool rotateOnly, const std::string& order,
               py::handle out, bool copy) {
        return runAsync(deskew(self, points, times, start, end, range, rotateOnly, order, out, copy),
                        self);
      },
      "points"_a, "times"_a, "start_pose"_a, "end_pose"_a, py::kw_only(), "time_range"_a = none,
      "rotate_only"_a = false, "order"_a = "xyzw", "out"_a = none, "copy"_a = false,
      "deskew_async(points, times, start_pose, end_pose, *, time_range=None, rotate_only=False, order=\"xyzw\", out=None, copy=False)\n  -> vkrot.Future\n\ndeskew() as a vkrot.Future.");
}

}  // namespace
}  // namespace vkrot::python
