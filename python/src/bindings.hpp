// Internal to the extension vkrot._core: what each binding file adds to the module.
#pragma once

#include <pybind11/pybind11.h>

namespace vkrot::python {

// vkrot::Error -> the vkrot.errors class of its kind (python/vkrot/errors.py); registered once.
void registerErrorTranslator();

// vkrot.Engine, vkrot.devices() and the array operations (engine_bindings.cpp).
void bindEngine(pybind11::module_& m);

// vkrot.transform_file, read_points, write_points (file_bindings.cpp).
void bindFiles(pybind11::module_& m);

}  // namespace vkrot::python
