// Internal to vkrot._core: turning numpy arguments into what vkrot::Engine takes, with the
// checks done while the GIL is held (shape, dtype, strides), so that the engine call itself can
// run without it. Bad dtypes and strides raise TypeError; bad shapes and values raise
// vkrot.InvalidArgumentError (a ValueError); every message names the argument.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "vkrot/engine.hpp"
#include "vkrot/pose.hpp"

namespace vkrot::python {

namespace py = pybind11;

// Error(InvalidArgument) with `message`, a whole message (vkrot.InvalidArgumentError in Python).
[[noreturn]] void badArgument(const std::string& message);
// Error(InvalidArgument) "<name>: <what>" (vkrot.InvalidArgumentError in Python).
[[noreturn]] void invalidArgument(const std::string& name, const std::string& what);
// TypeError "<name>: <what>".
[[noreturn]] void typeError(const std::string& name, const std::string& what);

// "(3, 4)", "float64", "strides (24, 8)": for messages.
std::string shapeText(const py::array& a);
std::string dtypeText(const py::array& a);

// Component order of quaternion arguments and results: "xyzw" (SciPy's, vkrot's storage) or
// "wxyz"; anything else is InvalidArgumentError naming the choices.
enum class Order { Xyzw, Wxyz };
Order parseOrder(const std::string& order);

// A real-valued numpy array of any shape from `obj` (a list, a scalar, an array of integer or
// floating dtype), converted to float64 (copied only when it is not float64 already).
// TypeError for bool, complex, object or string data.
py::array_t<double, py::array::c_style> realArray(py::handle obj, const std::string& name);

// Quaternions: one (4,) or one per element (N, 4), float32 or float64 (or anything realArray
// takes), in `order`. `many` is x, y, z, w float32 storage: the caller's memory when it is
// float32, C-contiguous and xyzw; otherwise a converted copy held in `owned`.
struct QuatArg {
  bool uniform = true;
  glm::dquat one{1, 0, 0, 0};  // uniform: as given (not normalised), in double
  const glm::quat* many = nullptr;
  std::size_t count = 0;
  std::shared_ptr<std::vector<glm::quat>> owned;
  py::object keep;  // the array `many` points into
};
// expected: the number of rows a per-element argument must have (nullopt: any);
// allowUniform / allowMany: which shapes are accepted.
QuatArg quatArg(py::handle obj, const std::string& name, Order order,
                std::optional<std::size_t> expected, bool allowUniform = true,
                bool allowMany = true);
// Whether obj is one quaternion that oneQuat reads without numpy conversions: a 1-D float32 or
// float64 array of 4, or a list/tuple of 4 Python floats or ints.
bool isOneQuat(py::handle obj);
// Whether obj is float32 (N, 3) | (N, 4) points, C-contiguous, aligned and writeable.
bool isInPlacePoints(py::handle obj);

// A (4,) quaternion in double (no normalisation), in `order`.
glm::dquat oneQuat(py::handle obj, const std::string& name, Order order);

// Points: (N, 3) / (N, 4) float32 (worked on in place) or (N, 3) float64 (the double path).
struct PointsArg {
  py::array array;  // what the engine reads: the caller's array, or a converted copy
  bool isDouble = false;
  std::size_t count = 0;
  std::size_t stride = 3;  // values per point
  bool copied = false;
  void* data() const { return const_cast<void*>(array.data()); }
};
// `points`: C-contiguous, aligned float32 (N, 3) | (N, 4) or float64 (N, 3) is used as it is;
// anything else is converted (float64 (N, 3) stays float64, the rest becomes float32) when
// `copy`, else TypeError saying what is wrong and that copy=True converts.
PointsArg pointsArg(py::handle obj, bool copy, const std::string& name = "points");

// The output of a points operation: `in.array` itself (in place) when out is None or is the
// input array, else `out`, which must have the input's shape and dtype, be C-contiguous and
// writeable. Returns the array to write (and to return to the caller).
py::array pointsOut(const PointsArg& in, py::handle out, py::handle original);

// A float32 (N, 4) C-contiguous writeable array for quaternion results: a new one when out is
// None, else `out` checked.
py::array quatOut(py::handle out, std::size_t n, const std::string& name = "out");

// Float32 values (N,) from any real array (converted; N == expected unless nullopt). A scalar
// is accepted when `broadcast` is set (`expected` copies) or nothing is expected (one value).
std::shared_ptr<std::vector<float>> floatValues(py::handle obj, const std::string& name,
                                                std::optional<std::size_t> expected,
                                                bool broadcast);

// A rigid pose: a (4, 4) row-major matrix [R t; 0 0 0 1], or a pair (R, t) with R a (3, 3)
// rotation matrix or a (4,) quaternion in `order`, t (3,). A non-rigid matrix (scale, shear,
// reflection, perspective row, non-finite) is InvalidArgumentError naming `name` and the check.
Pose poseArg(py::handle obj, const std::string& name, Order order);
// A (3,) finite vector in double.
glm::dvec3 vec3Arg(py::handle obj, const std::string& name);

}  // namespace vkrot::python
