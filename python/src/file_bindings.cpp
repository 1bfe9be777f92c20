// vkrot.transform_file, read_points and write_points: the CLI's streaming file job and the
// PLY / XYZ readers and writers, for Python.
#include "bindings.hpp"

namespace vkrot::python {

void bindFiles(pybind11::module_& /*m*/) {}

}  // namespace vkrot::python
