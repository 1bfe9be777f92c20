// The batched conversions on the CPU (cpufast/convert.hpp): convert_rotation and quat_pair one
// element at a time, the same float formulas as the kernels; the fast path runs them over the
// thread pool, through the SIMD loops of convert_simd.cpp where one covers the format pair
// (quaternion <-> matrix, quaternion <-> Euler angles) and element by element otherwise.
#include "cpufast/convert.hpp"

#include "cpufast/convert_simd.hpp"

#include <array>

namespace vkrot::cpufast {
namespace {

std::size_t floatsOf(std::uint32_t format) {
  return format == iface::kRotMatrix ? 9 : (format == iface::kRotRotVec || format == iface::kRotEuler ? 3 : 4);
}

ref::EulerSequence sequenceOf(std::uint32_t packed) {
  ref::EulerSequence s;
  s.axes = {int(packed & 15u), int((packed >> 4) & 15u), int((packed >> 8) & 15u)};
  s.intrinsic = (packed & 4096u) != 0;
  return s;
}

constexpr float kDeg = 0.017453292519943295f;
constexpr float kRad = 57.29577951308232f;

}  // namespace

void convertElement(const iface::ConvertParams& p, const float* in, void* out, std::size_t i) {
  const float* s = in + floatsOf(p.from) * i;
  const float inScale = (p.options & iface::kConvDegreesIn) ? kDeg : 1.0f;
  const float outScale = (p.options & iface::kConvDegreesOut) ? kRad : 1.0f;
  glm::quat q;
  switch (p.from) {
    case iface::kRotQuatXyzw: q = ref::quatFromXyzw(s[0], s[1], s[2], s[3]); break;
    case iface::kRotQuatWxyz: q = ref::quatFromXyzw(s[1], s[2], s[3], s[0]); break;
    case iface::kRotMatrix: q = ref::quatFromMatrixProjected(s); break;
    case iface::kRotRotVec: q = ref::quatFromRotVec(glm::vec3(s[0], s[1], s[2])); break;
    case iface::kRotAxisAngle: q = ref::quatFromAxisAngle(glm::vec3(s[0], s[1], s[2]), s[3] * inScale); break;
    default: q = ref::quatFromEuler(sequenceOf(p.axes), glm::vec3(s[0], s[1], s[2]) * inScale); break;
  }
  if (p.to == iface::kRotGimbalFlag) {
    bool locked = false;
    (void)ref::eulerFromQuat(sequenceOf(p.axes), q, locked);
    static_cast<std::uint32_t*>(out)[i] = locked ? 1u : 0u;
    return;
  }
  float* d = static_cast<float*>(out) + floatsOf(p.to) * i;
  switch (p.to) {
    case iface::kRotQuatXyzw:
    case iface::kRotQuatWxyz: {
      if (p.options & iface::kConvInverse) {
        q = ref::inverse(q);
      } else if (p.options & iface::kConvConjugate) {
        q = ref::conjugate(q);
      } else {
        q = ref::convert_detail::normalized(q);
      }
      const std::array<float, 4> v = p.to == iface::kRotQuatXyzw ? std::array<float, 4>{q.x, q.y, q.z, q.w}
                                                                 : std::array<float, 4>{q.w, q.x, q.y, q.z};
      for (int k = 0; k < 4; ++k) d[k] = v[k];
      break;
    }
    case iface::kRotMatrix: {
      const auto m = ref::matrixRowMajor(q);
      for (int k = 0; k < 9; ++k) d[k] = m[k];
      break;
    }
    case iface::kRotRotVec: {
      const glm::vec3 r = ref::rotVecFromQuat(q);
      d[0] = r.x, d[1] = r.y, d[2] = r.z;
      break;
    }
    case iface::kRotAxisAngle: {
      const auto aa = ref::axisAngleFromQuat(q);
      d[0] = aa[0], d[1] = aa[1], d[2] = aa[2], d[3] = aa[3] * outScale;
      break;
    }
    default: {
      bool locked = false;
      const glm::vec3 e = ref::eulerFromQuat(sequenceOf(p.axes), q, locked) * outScale;
      d[0] = e.x, d[1] = e.y, d[2] = e.z;
      break;
    }
  }
}

void pairElement(std::uint32_t op, const float* a, const float* b, float* out, std::size_t i) {
  if (op == iface::kPairAngleBetween) {
    const float* x = a + 4 * i;
    const float* y = b + 4 * i;
    out[i] = ref::angleBetween(ref::quatFromXyzw(x[0], x[1], x[2], x[3]), ref::quatFromXyzw(y[0], y[1], y[2], y[3]));
    return;
  }
  const float* u = a + 3 * i;
  const float* v = b + 3 * i;
  const glm::quat q = ref::rotationBetween(glm::vec3(u[0], u[1], u[2]), glm::vec3(v[0], v[1], v[2]));
  float* d = out + 4 * i;
  d[0] = q.x, d[1] = q.y, d[2] = q.z, d[3] = q.w;
}

void convertRotations(ThreadPool& pool, const iface::ConvertParams& p, const float* in, void* out, std::size_t n) {
  if (convertRotationsSimd(pool, p, in, out, n)) return;
  forRange(pool, n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) convertElement(p, in, out, i);
  });
}

void quatPair(ThreadPool& pool, std::uint32_t op, const float* a, const float* b, float* out, std::size_t n) {
  forRange(pool, n, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) pairElement(op, a, b, out, i);
  });
}

}  // namespace vkrot::cpufast
