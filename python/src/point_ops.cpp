// vkrot.Engine's operations on points: rotate, rotate_axis_angle, rotate_rotvec, transform,
// deskew. float32 points are worked on in place (or into out=); float64 (N, 3) points take the
// far-from-origin double path (vkrot/double_points.hpp).
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "arrays.hpp"
#include "ops.hpp"
#include "vkrot/double_points.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::python {
namespace {

// A float32 kernel on (in, out): in place when inPlace (the engine's one-span overload);
// async: the engine's *Async twin, returning its Future (else an invalid Future).
using FloatOp = std::function<Future(ConstPointSpan in, PointSpan out, bool inPlace, bool async)>;
using DoubleOp = std::function<void(std::span<const glm::dvec3> in, std::span<glm::dvec3> out)>;

ConstPointSpan constSpan(const void* p, std::size_t n, std::size_t stride) {
  if (stride == 4) return ConstPointSpan(std::span<const glm::vec4>(static_cast<const glm::vec4*>(p), n));
  return ConstPointSpan(std::span<const glm::vec3>(static_cast<const glm::vec3*>(p), n));
}

PointSpan mutableSpan(void* p, std::size_t n, std::size_t stride) {
  if (stride == 4) return PointSpan(std::span<glm::vec4>(static_cast<glm::vec4*>(p), n));
  return PointSpan(std::span<glm::vec3>(static_cast<glm::vec3*>(p), n));
}

Call pointsCall(const PointsArg& in, py::array out, FloatOp floatOp, DoubleOp doubleOp,
                std::vector<py::object> keep = {}) {
  Call c;
  c.result = out;
  c.keep = std::move(keep);
  c.keep.push_back(in.array);
  c.keep.push_back(out);
  const std::size_t n = in.count, stride = in.stride;
  const void* ip = in.array.data();
  void* op = out.mutable_data();
  const bool inPlace = ip == op;
  if (!in.isDouble) {
    c.run = [=] { floatOp(constSpan(ip, n, stride), mutableSpan(op, n, stride), inPlace, false); };
    c.launch = [=] {
      return floatOp(constSpan(ip, n, stride), mutableSpan(op, n, stride), inPlace, true);
    };
  } else {
    c.run = [=] {
      doubleOp(std::span<const glm::dvec3>(static_cast<const glm::dvec3*>(ip), n),
               std::span<glm::dvec3>(static_cast<glm::dvec3*>(op), n));
    };
  }
  return c;
}

// Rotation by `angle` about `axis` as a unit quaternion in double; a zero axis with a zero
// angle is the identity.
glm::dquat axisAngleQuat(const glm::dvec3& axis, double angle) {
  const double len = ref::safeLength(axis);
  if (len == 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return angle == 0 ? ref::quatFromWxyz(1.0, 0.0, 0.0, 0.0) : ref::quatFromWxyz(nan, nan, nan, nan);
  }
  const glm::dvec3 u = axis / len;
  const double s = std::sin(0.5 * angle);
  return ref::quatFromXyzw(s * u.x, s * u.y, s * u.z, std::cos(0.5 * angle));
}

// Per-point (axis x, y, z, angle) rows: the Rodrigues kernel (float32 points) or per-point
// quaternions (float64 points).
Call perPointAxisAngle(Engine& e, const PointsArg& in, py::array out,
                       std::shared_ptr<std::vector<glm::vec4>> aa,
                       std::shared_ptr<std::vector<glm::dvec4>> aaDouble) {
  const std::span<const glm::vec4> s(*aa);
  FloatOp f = [&e, aa, s](ConstPointSpan i, PointSpan o, bool inPlace, bool async) -> Future {
    if (async) return inPlace ? e.rotateAxisAngleAsync(s, o) : e.rotateAxisAngleAsync(s, i, o);
    inPlace ? e.rotateAxisAngle(s, o) : e.rotateAxisAngle(s, i, o);
    return {};
  };
  DoubleOp d = [&e, aaDouble](std::span<const glm::dvec3> i, std::span<glm::dvec3> o) {
    std::vector<glm::quat> q(aaDouble->size());
    for (std::size_t k = 0; k < q.size(); ++k) {
      const glm::dvec4& r = (*aaDouble)[k];
      q[k] = glm::quat(axisAngleQuat(glm::dvec3(r), r.w));
    }
    rotateDoublePoints(e, q, i, o);
  };
  return pointsCall(in, std::move(out), std::move(f), std::move(d));
}

Call uniformPose(Engine& e, const PointsArg& in, py::array out, const Pose& pose) {
  FloatOp f = [&e, pose](ConstPointSpan i, PointSpan o, bool inPlace, bool async) -> Future {
    if (async) return inPlace ? e.transformAsync(pose, o) : e.transformAsync(pose, i, o);
    inPlace ? e.transform(pose, o) : e.transform(pose, i, o);
    return {};
  };
  DoubleOp d = [&e, pose](std::span<const glm::dvec3> i, std::span<glm::dvec3> o) {
    transformDoublePoints(e, pose, i, o);
  };
  return pointsCall(in, std::move(out), std::move(f), std::move(d));
}

}  // namespace

