// The kernel cases the kernel suites share (tests/kernels_test.cpp, tests/kernels_quat_test.cpp,
// tests/cpufast_test.cpp): each point kernel with its inputs and its long-double exact result,
// batches of slerp inputs, random quaternions, and bit-for-bit comparison.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "support/checks.hpp"
#include "support/double_reference.hpp"
#include "support/random_data.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {

inline constexpr std::size_t kBatch = std::size_t(1) << 20;  // elements per random batch

// Equal bits, or both NaN (a NaN's sign and payload are not specified).
inline bool sameFloat(float a, float b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}
template <class T>
std::size_t countDifferent(const std::vector<T>& a, const std::vector<T>& b) {
  static_assert(sizeof(T) % sizeof(float) == 0);
  std::size_t diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto* x = reinterpret_cast<const float*>(&a[i]);
    const auto* y = reinterpret_cast<const float*>(&b[i]);
    bool same = true;
    for (std::size_t k = 0; k < sizeof(T) / sizeof(float); ++k)
      same = same && sameFloat(x[k], y[k]);
    diff += !same;
  }
  return diff;
}

enum class PointKernel { RotateUnit, RotateEach, Rodrigues, RodriguesEach };
inline constexpr PointKernel kPointKernels[] = {PointKernel::RotateUnit, PointKernel::RotateEach,
                                     PointKernel::Rodrigues, PointKernel::RodriguesEach};

inline const char* name(PointKernel k) {
  switch (k) {
    case PointKernel::RotateUnit: return "rotate_quat";
    case PointKernel::RotateEach: return "rotate_quat_each";
    case PointKernel::Rodrigues: return "rotate_axis_angle";
    case PointKernel::RodriguesEach: return "rotate_axis_angle_each";
  }
  return "?";
}

template <class P>
std::string layoutName() {
  return sizeof(P) == 12 ? "PackedXyz" : "Xyzw";
}

// One point kernel with its inputs: the points and whatever parameters the kernel takes.
template <class P>
struct PointCase {
  PointKernel kernel = PointKernel::RotateUnit;
  std::vector<P> in;
  glm::quat rot{1, 0, 0, 0};    // RotateUnit (not unit length: rotation by rot/|rot|)
  std::vector<glm::quat> rots;  // RotateEach
  glm::dvec3 axis{0, 0, 1};     // Rodrigues
  double angle = 0;
  std::vector<glm::vec4> aa;  // RodriguesEach

  // The reference's float formulas give these kernels' very bits (see src/cpufast/cpufast.hpp);
  // RodriguesEach has its own sin and cos.
  bool bitExact() const { return kernel != PointKernel::RodriguesEach; }

  // Elements [offset, offset + src.size()) into dst; in place when src and dst are the same.
  void run(Engine& e, std::size_t offset, std::span<const P> src, std::span<P> dst) const {
    const std::size_t n = src.size();
    const bool inPlace =
        static_cast<const void*>(src.data()) == static_cast<const void*>(dst.data());
    const ConstPointSpan cin(src);
    const PointSpan out(dst);
    switch (kernel) {
      case PointKernel::RotateUnit: inPlace ? e.rotate(rot, out) : e.rotate(rot, cin, out); break;
      case PointKernel::RotateEach: {
        const auto r = std::span<const glm::quat>(rots).subspan(offset, n);
        inPlace ? e.rotate(r, out) : e.rotate(r, cin, out);
        break;
      }
      case PointKernel::Rodrigues:
        inPlace ? e.rotateAxisAngle(axis, angle, out) : e.rotateAxisAngle(axis, angle, cin, out);
        break;
      case PointKernel::RodriguesEach: {
        const auto a = std::span<const glm::vec4>(aa).subspan(offset, n);
        inPlace ? e.rotateAxisAngle(a, out) : e.rotateAxisAngle(a, cin, out);
        break;
      }
    }
  }
  std::vector<P> run(Engine& e) const {
    std::vector<P> out(in.size());
    run(e, 0, in, out);
    return out;
  }

