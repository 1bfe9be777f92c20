#include "arrays.hpp"

#include <cmath>
#include <algorithm>
#include <cstring>

#include <pybind11/stl.h>

#include "vkrot/error.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::python {
namespace {

using namespace pybind11::literals;

constexpr int kAligned = py::detail::npy_api::NPY_ARRAY_ALIGNED_;

bool cContiguousAligned(const py::array& a) {
  return (a.flags() & py::array::c_style) != 0 && (a.flags() & kAligned) != 0;
}

py::object numpy() { return py::module_::import("numpy"); }

glm::dquat fromOrder(const double* c, Order order) {
  return order == Order::Xyzw ? ref::quatFromXyzw(c[0], c[1], c[2], c[3])
                              : ref::quatFromWxyz(c[0], c[1], c[2], c[3]);
}

}  // namespace

void badArgument(const std::string& message) { throw Error(Error::Kind::InvalidArgument, message); }

void invalidArgument(const std::string& name, const std::string& what) {
  throw Error(Error::Kind::InvalidArgument, name + ": " + what);
}

void typeError(const std::string& name, const std::string& what) {
  throw py::type_error(name + ": " + what);
}

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    s += std::to_string(a.shape(i));
    if (a.ndim() == 1 || i + 1 < a.ndim()) s += i + 1 < a.ndim() ? ", " : ",";
  }
  return s + ")";
}

std::string dtypeText(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

Order parseOrder(const std::string& order) {
  if (order == "xyzw") return Order::Xyzw;
  if (order == "wxyz") return Order::Wxyz;
  invalidArgument("order", "'" + order + "' is not one of: \"xyzw\" (scalar last, SciPy's), "
                           "\"wxyz\" (scalar first)");
}

py::array_t<double, py::array::c_style> realArray(py::handle obj, const std::string& name) {
  py::array a = py::isinstance<py::array>(obj) ? py::reinterpret_borrow<py::array>(obj)
                                               : py::array(numpy().attr("asarray")(obj));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    typeError(name, "dtype " + dtypeText(a) + " is not a real number type (float or integer)");
  }
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

namespace {

// Four values of a 1-D float32/float64 array (any strides) or a list/tuple of Python floats and
// ints, without numpy conversions; false for anything else (then realArray decides).
bool readFour(py::handle obj, double out[4]) {
  if (py::isinstance<py::array>(obj)) {
    py::array a = py::reinterpret_borrow<py::array>(obj);
    if (a.ndim() != 1 || a.shape(0) != 4) return false;
    const char* base = static_cast<const char*>(a.data());
    const py::ssize_t stride = a.strides(0);
    if (py::array_t<float>::check_(a)) {
      for (int i = 0; i < 4; ++i) out[i] = *reinterpret_cast<const float*>(base + i * stride);
      return true;
    }
    if (py::array_t<double>::check_(a)) {
      for (int i = 0; i < 4; ++i) out[i] = *reinterpret_cast<const double*>(base + i * stride);
      return true;
    }
    return false;
  }
  if ((!PyList_Check(obj.ptr()) && !PyTuple_Check(obj.ptr())) || PySequence_Fast_GET_SIZE(obj.ptr()) != 4) {
    return false;
  }
  for (int i = 0; i < 4; ++i) {
    PyObject* v = PySequence_Fast_GET_ITEM(obj.ptr(), i);
    if (PyFloat_CheckExact(v)) {
      out[i] = PyFloat_AS_DOUBLE(v);
    } else if (PyLong_CheckExact(v)) {
      out[i] = PyLong_AsDouble(v);
      if (out[i] == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        return false;
      }
    } else {
      return false;
    }
  }
  return true;
}

}  // namespace

bool isOneQuat(py::handle obj) {
  double c[4];
  return readFour(obj, c);
}

bool isInPlacePoints(py::handle obj) {
  if (!py::array_t<float>::check_(obj)) return false;
  py::array a = py::reinterpret_borrow<py::array>(obj);
  return a.ndim() == 2 && (a.shape(1) == 3 || a.shape(1) == 4) && cContiguousAligned(a) &&
         a.writeable();
}

glm::dquat oneQuat(py::handle obj, const std::string& name, Order order) {
  double c[4];
  if (!readFour(obj, c)) {
    auto a = realArray(obj, name);
    if (a.ndim() != 1 || a.shape(0) != 4) {
      invalidArgument(name, "a quaternion has shape (4,), got " + shapeText(a));
    }
    std::copy(a.data(), a.data() + 4, c);
  }
  const glm::dquat q = fromOrder(c, order);
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w)) {
    invalidArgument(name, "the quaternion is not finite (NaN or Inf)");
  }
  if (q.x == 0 && q.y == 0 && q.z == 0 && q.w == 0) {
    invalidArgument(name, "the zero quaternion is not a rotation");
  }
  return q;
}

