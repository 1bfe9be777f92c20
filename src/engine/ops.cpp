// The operations of vkrot::Engine as Dispatches: arguments validated (Error(InvalidArgument)
// naming the call and the argument), uniforms prepared in double (uniforms.hpp), arrays bound.
#include "engine/ops.hpp"

#include <string>

#include "engine/reject.hpp"
#include "engine/uniforms.hpp"

namespace vkrot::engine {
namespace {

using gpu::Dispatch;
using gpu::KernelId;

using engine::reject;

void requireSameSize(const char* call, const char* a, std::size_t na, const char* b,
                     std::size_t nb) {
  if (na != nb) {
    reject(std::string(call) + ": " + a + " has " + std::to_string(na) + " elements but " + b +
           " has " + std::to_string(nb));
  }
}

// Two arrays may be the very same memory (in place) or disjoint; a partial overlap would make
// the result depend on the order elements are processed in.
void requireNoPartialOverlap(const char* call, const char* a, const void* pa, std::size_t bytesA,
                             const char* b, const void* pb, std::size_t bytesB) {
  if (bytesA == 0 || bytesB == 0 || pa == pb) return;
  const auto* x = static_cast<const std::byte*>(pa);
  const auto* y = static_cast<const std::byte*>(pb);
  if (x < y + bytesB && y < x + bytesA) {
    reject(std::string(call) + ": " + a + " and " + b +
           " overlap partially; pass the same array for in-place work, or disjoint arrays");
  }
}

void requireDisjoint(const char* call, const char* a, const void* pa, std::size_t bytesA,
                     const char* b, const void* pb, std::size_t bytesB) {
  if (bytesA == 0 || bytesB == 0) return;
  requireNoPartialOverlap(call, a, pa, bytesA, b, pb, bytesB);
  if (pa == pb) reject(std::string(call) + ": " + a + " and " + b + " must not be the same array");
}

void checkPoints(const char* call, ConstPointSpan in, PointSpan out) {
  if (in.stride() != out.stride()) {
    reject(std::string(call) + ": input and output points have different layouts (" +
           (in.stride() == 3 ? "vec3" : "vec4") + " vs " + (out.stride() == 3 ? "vec3" : "vec4") + ")");
  }
  requireSameSize(call, "the input", in.size(), "the output", out.size());
  requireNoPartialOverlap(call, "the input", in.data(), in.size() * in.stride() * 4, "the output",
                          out.data(), out.size() * out.stride() * 4);
}

template <class T>
std::size_t bytesOf(std::span<T> s) {
  return s.size_bytes();
}

Dispatch pointDispatch(KernelId kernel, ConstPointSpan in, PointSpan out) {
  Dispatch d;
  d.kernel = kernel;
  d.pointStride = in.stride();
  d.count = in.size();
  d.arrays[iface::kBindingOut] = {nullptr, out.data(), in.stride() * 4u};
  d.arrays[iface::kBindingIn0] = {in.data(), nullptr, in.stride() * 4u};
  return d;
}

iface::vec4 toVec4(const glm::quat& q) { return {q.x, q.y, q.z, q.w}; }
iface::vec3 toVec3(const glm::vec3& v) { return {v.x, v.y, v.z}; }
iface::SlerpArcParams arcParams(const ref::SlerpArc<float>& arc) {
  return {toVec4(arc.a), toVec4(arc.b), arc.omega, arc.sincOmega, 0.0f, 0.0f};
}

}  // namespace

Dispatch rotateOp(const glm::quat& q, ConstPointSpan in, PointSpan out) {
  checkPoints("rotate", in, out);
  const glm::quat unit = engine::unitQuaternion(q, "rotate: the quaternion");
  Dispatch d = pointDispatch(KernelId::RotateQuat, in, out);
  gpu::setParams<KernelId::RotateQuat>(d.push, {toVec4(unit)});
  return d;
}

Dispatch transformOp(const Pose& pose, ConstPointSpan in, PointSpan out) {
  checkPoints("transform", in, out);
  const auto r = engine::rigidParams(pose, "transform: the pose's");
  // A pure rotation: the rotate kernel, the same formula without the + 0 (which only turned
  // -0 into +0), and on lavapipe its device-tuned form.
  if (r.t == glm::vec3(0.0f)) {
    Dispatch d = pointDispatch(KernelId::RotateQuat, in, out);
    gpu::setParams<KernelId::RotateQuat>(d.push, {toVec4(r.q)});
    return d;
  }
  Dispatch d = pointDispatch(KernelId::TransformRigid, in, out);
  gpu::setParams<KernelId::TransformRigid>(d.push, {toVec4(r.q), toVec3(r.t), 0.0f});
  return d;
}

Dispatch deskewOp(const Pose& start, const Pose& end, std::span<const float> tau,
                  ConstPointSpan in, PointSpan out, bool rotateOnly) {
  constexpr const char* kCall = "transformInterpolated";
  checkPoints(kCall, in, out);
  requireSameSize(kCall, "tau", tau.size(), "the points", in.size());
  requireDisjoint(kCall, "tau", tau.data(), bytesOf(tau), "the output", out.data(),
                  out.size() * out.stride() * 4);
  const auto k = engine::deskewParams(start, end, kCall);
  Dispatch d = pointDispatch(KernelId::Deskew, in, out);
  gpu::setParams<KernelId::Deskew>(d.push, {arcParams(k.arc), toVec3(k.t0), 0.0f, toVec3(k.dt), 0.0f});
  d.push.head.flags = rotateOnly ? iface::kFlagRotateOnly : 0u;
  d.arrays[iface::kBindingIn1] = {tau.data(), nullptr, sizeof(float)};
  return d;
}

Dispatch rotateEachOp(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out) {
  checkPoints("rotate", in, out);
  requireSameSize("rotate", "the quaternions", q.size(), "the points", in.size());
  requireDisjoint("rotate", "the quaternions", q.data(), bytesOf(q), "the output", out.data(),
                  out.size() * out.stride() * 4);
  Dispatch d = pointDispatch(KernelId::RotateQuatEach, in, out);
  d.arrays[iface::kBindingIn1] = {q.data(), nullptr, sizeof(glm::quat)};
  return d;
}

Dispatch rodriguesOp(const glm::dvec3& axis, double angle, ConstPointSpan in, PointSpan out) {
  checkPoints("rotateAxisAngle", in, out);
  const auto r = engine::rodriguesParams(axis, angle, "rotateAxisAngle: the");
  Dispatch d = pointDispatch(KernelId::RotateAxisAngle, in, out);
  gpu::setParams<KernelId::RotateAxisAngle>(d.push, {toVec3(r.k), r.c, r.s, r.omc, 0.0f, 0.0f});
  return d;
}

Dispatch rodriguesEachOp(std::span<const glm::vec4> axisAngle, ConstPointSpan in, PointSpan out) {
  checkPoints("rotateAxisAngle", in, out);
  requireSameSize("rotateAxisAngle", "the axis-angles", axisAngle.size(), "the points", in.size());
  requireDisjoint("rotateAxisAngle", "the axis-angles", axisAngle.data(), bytesOf(axisAngle),
                  "the output", out.data(), out.size() * out.stride() * 4);
  Dispatch d = pointDispatch(KernelId::RotateAxisAngleEach, in, out);
  d.arrays[iface::kBindingIn1] = {axisAngle.data(), nullptr, sizeof(glm::vec4)};
  return d;
}

Dispatch slerpEachOp(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                     std::span<const float> t, std::span<glm::quat> out, SlerpPath path) {
  requireSameSize("slerp", "q0", q0.size(), "q1", q1.size());
  requireSameSize("slerp", "q0", q0.size(), "t", t.size());
  requireSameSize("slerp", "q0", q0.size(), "the output", out.size());
  requireNoPartialOverlap("slerp", "q0", q0.data(), bytesOf(q0), "the output", out.data(), bytesOf(out));
  requireNoPartialOverlap("slerp", "q1", q1.data(), bytesOf(q1), "the output", out.data(), bytesOf(out));
  requireDisjoint("slerp", "t", t.data(), bytesOf(t), "the output", out.data(), bytesOf(out));
  Dispatch d;
  d.kernel = KernelId::SlerpEach;
  d.count = q0.size();
  d.push.head.flags = path == SlerpPath::Shortest ? iface::kFlagSlerpShortest : 0u;
  d.arrays[iface::kBindingOut] = {nullptr, out.data(), sizeof(glm::quat)};
  d.arrays[iface::kBindingIn0] = {q0.data(), nullptr, sizeof(glm::quat)};
  d.arrays[iface::kBindingIn1] = {q1.data(), nullptr, sizeof(glm::quat)};
  d.arrays[iface::kBindingIn2] = {t.data(), nullptr, sizeof(float)};
  return d;
}

Dispatch slerpArcOp(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
                    std::span<glm::quat> out, SlerpPath path) {
  requireSameSize("slerp", "t", t.size(), "the output", out.size());
  requireDisjoint("slerp", "t", t.data(), bytesOf(t), "the output", out.data(), bytesOf(out));
  const auto arc = engine::slerpArc(q0, q1, path, "slerp:");
  Dispatch d;
  d.kernel = KernelId::SlerpArc;
  d.count = t.size();
  gpu::setParams<KernelId::SlerpArc>(d.push, arcParams(arc));
  d.arrays[iface::kBindingOut] = {nullptr, out.data(), sizeof(glm::quat)};
  d.arrays[iface::kBindingIn0] = {t.data(), nullptr, sizeof(float)};
  return d;
}

Dispatch composeEachOp(std::span<const glm::quat> a, std::span<const glm::quat> b,
                       std::span<glm::quat> out) {
  requireSameSize("compose", "a", a.size(), "b", b.size());
  requireSameSize("compose", "a", a.size(), "the output", out.size());
  requireNoPartialOverlap("compose", "a", a.data(), bytesOf(a), "the output", out.data(), bytesOf(out));
  requireNoPartialOverlap("compose", "b", b.data(), bytesOf(b), "the output", out.data(), bytesOf(out));
  Dispatch d;
  d.kernel = KernelId::ComposeEach;
  d.count = a.size();
  d.arrays[iface::kBindingOut] = {nullptr, out.data(), sizeof(glm::quat)};
  d.arrays[iface::kBindingIn0] = {a.data(), nullptr, sizeof(glm::quat)};
  d.arrays[iface::kBindingIn1] = {b.data(), nullptr, sizeof(glm::quat)};
  return d;
}

Dispatch composeRightOp(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out) {
  requireSameSize("compose", "a", a.size(), "the output", out.size());
  requireNoPartialOverlap("compose", "a", a.data(), bytesOf(a), "the output", out.data(), bytesOf(out));
  // Validated like a rotation, but used as given: the product keeps |a||b|.
  (void)engine::unitQuaternion(b, "compose: the right-hand quaternion b");
  Dispatch d;
  d.kernel = KernelId::ComposeRight;
  d.count = a.size();
  gpu::setParams<KernelId::ComposeRight>(d.push, {toVec4(b)});
  d.arrays[iface::kBindingOut] = {nullptr, out.data(), sizeof(glm::quat)};
  d.arrays[iface::kBindingIn0] = {a.data(), nullptr, sizeof(glm::quat)};
  return d;
}

}  // namespace vkrot::engine
