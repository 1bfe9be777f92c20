#include "engine/cpu_backend.hpp"

namespace vkrot::engine {
namespace {

// Applies f to every point of `in`, writing `out` (same layout; w copied through for xyzw).
// Each element is read before it is written, so in == out is fine.
template <class F>
void forEachPoint(ConstPointSpan in, PointSpan out, F&& f) {
  const std::size_t stride = in.stride();
  const float* src = in.data();
  float* dst = out.data();
  for (std::size_t i = 0; i < in.size(); ++i) {
    const float* p = src + i * stride;
    float* r = dst + i * stride;
    const float w = stride == 4 ? p[3] : 0.0f;
    const glm::vec3 v = f(i, glm::vec3(p[0], p[1], p[2]));
    r[0] = v.x;
    r[1] = v.y;
    r[2] = v.z;
    if (stride == 4) r[3] = w;
  }
}

}  // namespace

void cpuRotateUnit(const glm::quat& unit, ConstPointSpan in, PointSpan out) {
  forEachPoint(in, out, [&](std::size_t, const glm::vec3& p) { return ref::rotateUnit(unit, p); });
}

void cpuRotateEach(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out) {
  forEachPoint(in, out, [&](std::size_t i, const glm::vec3& p) { return ref::rotate(q[i], p); });
}

void cpuRodrigues(const glm::vec3& k, float c, float s, float omc, ConstPointSpan in, PointSpan out) {
  forEachPoint(in, out, [&](std::size_t, const glm::vec3& p) {
    return ref::rodriguesRotate(k, c, s, omc, p);
  });
}

void cpuRodriguesEach(std::span<const glm::vec4> axisAngle, ConstPointSpan in, PointSpan out) {
  forEachPoint(in, out, [&](std::size_t i, const glm::vec3& p) {
    const glm::vec4& aa = axisAngle[i];
    return ref::rodriguesRotate(glm::vec3(aa), aa.w, p);
  });
}

void cpuTransformRigid(const glm::quat& unit, const glm::vec3& t, ConstPointSpan in,
                       PointSpan out) {
  forEachPoint(in, out, [&](std::size_t, const glm::vec3& p) {
    return ref::transformRigid(unit, t, p);
  });
}

void cpuDeskew(const ref::SlerpArc<float>& arc, const glm::vec3& t0, const glm::vec3& dt,
               std::span<const float> tau, bool rotateOnly, ConstPointSpan in, PointSpan out) {
  if (rotateOnly) {
    forEachPoint(in, out, [&](std::size_t i, const glm::vec3& p) {
      return ref::deskewRotate(arc, tau[i], p);
    });
  } else {
    forEachPoint(in, out, [&](std::size_t i, const glm::vec3& p) {
      return ref::deskewPoint(arc, t0, dt, tau[i], p);
    });
  }
}

void cpuSlerpEach(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                  std::span<const float> t, std::span<glm::quat> out, SlerpPath path) {
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = ref::slerp(q0[i], q1[i], t[i], path);
}

void cpuSlerpArc(const ref::SlerpArc<float>& arc, std::span<const float> t, std::span<glm::quat> out) {
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = ref::slerpOnArc(arc, t[i]);
}

void cpuComposeEach(std::span<const glm::quat> a, std::span<const glm::quat> b, std::span<glm::quat> out) {
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = ref::multiply(a[i], b[i]);
}

void cpuComposeRight(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out) {
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = ref::multiply(a[i], b);
}

}  // namespace vkrot::engine