  glm::dvec3 exact(std::size_t i) const {
    const glm::vec3 p = glm::vec3(xyz(in[i]));
    switch (kernel) {
      case PointKernel::RotateUnit: return rotateExact(rot, p);
      case PointKernel::RotateEach: return rotateExact(rots[i], p);
      case PointKernel::Rodrigues:
        return glm::length(axis) == 0 ? glm::dvec3(p) : rodriguesExact(axis, angle, p);
      case PointKernel::RodriguesEach: {
        const glm::dvec3 ax(aa[i].x, aa[i].y, aa[i].z);
        if (ax == glm::dvec3(0) && aa[i].w == 0) return glm::dvec3(p);
        return rodriguesExact(ax, aa[i].w, p);
      }
    }
    return {};
  }
};

// Random points (|p| log-uniform in [1e-3, 1e3]) and random parameters, including extreme
// norms (the rescaling path of quat_safe_scale) and tiny angles.
template <class P>
PointCase<P> randomPointCase(PointKernel kernel, std::size_t n, std::uint64_t seed) {
  RandomData rnd(seed);
  PointCase<P> c;
  c.kernel = kernel;
  c.in = randomPoints<P>(rnd, n);
  c.rot = rnd.quat(0.1, 10);
  c.axis = rnd.direction() * 3.7;
  c.angle = rnd.uniform(-2 * std::numbers::pi, 2 * std::numbers::pi);
  if (kernel == PointKernel::RotateEach) {
    c.rots.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      c.rots[i] = i % 97 == 5   ? rnd.quat(1e-25, 1e-16)
                  : i % 97 == 6 ? rnd.quat(1e16, 1e25)
                                : rnd.quat(1e-3, 1e3);
    }
  }
  if (kernel == PointKernel::RodriguesEach) {
    c.aa.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double len = i % 89 == 3 ? 1e-20 : i % 89 == 4 ? 1e20 : rnd.logUniform(1e-3, 1e3);
      const double a = i % 89 == 5 ? rnd.logUniform(1e-8, 1e-5) : rnd.uniform(-2 * std::numbers::pi, 2 * std::numbers::pi);
      c.aa[i] = glm::vec4(glm::vec3(rnd.direction() * len), float(a));
    }
  }
  return c;
}

struct SlerpBatch {
  std::vector<glm::quat> q0, q1;
  std::vector<float> t;
  void add(const glm::quat& a, const glm::quat& b, float u) {
    q0.push_back(a);
    q1.push_back(b);
    t.push_back(u);
  }
};

// Bound factor for a direct path (SlerpAccuracy's conditioning): 1 up to a quaternion-space angle of pi/2 on a direct path, 2 / sin(Omega)
// beyond.
inline double directConditioning(const glm::quat& q0, const glm::quat& q1) {
  const glm::dquat a = glm::normalize(toDouble(q0)), b = glm::normalize(toDouble(q1));
  const double dot = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
  return dot >= 0 ? 1.0 : 2.0 / std::sqrt(std::max(1e-300, 1 - dot * dot));
}

inline SlerpBatch randomSlerps(std::size_t n, std::uint64_t seed, SlerpPath path) {
  RandomData rnd(seed);
  SlerpBatch b;
  const double minDot = std::cos(0.75 * std::numbers::pi);
  while (b.t.size() < n) {
    auto [a, c] = rnd.slerpPair(1e-7, path == SlerpPath::Shortest ? std::numbers::pi : 2 * std::numbers::pi);
    if (path == SlerpPath::Direct) {
      const double dot =
          double(a.x) * c.x + double(a.y) * c.y + double(a.z) * c.z + double(a.w) * c.w;
      // Direct paths up to a quaternion-space angle of 3pi/4: towards pi the great circle through
      // q0 and q1 is ever less determined by float inputs (any float formula's error grows like
      // eps / sin(Omega)), so the bound is asserted up to there.
      if (dot < minDot) continue;
    }
    b.add(a, c, float(rnd.uniform(-0.5, 1.5)));
  }
  return b;
}

inline std::vector<glm::quat> randomQuats(RandomData& rnd, std::size_t n) {
  std::vector<glm::quat> v(n);
  for (auto& x : v) x = rnd.quat(1e-3, 1e3);
  return v;
}


}  // namespace vkrot::test
