// Internal to vkrot._core: one prepared engine call (arguments checked, GIL held) that runs
// synchronously with the GIL released, or asynchronously behind a vkrot.Future that keeps every
// array it uses alive until the call has finished.
#pragma once

#include <functional>
#include <future>
#include <vector>

#include <pybind11/pybind11.h>

#include "vkrot/future.hpp"

namespace vkrot::python {

namespace py = pybind11;

// What an operation binding prepares. The functions capture no Python object (they run
// without the GIL, possibly on another thread): raw pointers into arrays held by `keep`, and
// shared_ptrs to converted copies.
struct Call {
  py::object result;             // returned to Python: the output array
  std::vector<py::object> keep;  // every array the call reads or writes
  std::function<void()> run;     // the synchronous engine call(s)
  // The engine's async twin; empty when the call needs host work after the device's (a
  // reordering, the double path): then `run` goes to a thread of its own.
  std::function<Future()> launch;
};

// Runs call.run with the GIL released; returns call.result.
py::object runSync(Call& call);
// Starts the call and returns a vkrot.Future holding `engine`, call.keep and the call's
// functions (with the converted copies they own) until the call has finished.
py::object runAsync(Call&& call, py::object engine);

// Registers the class vkrot.Future.
void bindFuture(py::module_& m);

}  // namespace vkrot::python
