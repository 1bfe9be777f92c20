// Poses in double: thin wrappers over the double instantiation of the CPU reference, plus the
// checks that a matrix is a rotation before it is read as one.
#include "vkrot/pose.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "vkrot/error.hpp"

namespace vkrot {
namespace {

[[noreturn]] void reject(const std::string& message) {
  throw Error(Error::Kind::InvalidArgument, message);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

glm::dquat checkedUnit(const glm::dquat& q, const char* call) {
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w)) {
    reject(std::string(call) + ": the rotation has a non-finite component (NaN or Inf)");
  }
  if (q.x == 0 && q.y == 0 && q.z == 0 && q.w == 0) {
    reject(std::string(call) + ": the rotation is zero (0, 0, 0, 0), which is no rotation");
  }
  // Exact for every finite non-zero q (ref::normalize scales by a power of two first), so a
  // subnormal or huge q is a rotation like any other.
  return ref::normalize(q);
}

// `what` is the noun and its verb, e.g. "translation has".
void checkFinite(const glm::dvec3& v, const char* call, const char* what) {
  if (!finite(v))
    reject(std::string(call) + ": the " + what + " a non-finite component (NaN or Inf)");
}

}  // namespace

Pose Pose::identity() {
  return Pose{};
}

Pose Pose::fromRotation(const glm::dquat& rotation, const glm::dvec3& translation) {
  checkFinite(translation, "Pose::fromRotation", "translation has");
  return Pose{checkedUnit(rotation, "Pose::fromRotation"), translation};
}

Pose Pose::aboutCenter(const glm::dquat& rotation, const glm::dvec3& center) {
  checkFinite(center, "Pose::aboutCenter", "center has");
  const glm::dquat q = checkedUnit(rotation, "Pose::aboutCenter");
  return Pose{q, center - ref::rotate(q, center)};
}

Pose Pose::fromMatrix(std::span<const double> m, double tolerance) {
  constexpr const char* kCall = "Pose::fromMatrix";
  const std::size_t n = m.size();
  if (n != 9 && n != 16) {
    reject(std::string(kCall) + ": expected 9 (3x3) or 16 (4x4) row-major values, got " +
           std::to_string(n));
  }
  const std::size_t cols = n == 9 ? 3 : 4;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(m[i])) {
      reject(std::string(kCall) + ": element (row " + std::to_string(i / cols) + ", column " +
             std::to_string(i % cols) + ") is not finite");
    }
  }
  const auto r = [&](std::size_t row, std::size_t col) { return m[row * cols + col]; };
  const std::string tol = " (tolerance " + num(tolerance) + ")";

  if (cols == 4) {
    const double off = std::max(
        {std::abs(r(3, 0)), std::abs(r(3, 1)), std::abs(r(3, 2)), std::abs(r(3, 3) - 1.0)});
    if (!(off <= tolerance)) {
      reject(std::string(kCall) + ": the last row is (" + num(r(3, 0)) + ", " + num(r(3, 1)) +
             ", " + num(r(3, 2)) + ", " + num(r(3, 3)) + "), not (0, 0, 0, 1): off by " + num(off) +
             tol + "; a projective matrix is not a rigid transform");
    }
  }

  // Orthonormality: the Gram matrix of the columns, (R^T R)_ij = column i . column j.
  double worst = -1;
  std::size_t wi = 0, wj = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = i; j < 3; ++j) {
      const double g = r(0, i) * r(0, j) + r(1, i) * r(1, j) + r(2, i) * r(2, j);
      const double e = std::abs(g - (i == j ? 1.0 : 0.0));
      if (e > worst) {
        worst = e;
        wi = i;
        wj = j;
      }
    }
  }
  if (!(worst <= tolerance)) {
    std::string why;
    if (wi == wj) {
      const double len = ref::safeLength(glm::dvec3(r(0, wi), r(1, wi), r(2, wi)));
      why = "column " + std::to_string(wi) + " has length " + num(len) + " (a scale?)";
    } else {
      why = "columns " + std::to_string(wi) + " and " + std::to_string(wj) +
            " are not perpendicular (a shear?)";
    }
    reject(std::string(kCall) + ": the rotation part is not orthonormal: max |(R^T R - I)_ij| = " +
           num(worst) + tol + "; " + why);
  }

  const double det = r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1)) -
                     r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0)) +
                     r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0));
  if (!(std::abs(det - 1.0) <= tolerance)) {
    reject(std::string(kCall) + ": the rotation part has determinant " + num(det) + ", off by " +
           num(std::abs(det - 1.0)) + " from +1" + tol +
           (det < 0 ? "; a reflection is not a rotation" : ""));
  }

  ref::Mat3<double> rot;  // glm: rot[column][row]
  for (std::size_t row = 0; row < 3; ++row) {
    for (std::size_t col = 0; col < 3; ++col) rot[int(col)][int(row)] = r(row, col);
  }
  const glm::dvec3 t = cols == 4 ? glm::dvec3(r(0, 3), r(1, 3), r(2, 3)) : glm::dvec3(0.0);
  return Pose{ref::fromMatrix(rot), t};
}

Pose Pose::fromEuler(const ref::EulerSequence& seq, const glm::dvec3& angles,
                     const glm::dvec3& translation) {
  checkFinite(angles, "Pose::fromEuler", "angles have");
  checkFinite(translation, "Pose::fromEuler", "translation has");
  return Pose{ref::normalize(ref::fromEuler(seq, angles)), translation};
}

std::array<double, 16> Pose::toMatrix() const {
  const ref::Mat3<double> rot = ref::toMatrix(rotation);
  std::array<double, 16> m{};
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) m[std::size_t(row * 4 + col)] = rot[col][row];
    m[std::size_t(row * 4 + 3)] = translation[row];
  }
  m[15] = 1.0;
  return m;
}

glm::dvec3 Pose::apply(const glm::dvec3& p) const {
  return ref::rotate(rotation, p) + translation;
}

glm::dvec3 Pose::rotate(const glm::dvec3& v) const {
  return ref::rotate(rotation, v);
}

Pose Pose::inverse() const {
  const glm::dquat inv = ref::normalize(ref::conjugate(rotation));
  return Pose{inv, -ref::rotate(inv, translation)};
}

OffsetPose Pose::offsetFor(const glm::dvec3& inputOffset) const {
  checkFinite(inputOffset, "Pose::offsetFor", "input offset has");
  return OffsetPose{Pose{ref::normalize(rotation), glm::dvec3(0.0)}, apply(inputOffset)};
}

OffsetPose Pose::offsetFor(const glm::dvec3& inputOffset, const glm::dvec3& outputOffset) const {
  checkFinite(inputOffset, "Pose::offsetFor", "input offset has");
  checkFinite(outputOffset, "Pose::offsetFor", "output offset has");
  return OffsetPose{Pose{ref::normalize(rotation), apply(inputOffset) - outputOffset},
                    outputOffset};
}

Pose compose(const Pose& a, const Pose& b) {
  return Pose{ref::normalize(ref::multiply(a.rotation, b.rotation)), a.apply(b.translation)};
}

Pose interpolate(const Pose& a, const Pose& b, double s) {
  return Pose{ref::slerp(a.rotation, b.rotation, s, ref::SlerpPath::Shortest),
              a.translation + s * (b.translation - a.translation)};
}

}  // namespace vkrot