Call prepareRotate(Engine& e, py::handle points, py::handle quat, const std::string& order,
                   py::handle out, bool copy) {
  const Order ord = parseOrder(order);
  const PointsArg in = pointsArg(points, copy);
  QuatArg q = quatArg(quat, "quat", ord, in.count);
  py::array o = pointsOut(in, out, points);
  if (q.uniform) {
    const glm::dquat qd = q.one;
    const glm::quat qf(ref::normalize(qd));
    FloatOp f = [&e, qf](ConstPointSpan i, PointSpan op, bool inPlace, bool async) -> Future {
      if (async) return inPlace ? e.rotateAsync(qf, op) : e.rotateAsync(qf, i, op);
      inPlace ? e.rotate(qf, op) : e.rotate(qf, i, op);
      return {};
    };
    DoubleOp d = [&e, qd](std::span<const glm::dvec3> i, std::span<glm::dvec3> op) {
      transformDoublePoints(e, Pose::fromRotation(qd), i, op);
    };
    return pointsCall(in, std::move(o), std::move(f), std::move(d));
  }
  const std::span<const glm::quat> qs(q.many, q.count);
  auto owned = q.owned;
  FloatOp f = [&e, qs, owned](ConstPointSpan i, PointSpan op, bool inPlace, bool async) -> Future {
    if (async) return inPlace ? e.rotateAsync(qs, op) : e.rotateAsync(qs, i, op);
    inPlace ? e.rotate(qs, op) : e.rotate(qs, i, op);
    return {};
  };
  DoubleOp d = [&e, qs, owned](std::span<const glm::dvec3> i, std::span<glm::dvec3> op) {
    rotateDoublePoints(e, qs, i, op);
  };
  std::vector<py::object> keep;
  if (q.keep) keep.push_back(q.keep);
  return pointsCall(in, std::move(o), std::move(f), std::move(d), std::move(keep));
}

