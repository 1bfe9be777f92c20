// vkrot::Error raised in Python as the vkrot.errors class of its kind, with the engine's message.
#include <exception>

#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "vkrot/error.hpp"

namespace py = pybind11;

namespace vkrot::python {
namespace {

const char* className(Error::Kind kind) {
  switch (kind) {
    case Error::Kind::InvalidArgument: return "InvalidArgumentError";
    case Error::Kind::NoDevice: return "NoDeviceError";
    case Error::Kind::Vulkan: return "VulkanError";
    case Error::Kind::Input: return "InputError";
    case Error::Kind::Io: return "IoError";
  }
  return "Error";
}

}  // namespace

void registerErrorTranslator() {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      py::object cls = py::module_::import("vkrot.errors").attr(className(e.kind()));
      py::object error = cls(e.what(), e.vkResult());
      PyErr_SetObject(cls.ptr(), error.ptr());
    }
  });
}

}  // namespace vkrot::python
