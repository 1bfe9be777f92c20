// vkrot.Engine and vkrot.devices(): the engine's public API (vkrot/engine.hpp) for numpy arrays.
// Every call that may take time releases the GIL.
#include <optional>
#include <string>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "vkrot/engine.hpp"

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

}  // namespace

void bindEngine(py::module_& m) {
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
      "Every Vulkan device as a dict (index, name, type, driver, api_version, limits, usable,\n"
      "rejected, chosen); `chosen` marks the one Engine(device=selector) would use. Raises\n"
      "vkrot.NoDeviceError when there is no Vulkan driver at all.");

  py::class_<Engine>(m, "Engine", R"(A compute device (or the CPU fast path, or the scalar reference) running vkrot's kernels.

Engine(backend="auto", device=None, threads=0)
  backend: "auto" (a hardware GPU when there is one, else the CPU fast path), "vulkan",
           "cpu-fast" or "cpu" (the scalar reference).
  device:  a Vulkan device selector: an index into vkrot.devices() or a case-insensitive
           substring of its name ("llvmpipe"); None: $VKROT_DEVICE, else automatic.
  threads: CPU fast path threads for large calls (0: one per core).

An Engine is thread-safe: threads may share one, and every call releases the GIL.)")
      .def(py::init([](const std::string& backend, const std::optional<std::string>& device,
                       unsigned threads) {
             EngineOptions options;
             options.backend = parseBackend(backend);
             options.device = device.value_or("");
             options.threads = threads;
             py::gil_scoped_release release;
             return new Engine(options);
           }),
           py::arg("backend") = "auto", py::arg("device") = py::none(), py::arg("threads") = 0)
      .def_property_readonly(
          "backend", [](const Engine& e) { return std::string(toString(e.backend())); },
          "The backend in use: \"vulkan\", \"cpu-fast\" or \"cpu\" (\"auto\" is resolved).")
      .def("describe", &Engine::describe,
           "One line for humans: the device or CPU path in use and, for backend=\"auto\", why.")
      .def("__repr__", [](const Engine& e) { return "<vkrot.Engine " + e.describe() + ">"; });
}

}  // namespace vkrot::python
