// vkrot.Engine.rotate's entry point: a CPython METH_FASTCALL method that does the common call
// itself (float32 (N, 3) | (N, 4) C-contiguous points rotated in place by one (4,) quaternion)
// and hands every other call, unchanged, to the pybind11 binding (engine_bindings.cpp), which
// also raises every error. On a 64-point call the engine takes about 70 ns: pybind11's
// argument dispatch (keyword matching, std::string and bool casters, the instance lookup) cost
// several times that, so this path reads the numpy structs directly.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/reference.hpp"

namespace py = pybind11;

namespace vkrot::python {
namespace {

using py::detail::npy_api;

// Up to this many points on a CPU backend the engine call keeps the GIL (64 points take about
// 70 ns on the CPU fast path, 1024 points about a microsecond; releasing and retaking the GIL
// costs about 45 ns).
constexpr std::size_t kHoldGilPoints = 1024;

PyObject* gGeneral = nullptr;          // the pybind11 Engine.rotate: every other call
PyTypeObject* gEngineType = nullptr;   // vkrot.Engine exactly (a subclass takes the general path)
PyTypeObject* gArrayType = nullptr;    // numpy.ndarray
PyObject* gOrder = nullptr;            // interned "order", "out", "copy", "xyzw", "wxyz"
PyObject* gOut = nullptr;
PyObject* gCopy = nullptr;
PyObject* gXyzw = nullptr;
PyObject* gWxyz = nullptr;

// The Engine inside a vkrot.Engine instance made by its __init__ (pybind11's simple layout:
// one C++ type, its holder constructed); null for anything else.
Engine* engineOf(PyObject* self) {
  if (Py_TYPE(self) != gEngineType) return nullptr;
  auto* inst = reinterpret_cast<py::detail::instance*>(self);
  if (!inst->simple_layout || !inst->simple_holder_constructed) return nullptr;
  return static_cast<Engine*>(inst->simple_value_holder[0]);
}

bool nativeOrder(const py::detail::PyArrayDescr_Proxy* d) {
  constexpr char kNative = std::endian::native == std::endian::big ? '>' : '<';
  return d->byteorder == '=' || d->byteorder == '|' || d->byteorder == kNative;
}

// Float32 (N, 3) | (N, 4) points, C-contiguous, aligned, writeable, native byte order.
bool inPlacePoints(PyObject* o, void** data, std::size_t* n, std::size_t* stride) {
  if (!PyObject_TypeCheck(o, gArrayType)) return false;
  const auto* a = py::detail::array_proxy(o);
  if (a->nd != 2 || (a->dimensions[1] != 3 && a->dimensions[1] != 4)) return false;
  constexpr int kNeed = npy_api::NPY_ARRAY_C_CONTIGUOUS_ | npy_api::NPY_ARRAY_ALIGNED_ |
                        npy_api::NPY_ARRAY_WRITEABLE_;
  if ((a->flags & kNeed) != kNeed) return false;
  const auto* d = py::detail::array_descriptor_proxy(a->descr);
  if (d->type_num != npy_api::NPY_FLOAT_ || !nativeOrder(d)) return false;
  *data = a->data;
  *n = static_cast<std::size_t>(a->dimensions[0]);
  *stride = static_cast<std::size_t>(a->dimensions[1]);
  return true;
}

// Four components of a 1-D float32 / float64 numpy array of 4 (any stride) or of a list or
// tuple of 4 Python floats / ints; false for anything else (the general path converts it).
bool fourValues(PyObject* o, double c[4]) {
  if (PyObject_TypeCheck(o, gArrayType)) {
    const auto* a = py::detail::array_proxy(o);
    if (a->nd != 1 || a->dimensions[0] != 4) return false;
    const auto* d = py::detail::array_descriptor_proxy(a->descr);
    if (!nativeOrder(d)) return false;
    const char* base = a->data;
    const py::ssize_t step = a->strides[0];
    if (d->type_num == npy_api::NPY_FLOAT_) {
      for (int i = 0; i < 4; ++i) {
        float v;
        std::memcpy(&v, base + i * step, sizeof v);
        c[i] = v;
      }
      return true;
    }
    if (d->type_num == npy_api::NPY_DOUBLE_) {
      for (int i = 0; i < 4; ++i) std::memcpy(&c[i], base + i * step, sizeof(double));
      return true;
    }
    return false;
  }
  if (!PyList_CheckExact(o) && !PyTuple_CheckExact(o)) return false;
  if (PySequence_Fast_GET_SIZE(o) != 4) return false;
  for (int i = 0; i < 4; ++i) {
    PyObject* v = PySequence_Fast_GET_ITEM(o, i);
    if (PyFloat_CheckExact(v)) {
      c[i] = PyFloat_AS_DOUBLE(v);
    } else if (PyLong_CheckExact(v)) {
      c[i] = PyLong_AsDouble(v);
      if (c[i] == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        return false;
      }
    } else {
      return false;
    }
  }
  return true;
}

// The quaternion c (in xyzw or wxyz order) normalised in double and rounded to float, as the
// general path does; false for a zero or non-finite one. The last result is kept (the GIL
// guards it): a loop that applies one rotation to many clouds normalises it once.
bool unitQuat(const double c[4], bool wxyz, glm::quat* q) {
  static std::uint64_t lastIn[4] = {0, 0, 0, 0};  // bit patterns: -0 is not +0
  static bool lastWxyz = false;
  static glm::quat last{1, 0, 0, 0};
  static bool valid = false;
  const std::uint64_t bits[4] = {std::bit_cast<std::uint64_t>(c[0]), std::bit_cast<std::uint64_t>(c[1]),
                                 std::bit_cast<std::uint64_t>(c[2]), std::bit_cast<std::uint64_t>(c[3])};
  if (valid && wxyz == lastWxyz && ((bits[0] ^ lastIn[0]) | (bits[1] ^ lastIn[1]) |
                                    (bits[2] ^ lastIn[2]) | (bits[3] ^ lastIn[3])) == 0) {
    *q = last;
    return true;
  }
  const glm::dquat qd = wxyz ? ref::quatFromWxyz(c[0], c[1], c[2], c[3])
                             : ref::quatFromXyzw(c[0], c[1], c[2], c[3]);
  const double norm2 = qd.x * qd.x + qd.y * qd.y + qd.z * qd.z + qd.w * qd.w;
  if (!std::isfinite(norm2) || norm2 == 0) return false;
  last = glm::quat(ref::normalize(qd));
  std::copy(bits, bits + 4, lastIn);
  lastWxyz = wxyz;
  valid = true;
  *q = last;
  return true;
}

// The same call, to the pybind11 binding (self first).
PyObject* general(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  const Py_ssize_t total = nargs + (kwnames ? PyTuple_GET_SIZE(kwnames) : 0);
  PyObject* small[8];
  std::vector<PyObject*> large;
  PyObject** buf = small;
  if (total + 1 > 8) {
    large.resize(static_cast<std::size_t>(total + 1));
    buf = large.data();
  }
  buf[0] = self;
  std::copy(args, args + total, buf + 1);
  return PyObject_Vectorcall(gGeneral, buf, static_cast<std::size_t>(nargs + 1), kwnames);
}

// The pending C++ exception as the Python error pybind11 would raise (vkrot.Error subclasses
// through registerErrorTranslator, std exceptions as pybind11 maps them).
PyObject* raiseCurrent() {
  try {
    throw;
  } catch (py::error_already_set& e) {
    e.restore();
  } catch (...) {
    if (!py::detail::apply_exception_translators(
            py::detail::get_local_internals().registered_exception_translators) &&
        !py::detail::apply_exception_translators(
            py::detail::get_internals().registered_exception_translators)) {
      PyErr_SetString(PyExc_SystemError, "vkrot: an exception escaped the translators");
    }
  }
  return nullptr;
}

PyObject* rotate(PyObject* self, PyObject* const* args, Py_ssize_t nargsf, PyObject* kwnames) {
  const Py_ssize_t nargs = PyVectorcall_NARGS(nargsf);
  Engine* engine = engineOf(self);
  if (engine == nullptr || nargs != 2) return general(self, args, nargs, kwnames);
  PyObject* points = args[0];
  bool wxyz = false;
  if (kwnames != nullptr) {  // order="xyzw"|"wxyz", out=None|points, copy=False only
    for (Py_ssize_t k = 0; k < PyTuple_GET_SIZE(kwnames); ++k) {
      PyObject* name = PyTuple_GET_ITEM(kwnames, k);
      PyObject* value = args[nargs + k];
      bool ok = false;
      if (name == gOrder || PyUnicode_Compare(name, gOrder) == 0) {
        if (PyUnicode_CheckExact(value)) {
          if (value == gXyzw || PyUnicode_Compare(value, gXyzw) == 0) {
            ok = true;
          } else if (value == gWxyz || PyUnicode_Compare(value, gWxyz) == 0) {
            ok = wxyz = true;
          }
        }
      } else if (name == gOut || PyUnicode_Compare(name, gOut) == 0) {
        ok = value == Py_None || value == points;
      } else if (name == gCopy || PyUnicode_Compare(name, gCopy) == 0) {
        ok = value == Py_False;
      }
      if (!ok) return general(self, args, nargs, kwnames);
    }
  }
  void* data = nullptr;
  std::size_t n = 0, stride = 3;
  double c[4];
  if (!inPlacePoints(points, &data, &n, &stride) || !fourValues(args[1], c)) {
    return general(self, args, nargs, kwnames);
  }
  // Made well before the call: built next to it, its 4-byte stride store followed by the
  // 8-byte load that copies it into the argument stalled store forwarding (about 5 ns here).
  const PointSpan span = stride == 4
                             ? PointSpan(std::span<glm::vec4>(static_cast<glm::vec4*>(data), n))
                             : PointSpan(std::span<glm::vec3>(static_cast<glm::vec3*>(data), n));
  glm::quat q;
  if (!unitQuat(c, wxyz, &q)) return general(self, args, nargs, kwnames);  // it raises
  // The GIL is released for the engine call, except for a small call on a CPU backend: there
  // (under about a microsecond of work) handing the GIL over and taking it back would cost
  // more than the call, as numpy's ufuncs keep it for loops of up to 500 elements.
  const bool release = n > kHoldGilPoints || engine->backend() == Backend::Vulkan;
  std::exception_ptr failure;
  PyThreadState* state = release ? PyEval_SaveThread() : nullptr;
  try {
    engine->rotate(q, span);
  } catch (...) {
    failure = std::current_exception();
  }
  if (release) PyEval_RestoreThread(state);
  if (failure) {
    try {
      std::rethrow_exception(failure);
    } catch (...) {
      return raiseCurrent();
    }
  }
  Py_INCREF(points);
  return points;
}

PyObject* intern(const char* s) {
  PyObject* o = PyUnicode_InternFromString(s);
  if (o == nullptr) throw py::error_already_set();
  return o;
}

}  // namespace

void installFastRotate(py::handle engineClass) {
  gEngineType = reinterpret_cast<PyTypeObject*>(engineClass.ptr());
  gArrayType = npy_api::get().PyArray_Type_;
  py::object binding = engineClass.attr("rotate");
  gOrder = intern("order");
  gOut = intern("out");
  gCopy = intern("copy");
  gXyzw = intern("xyzw");
  gWxyz = intern("wxyz");
  // Both live as long as the process (a module's methods do too).
  static const std::string doc = py::str(binding.attr("__doc__")).cast<std::string>();
  static PyMethodDef def{"rotate", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(rotate)),
                         METH_FASTCALL | METH_KEYWORDS, doc.c_str()};
  gGeneral = binding.release().ptr();
  PyObject* method = PyDescr_NewMethod(gEngineType, &def);
  if (method == nullptr) throw py::error_already_set();
  engineClass.attr("rotate") = py::reinterpret_steal<py::object>(method);
}

}  // namespace vkrot::python
