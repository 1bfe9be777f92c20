// The extension module vkrot._core: the engine's public API and the file jobs for Python. The
// pure-Python package (python/vkrot/__init__.py) re-exports what users call.
#include <pybind11/pybind11.h>

#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "vkrot's engine and file jobs (use the package `vkrot`, which re-exports them)";
  vkrot::python::registerErrorTranslator();
  vkrot::python::bindEngine(m);
  vkrot::python::bindFiles(m);
}
