// Accuracy checks shared by the kernel tests: each result is compared with a double-precision
// reference (tests/support/double_reference.hpp) and with the float CPU reference, against the
// bounds of DESIGN.md, and the maxima are printed so the README can quote them.
#pragma once

#include <cfloat>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "support/double_reference.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::test {

inline constexpr double kEps = FLT_EPSILON;
inline constexpr double kRotateBoundEps = 8.0;        // |p' - exact| <= 8 eps |p|
inline constexpr double kSlerpAngleBound = 4e-7;      // rad, see SlerpAccuracy
inline constexpr double kSlerpNormBoundEps = 4.0;     // | |q| - 1 | <= 4 eps
inline constexpr double kComposeBoundEps = 4.0;       // per component, in units of eps |a||b|

inline glm::dvec3 xyz(const glm::vec3& p) { return glm::dvec3(p); }
inline glm::dvec3 xyz(const glm::vec4& p) { return glm::dvec3(p.x, p.y, p.z); }
inline glm::dquat toDouble(const glm::quat& q) {
  return ref::quatFromXyzw<double>(q.x, q.y, q.z, q.w);
}

inline bool allFinite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Rotation results of one kernel on one device: error of the device result and of the CPU
// reference against the exact value, and between the two, in units of eps |p|.
struct PointAccuracy {
  explicit PointAccuracy(std::string name) : label(std::move(name)) {}
  std::string label;
  ErrorStats device, cpu, deviceVsCpu;
  std::size_t failures = 0;

  // Checks one point; `in` is the input point (its |p| scales the bound).
  template <class P>
  void add(std::size_t i, const P& in, const P& dev, const P& ref, const glm::dvec3& exact) {
    const double scale = glm::length(xyz(in)) * kEps;
    auto rel = [&](const glm::dvec3& a, const glm::dvec3& b) {
      const double e = glm::length(a - b);
      return scale > 0 ? e / scale : (e == 0 ? 0.0 : INFINITY);
    };
    const double ed = rel(xyz(dev), exact), ec = rel(xyz(ref), exact), edc = rel(xyz(dev), xyz(ref));
    device.add(ed, i);
    cpu.add(ec, i);
    deviceVsCpu.add(edc, i);
    if (!(ed <= kRotateBoundEps && ec <= kRotateBoundEps && edc <= kRotateBoundEps)) {
      if (failures++ < 5) {
        ADD_FAILURE() << label << " element " << i << ": input (" << in.x << ", " << in.y << ", "
                      << in.z << ") device error " << ed << " eps|p|, CPU error " << ec
                      << " eps|p|, device vs CPU " << edc << " eps|p| (bound "
                      << kRotateBoundEps << ")";
      }
    }
    if constexpr (sizeof(P) == 16) {
      if (std::memcmp(&dev.w, &in.w, 4) != 0 || std::memcmp(&ref.w, &in.w, 4) != 0) {
        if (failures++ < 5) ADD_FAILURE() << label << " element " << i << ": w was not copied through";
      }
    }
  }

  void report() const {
    std::printf("[ measured ] %s: device %s; cpu %s; device-vs-cpu max %.3g\n", label.c_str(),
                device.summary("eps*|p|").c_str(), cpu.summary("eps*|p|").c_str(), deviceVsCpu.max);
    EXPECT_EQ(failures, 0u) << label;
  }
};

// Slerp results. The angle error is the great-circle angle on the unit 3-sphere between the
// result and the exact slerp (the angle slerp interpolates; half the angle of the rotation that
// takes one to the other): <= 4e-7 rad, times `conditioning` (>= 1) for direct paths beyond
// pi/2, where float inputs determine the great circle only to eps / sin(Omega). For t in [0, 1]
// the rotation angle itself is also held to 4e-7 rad. Unit norm: | |q| - 1 | <= 4 eps.
struct SlerpAccuracy {
  explicit SlerpAccuracy(std::string name) : label(std::move(name)) {}
  std::string label;
  ErrorStats deviceAngle, cpuAngle, deviceRotation, cpuRotation, deviceNorm, cpuNorm, deviceVsCpu;
  std::size_t failures = 0;

  void add(std::size_t i, const glm::quat& dev, const glm::quat& ref, const glm::dquat& exact,
           float t, double conditioning = 1.0) {
    // rotationAngleBetween is the sphere angle; the rotation between the two turns twice as far.
    const double ad = rotationAngleBetween(toDouble(dev), exact);
    const double ac = rotationAngleBetween(toDouble(ref), exact);
    const double rd = 2 * ad, rc = 2 * ac;
    const double nd = std::abs(glm::length(toDouble(dev)) - 1.0) / kEps;
    const double nc = std::abs(glm::length(toDouble(ref)) - 1.0) / kEps;
    const double adc = rotationAngleBetween(toDouble(dev), toDouble(ref));
    deviceAngle.add(ad, i);
    cpuAngle.add(ac, i);
    deviceRotation.add(rd, i);
    cpuRotation.add(rc, i);
    deviceNorm.add(nd, i);
    cpuNorm.add(nc, i);
    deviceVsCpu.add(adc, i);
    const double bound = kSlerpAngleBound * conditioning;
    const bool interpolating = t >= 0 && t <= 1 && conditioning == 1.0;
    const bool ok = ad <= bound && ac <= bound && adc <= 2 * bound && nd <= kSlerpNormBoundEps &&
                    nc <= kSlerpNormBoundEps &&
                    (!interpolating || (rd <= kSlerpAngleBound && rc <= kSlerpAngleBound));
    if (!ok && failures++ < 5) {
      ADD_FAILURE() << label << " element " << i << " (t = " << t << "): sphere-angle error device "
                    << ad << " rad, CPU " << ac << " rad (bound " << bound << "), device vs CPU "
                    << adc << " rad; rotation-angle error " << rd << " / " << rc
                    << " rad; norm error " << nd << " / " << nc << " eps";
    }
  }

  void report() const {
    std::printf("[ measured ] %s: sphere angle device %s, cpu max %.3g rad; rotation angle device "
                "max %.3g, cpu max %.3g rad; | |q|-1 | device max %.3g eps, cpu max %.3g eps\n",
                label.c_str(), deviceAngle.summary("rad").c_str(), cpuAngle.max, deviceRotation.max,
                cpuRotation.max, deviceNorm.max, cpuNorm.max);
    EXPECT_EQ(failures, 0u) << label;
  }
};

}  // namespace vkrot::test
