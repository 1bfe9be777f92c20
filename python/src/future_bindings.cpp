// vkrot.Future: an asynchronous engine call (Engine.*_async), holding the engine and every array
// the call uses until it has finished; waiting releases the GIL.
#include <chrono>
#include <memory>
#include <optional>

#include <pybind11/stl.h>

#include "call.hpp"

namespace vkrot::python {
namespace {

struct PyFuture {
  Future engineFuture;                  // the engine's async twin, or
  std::shared_future<void> threadFuture;  // a call run on a thread of its own
  py::object result;
  py::object engine;
  std::vector<py::object> keep;
  // The call's functions own its converted copies (shared_ptrs the engine reads or writes):
  // they too must outlive the call.
  std::function<void()> run;
  std::function<Future()> launch;

  bool ready() const {
    if (engineFuture.valid()) return engineFuture.ready();
    return threadFuture.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
  }
  // Without the GIL. nullopt: forever.
  bool waitFor(std::optional<double> seconds) const {
    if (!seconds) {
      if (engineFuture.valid()) {
        while (!engineFuture.wait_for(std::chrono::hours(1))) {
        }
      } else {
        threadFuture.wait();
      }
      return true;
    }
    const auto ns = std::chrono::nanoseconds(static_cast<long long>(std::max(0.0, *seconds) * 1e9));
    if (engineFuture.valid()) return engineFuture.wait_for(ns);
    return threadFuture.wait_for(ns) == std::future_status::ready;
  }
  // Throws the call's error (translated to its vkrot.errors class).
  void rethrow() const {
    if (engineFuture.valid()) {
      engineFuture.wait();
    } else {
      threadFuture.get();
    }
  }
  ~PyFuture() {
    // The arrays must outlive the call: wait before `keep` lets them go.
    if (!ready()) {
      py::gil_scoped_release release;
      waitFor(std::nullopt);
    }
  }
};

}  // namespace

py::object runSync(Call& call) {
  {
    py::gil_scoped_release release;
    call.run();
  }
  return call.result;
}

py::object runAsync(Call&& call, py::object engine) {
  auto f = std::make_unique<PyFuture>();
  f->result = std::move(call.result);
  f->engine = std::move(engine);
  f->keep = std::move(call.keep);
  {
    py::gil_scoped_release release;
    f->run = std::move(call.run);
    f->launch = std::move(call.launch);
    if (f->launch) {
      f->engineFuture = f->launch();
    } else {
      f->threadFuture = std::async(std::launch::async, f->run).share();
    }
  }
  return py::cast(std::move(f));
}

void bindFuture(py::module_& m) {
  py::class_<PyFuture>(m, "Future", R"(The outcome of an asynchronous Engine call (Engine.rotate_async and the other *_async methods).

It holds the engine and every array the call reads or writes until the call has finished, so
the arrays may be dropped by the caller; do not change the inputs, nor read the output, before
done() is True. Waiting releases the GIL. Dropping an unfinished Future waits for the call.)")
      .def("done", &PyFuture::ready, "done() -> bool\n\nWhether the call has finished (successfully or not).")
      .def(
          "wait",
          [](const PyFuture& f, std::optional<double> timeout) {
            py::gil_scoped_release release;
            return f.waitFor(timeout);
          },
          py::arg("timeout") = py::none(),
          "wait(timeout=None) -> bool\n\nWaits until the call has finished, at most `timeout` seconds (None: no limit). Returns\n"
          "whether it has finished. Never raises the call's error (result() does).")
      .def(
          "result",
          [](const PyFuture& f, std::optional<double> timeout) {
            bool finished = false;
            {
              py::gil_scoped_release release;
              finished = f.waitFor(timeout);
            }
            if (!finished) {
              PyErr_SetString(PyExc_TimeoutError, "the call has not finished within the timeout");
              throw py::error_already_set();
            }
            {
              py::gil_scoped_release release;
              f.rethrow();
            }
            return f.result;
          },
          py::arg("timeout") = py::none(),
          "result(timeout=None) -> numpy.ndarray\n\nWaits (at most `timeout` seconds; None: no limit) and returns the output array, or\n"
          "raises the call's error (a vkrot.Error subclass). TimeoutError when the call has not\n"
          "finished in time.")
      .def("__repr__", [](const PyFuture& f) {
        return std::string("<vkrot.Future ") + (f.ready() ? "done" : "pending") + ">";
      });
}

}  // namespace vkrot::python