QuatArg quatArg(py::handle obj, const std::string& name, Order order,
                std::optional<std::size_t> expected, bool allowUniform, bool allowMany) {
  QuatArg out;
  if (allowUniform && isOneQuat(obj)) {  // the common case, without numpy conversions
    out.one = oneQuat(obj, name, order);
    return out;
  }
  const std::string shapes = allowUniform && allowMany ? "(4,) or (N, 4)"
                             : allowUniform            ? "(4,)"
                                                       : "(N, 4)";
  // Zero copy: float32 (N, 4), C-contiguous, aligned, xyzw.
  if (allowMany && order == Order::Xyzw && py::array_t<float>::check_(obj)) {
    py::array a = py::reinterpret_borrow<py::array>(obj);
    if (a.ndim() == 2 && a.shape(1) == 4 && cContiguousAligned(a)) {
      out.uniform = false;
      out.count = static_cast<std::size_t>(a.shape(0));
      out.many = static_cast<const glm::quat*>(a.data());
      out.keep = a;
    }
  }
  if (!out.keep) {
    auto a = realArray(obj, name);
    if (allowUniform && a.ndim() == 1 && a.shape(0) == 4) {
      out.one = oneQuat(a, name, order);
      return out;
    }
    if (!allowMany || a.ndim() != 2 || a.shape(1) != 4) {
      invalidArgument(name, "quaternions have shape " + shapes + ", got " + shapeText(a));
    }
    out.uniform = false;
    out.count = static_cast<std::size_t>(a.shape(0));
    out.owned = std::make_shared<std::vector<glm::quat>>(out.count);
    const double* c = a.data();
    for (std::size_t i = 0; i < out.count; ++i) (*out.owned)[i] = glm::quat(fromOrder(c + 4 * i, order));
    out.many = out.owned->data();
  }
  if (expected && out.count != *expected) {
    invalidArgument(name, "has " + std::to_string(out.count) + " quaternions for " +
                              std::to_string(*expected) + " elements");
  }
  return out;
}

PointsArg pointsArg(py::handle obj, bool copy, const std::string& name) {
  PointsArg p;
  const bool isArray = py::isinstance<py::array>(obj);
  if (!isArray && !copy) {
    typeError(name, "expected a numpy array of shape (N, 3) or (N, 4), float32 (or (N, 3) "
                    "float64), got " + py::str(py::type::of(obj)).cast<std::string>() +
                    "; pass copy=True to convert it (a copy)");
  }
  py::array a = isArray ? py::reinterpret_borrow<py::array>(obj)
                        : py::array(numpy().attr("asarray")(obj));
  if (a.ndim() != 2 || (a.shape(1) != 3 && a.shape(1) != 4)) {
    invalidArgument(name, "points have shape (N, 3) or (N, 4), got " + shapeText(a));
  }
  const bool f32 = py::array_t<float>::check_(a);
  const bool f64 = py::array_t<double>::check_(a) && a.shape(1) == 3;
  const bool layoutOk = cContiguousAligned(a);
  if (!copy && !((f32 || f64) && layoutOk)) {
    std::string why;
    if (!f32 && !f64) {
      why = "dtype " + dtypeText(a) + " with shape " + shapeText(a) +
            " is not float32 (N, 3) | (N, 4) or float64 (N, 3)";
    } else {
      std::string strides = "(";
      for (py::ssize_t i = 0; i < a.ndim(); ++i) {
        strides += std::to_string(a.strides(i)) + (i + 1 < a.ndim() ? ", " : ")");
      }
      why = "the array is not C-contiguous and aligned (strides " + strides +
            "), so it cannot be worked on in place";
    }
    typeError(name, why + "; pass copy=True to convert it (a copy, returned)");
  }
  if (copy) {
    const char kind = a.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u') {
      typeError(name, "dtype " + dtypeText(a) + " is not a real number type (float or integer)");
    }
    const bool toDouble = a.shape(1) == 3 && kind == 'f' && a.dtype().itemsize() == 8;
    a = numpy().attr("array")(a, "dtype"_a = toDouble ? "float64" : "float32", "order"_a = "C",
                              "copy"_a = true);
    p.copied = true;
    p.isDouble = toDouble;
  } else {
    p.isDouble = !f32;
  }
  p.array = a;
  p.count = static_cast<std::size_t>(a.shape(0));
  p.stride = static_cast<std::size_t>(a.shape(1));
  return p;
}

py::array pointsOut(const PointsArg& in, py::handle out, py::handle original) {
  if (out.is_none() || (out.is(original) && !in.copied)) {
    if (!in.array.writeable()) {
      invalidArgument("points", "the array is read-only: pass out= (an array to write) or "
                                "copy=True");
    }
    return in.array;
  }
  if (!py::isinstance<py::array>(out)) {
    typeError("out", "expected a numpy array, got " + py::str(py::type::of(out)).cast<std::string>());
  }
  py::array o = py::reinterpret_borrow<py::array>(out);
  const bool dtypeOk = in.isDouble ? py::array_t<double>::check_(o) : py::array_t<float>::check_(o);
  if (!dtypeOk) {
    typeError("out", "dtype " + dtypeText(o) + " is not the points' " +
                         std::string(in.isDouble ? "float64" : "float32"));
  }
  if (!cContiguousAligned(o)) typeError("out", "the array is not C-contiguous and aligned");
  if (o.ndim() != 2 || o.shape(0) != in.array.shape(0) || o.shape(1) != in.array.shape(1)) {
    invalidArgument("out", "shape " + shapeText(o) + " is not the points' " + shapeText(in.array));
  }
  if (!o.writeable()) invalidArgument("out", "the array is read-only");
  return o;
}

