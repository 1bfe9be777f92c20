// Internal to the extension vkrot._core: read_points and write_points (points_file_bindings.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace vkrot::python {

// vkrot._core.read_points and _write_points: whole PLY / XYZ files to and from numpy arrays.
void bindPointFiles(pybind11::module_& m);

}  // namespace vkrot::python