Call prepareRotateAxisAngle(Engine& e, py::handle points, py::handle axis, py::handle angle,
                            py::handle out, bool copy) {
  const PointsArg in = pointsArg(points, copy);
  auto a = realArray(axis, "axis");
  py::array o = pointsOut(in, out, points);
  if (angle.is_none()) {
    if (a.ndim() != 2 || a.shape(1) != 4) {
      invalidArgument("axis", "without angle=, rows (axis x, y, z, angle) of shape (N, 4), got " +
                                  shapeText(a));
    }
    if (static_cast<std::size_t>(a.shape(0)) != in.count) {
      invalidArgument("axis", "has " + std::to_string(a.shape(0)) + " rows for " +
                                  std::to_string(in.count) + " points");
    }
    auto aa = std::make_shared<std::vector<glm::vec4>>(in.count);
    auto aad = std::make_shared<std::vector<glm::dvec4>>(in.count);
    for (std::size_t i = 0; i < in.count; ++i) {
      const double* r = a.data() + 4 * i;
      (*aad)[i] = glm::dvec4(r[0], r[1], r[2], r[3]);
      (*aa)[i] = glm::vec4((*aad)[i]);
    }
    return perPointAxisAngle(e, in, std::move(o), aa, aad);
  }
  auto g = realArray(angle, "angle");
  if (g.ndim() == 0) {
    const glm::dvec3 ax = vec3Arg(a, "axis");
    const double an = *g.data();
    if (!std::isfinite(an)) invalidArgument("angle", "not finite (NaN or Inf)");
    if (ax == glm::dvec3(0.0) && an != 0) invalidArgument("axis", "zero axis with a non-zero angle");
    FloatOp f = [&e, ax, an](ConstPointSpan i, PointSpan op, bool inPlace, bool async) -> Future {
      if (async) return inPlace ? e.rotateAxisAngleAsync(ax, an, op) : e.rotateAxisAngleAsync(ax, an, i, op);
      inPlace ? e.rotateAxisAngle(ax, an, op) : e.rotateAxisAngle(ax, an, i, op);
      return {};
    };
    const Pose pose = Pose::fromRotation(axisAngleQuat(ax, an));
    DoubleOp d = [&e, pose](std::span<const glm::dvec3> i, std::span<glm::dvec3> op) {
      transformDoublePoints(e, pose, i, op);
    };
    return pointsCall(in, std::move(o), std::move(f), std::move(d));
  }
  if (a.ndim() != 2 || a.shape(1) != 3) {
    invalidArgument("axis", "with per-point angles, axes of shape (N, 3), got " + shapeText(a));
  }
  if (g.ndim() != 1) invalidArgument("angle", "a scalar or shape (N,), got " + shapeText(g));
  if (static_cast<std::size_t>(a.shape(0)) != in.count || static_cast<std::size_t>(g.shape(0)) != in.count) {
    invalidArgument("axis", std::to_string(a.shape(0)) + " axes and " + std::to_string(g.shape(0)) +
                                " angles for " + std::to_string(in.count) + " points");
  }
  auto aa = std::make_shared<std::vector<glm::vec4>>(in.count);
  auto aad = std::make_shared<std::vector<glm::dvec4>>(in.count);
  for (std::size_t i = 0; i < in.count; ++i) {
    const double* r = a.data() + 3 * i;
    (*aad)[i] = glm::dvec4(r[0], r[1], r[2], g.data()[i]);
    (*aa)[i] = glm::vec4((*aad)[i]);
  }
  return perPointAxisAngle(e, in, std::move(o), aa, aad);
}

Call prepareRotateRotvec(Engine& e, py::handle points, py::handle rotvec, py::handle out,
                         bool copy) {
  const PointsArg in = pointsArg(points, copy);
  auto v = realArray(rotvec, "rotvec");
  py::array o = pointsOut(in, out, points);
  if (v.ndim() == 1) {
    const glm::dvec3 r = vec3Arg(v, "rotvec");
    const double angle = ref::safeLength(r);
    FloatOp f = [&e, r, angle](ConstPointSpan i, PointSpan op, bool inPlace, bool async) -> Future {
      if (async) return inPlace ? e.rotateAxisAngleAsync(r, angle, op) : e.rotateAxisAngleAsync(r, angle, i, op);
      inPlace ? e.rotateAxisAngle(r, angle, op) : e.rotateAxisAngle(r, angle, i, op);
      return {};
    };
    const Pose pose = Pose::fromRotation(axisAngleQuat(r, angle));
    DoubleOp d = [&e, pose](std::span<const glm::dvec3> i, std::span<glm::dvec3> op) {
      transformDoublePoints(e, pose, i, op);
    };
    return pointsCall(in, std::move(o), std::move(f), std::move(d));
  }
  if (v.ndim() != 2 || v.shape(1) != 3) {
    invalidArgument("rotvec", "rotation vectors have shape (3,) or (N, 3), got " + shapeText(v));
  }
  if (static_cast<std::size_t>(v.shape(0)) != in.count) {
    invalidArgument("rotvec", "has " + std::to_string(v.shape(0)) + " rows for " +
                                  std::to_string(in.count) + " points");
  }
  auto aa = std::make_shared<std::vector<glm::vec4>>(in.count);
  auto aad = std::make_shared<std::vector<glm::dvec4>>(in.count);
  for (std::size_t i = 0; i < in.count; ++i) {
    const glm::dvec3 r(v.data()[3 * i], v.data()[3 * i + 1], v.data()[3 * i + 2]);
    (*aad)[i] = glm::dvec4(r, ref::safeLength(r));
    (*aa)[i] = glm::vec4((*aad)[i]);
  }
  return perPointAxisAngle(e, in, std::move(o), aa, aad);
}