py::array quatOut(py::handle out, std::size_t n, const std::string& name) {
  if (out.is_none()) {
    return py::array_t<float>({static_cast<py::ssize_t>(n), py::ssize_t(4)});
  }
  if (!py::array_t<float>::check_(out)) {
    typeError(name, "expected a float32 numpy array of shape (N, 4), got " +
                        (py::isinstance<py::array>(out)
                             ? "dtype " + dtypeText(py::reinterpret_borrow<py::array>(out))
                             : py::str(py::type::of(out)).cast<std::string>()));
  }
  py::array o = py::reinterpret_borrow<py::array>(out);
  if (!cContiguousAligned(o)) typeError(name, "the array is not C-contiguous and aligned");
  if (o.ndim() != 2 || o.shape(0) != static_cast<py::ssize_t>(n) || o.shape(1) != 4) {
    invalidArgument(name, "shape " + shapeText(o) + " is not (" + std::to_string(n) + ", 4)");
  }
  if (!o.writeable()) invalidArgument(name, "the array is read-only");
  return o;
}

std::shared_ptr<std::vector<float>> floatValues(py::handle obj, const std::string& name,
                                                std::optional<std::size_t> expected,
                                                bool broadcast) {
  auto a = realArray(obj, name);
  auto v = std::make_shared<std::vector<float>>();
  if (a.ndim() == 0 && (broadcast || !expected)) {
    v->assign(expected.value_or(1), static_cast<float>(*a.data()));
    return v;
  }
  if (a.ndim() != 1) invalidArgument(name, "expected shape (N,), got " + shapeText(a));
  const std::size_t n = static_cast<std::size_t>(a.shape(0));
  if (expected && n != *expected) {
    invalidArgument(name, "has " + std::to_string(n) + " values for " + std::to_string(*expected) +
                              " elements");
  }
  v->resize(n);
  for (std::size_t i = 0; i < n; ++i) (*v)[i] = static_cast<float>(a.data()[i]);
  return v;
}

glm::dvec3 vec3Arg(py::handle obj, const std::string& name) {
  auto a = realArray(obj, name);
  if (a.ndim() != 1 || a.shape(0) != 3) invalidArgument(name, "expected shape (3,), got " + shapeText(a));
  const glm::dvec3 v(a.data()[0], a.data()[1], a.data()[2]);
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
    invalidArgument(name, "not finite (NaN or Inf)");
  }
  return v;
}

Pose poseArg(py::handle obj, const std::string& name, Order order) {
  try {
    // A rotation object (vkrot.Rotation, SciPy's): its quaternion, scalar last.
    if (py::hasattr(obj, "as_quat") && !py::isinstance<py::array>(obj)) {
      return Pose::fromRotation(oneQuat(obj.attr("as_quat")(), name + ".as_quat()", Order::Xyzw));
    }
    if ((py::isinstance<py::tuple>(obj) || py::isinstance<py::list>(obj)) && py::len(obj) == 2) {
      py::sequence pair = py::reinterpret_borrow<py::sequence>(obj);
      const glm::dvec3 t = vec3Arg(pair[1], name + "[1] (translation)");
      py::object r = pair[0];
      if (py::hasattr(r, "as_quat") && !py::isinstance<py::array>(r)) {
        return Pose::fromRotation(oneQuat(r.attr("as_quat")(), name + "[0].as_quat()", Order::Xyzw), t);
      }
      auto R = realArray(r, name + "[0] (rotation)");
      if (R.ndim() == 1 && R.shape(0) == 4) {
        return Pose::fromRotation(oneQuat(R, name + "[0] (rotation)", order), t);
      }
      if (R.ndim() != 2 || R.shape(0) != 3 || R.shape(1) != 3) {
        invalidArgument(name + "[0] (rotation)", "expected a (3, 3) matrix or a (4,) quaternion, got " +
                                                     shapeText(R));
      }
      Pose p = Pose::fromMatrix(std::span<const double>(R.data(), 9));
      p.translation = t;
      return p;
    }
    auto m = realArray(obj, name);
    if (m.ndim() != 2 || m.shape(0) != 4 || m.shape(1) != 4) {
      invalidArgument(name, "expected a (4, 4) matrix or a pair (R, t), got shape " + shapeText(m));
    }
    return Pose::fromMatrix(std::span<const double>(m.data(), 16));
  } catch (const Error& e) {
    const std::string what = e.what();
    if (e.kind() != Error::Kind::InvalidArgument || what.rfind(name, 0) == 0) throw;
    invalidArgument(name, what);
  }
}

}  // namespace vkrot::python
