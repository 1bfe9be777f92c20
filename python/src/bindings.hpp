// Internal to the extension vkrot._core: what each binding file adds to the module.
#pragma once

#include <pybind11/pybind11.h>

namespace vkrot::python {

// vkrot::Error -> the vkrot.errors class of its kind (python/vkrot/errors.py); registered once.
void registerErrorTranslator();

// vkrot.Engine, vkrot.devices() and the array operations (engine_bindings.cpp).
void bindEngine(pybind11::module_& m);

// Replaces vkrot.Engine.rotate (already bound by bindEngine) with a CPython fast-call method
// that runs the common in-place call itself and passes every other one to that binding
// (rotate_fast.cpp).
void installFastRotate(pybind11::handle engineClass);

// vkrot.transform_file, read_points, write_points (file_bindings.cpp).
void bindFiles(pybind11::module_& m);

}  // namespace vkrot::python