Call prepareTransform(Engine& e, py::handle points, py::handle pose, py::handle center,
                      const std::string& order, py::handle out, bool copy) {
  const Order ord = parseOrder(order);
  const PointsArg in = pointsArg(points, copy);
  Pose p = poseArg(pose, "pose", ord);
  if (!center.is_none()) {
    const glm::dvec3 c = vec3Arg(center, "center");
    p.translation += c - p.rotate(c);  // R (x - c) + c + t
  }
  py::array o = pointsOut(in, out, points);
  return uniformPose(e, in, std::move(o), p);
}

Call prepareDeskew(Engine& e, py::handle points, py::handle times, py::handle startPose,
                   py::handle endPose, py::handle timeRange, bool rotateOnly,
                   const std::string& order, py::handle out, bool copy) {
  const Order ord = parseOrder(order);
  const PointsArg in = pointsArg(points, copy);
  auto t = realArray(times, "times");
  if (t.ndim() != 1 || static_cast<std::size_t>(t.shape(0)) != in.count) {
    invalidArgument("times", "expected shape (" + std::to_string(in.count) + ",) (one per point), got " +
                                 shapeText(t));
  }
  const Pose start = poseArg(startPose, "start_pose", ord);
  const Pose end = poseArg(endPose, "end_pose", ord);
  const double* tv = t.data();
  for (std::size_t i = 0; i < in.count; ++i) {
    if (!std::isfinite(tv[i])) {
      invalidArgument("times", "element " + std::to_string(i) + " is not finite (NaN or Inf)");
    }
  }
  double t0 = 0, t1 = 1;
  if (!timeRange.is_none()) {
    auto r = realArray(timeRange, "time_range");
    if (r.ndim() != 1 || r.shape(0) != 2) invalidArgument("time_range", "expected (T0, T1), got shape " + shapeText(r));
    t0 = r.data()[0];
    t1 = r.data()[1];
  } else if (in.count > 0) {
    t0 = t1 = tv[0];
    for (std::size_t i = 0; i < in.count; ++i) {
      t0 = std::min(t0, tv[i]);
      t1 = std::max(t1, tv[i]);
    }
  }
  if (!std::isfinite(t0) || !std::isfinite(t1) || !(t1 != t0)) {
    invalidArgument(timeRange.is_none() ? "times" : "time_range",
                    "the time range [" + std::to_string(t0) + ", " + std::to_string(t1) +
                        "] is empty or not finite" +
                        (timeRange.is_none() ? " (all times equal: pass time_range=)" : ""));
  }
  // tau = (time - T0) / (T1 - T0) in double, as the CLI does, then rounded to float.
  auto tau = std::make_shared<std::vector<float>>(in.count);
  const double span = t1 - t0;
  for (std::size_t i = 0; i < in.count; ++i) {
    const double x = (tv[i] - t0) / span;
    if (!std::isfinite(static_cast<float>(x))) {
      invalidArgument("times", "element " + std::to_string(i) + " gives tau = (time - T0) / (T1 - T0) = " +
                                   std::to_string(x) + ", beyond float32 range");
    }
    (*tau)[i] = static_cast<float>(x);
  }
  py::array o = pointsOut(in, out, points);
  const std::span<const float> ts(*tau);
  FloatOp f = [&e, start, end, tau, ts, rotateOnly](ConstPointSpan i, PointSpan op, bool inPlace,
                                                    bool async) -> Future {
    if (async) {
      return inPlace ? e.transformInterpolatedAsync(start, end, ts, op, rotateOnly)
                     : e.transformInterpolatedAsync(start, end, ts, i, op, rotateOnly);
    }
    inPlace ? e.transformInterpolated(start, end, ts, op, rotateOnly)
            : e.transformInterpolated(start, end, ts, i, op, rotateOnly);
    return {};
  };
  DoubleOp d = [&e, start, end, tau, ts, rotateOnly](std::span<const glm::dvec3> i,
                                                     std::span<glm::dvec3> op) {
    if (rotateOnly) {
      Pose s = start, en = end;
      s.translation = en.translation = glm::dvec3(0.0);
      transformInterpolatedDoublePoints(e, s, en, ts, i, op);
    } else {
      transformInterpolatedDoublePoints(e, start, end, ts, i, op);
    }
  };
  return pointsCall(in, std::move(o), std::move(f), std::move(d));
}

}  // namespace vkrot::python
