// vkrot's scalar CPU reference: the formulas of shaders/quat.glsl, in float and in double, with
// no Vulkan. The float instantiation is what the GPU kernels are checked against (so a
// difference means a bug); the double one is the precision reference.
//
// Conventions (see DESIGN.md): quaternions are glm::qua<T>, stored x, y, z, w in memory; build
// them with quatFromWxyz / quatFromXyzw, never with glm's (w, x, y, z) constructor directly.
// Hamilton product; multiply(a, b) applies b first, then a. Right-handed, counter-clockwise
// positive angles, radians. Rotation by a non-unit quaternion is rotation by q/|q|.
// Functions do not throw: invalid element values (a zero quaternion where a rotation is needed,
// a zero axis with a non-zero angle, NaN or Inf) give NaN results, as the kernels do.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "vkrot/export.hpp"

VKROT_API_BEGIN
namespace vkrot::ref {

template <class T> using Quat = glm::qua<T, glm::defaultp>;
template <class T> using Vec3 = glm::vec<3, T, glm::defaultp>;
template <class T> using Mat3 = glm::mat<3, 3, T, glm::defaultp>;  // glm: column-major

// Quaternion from its components, scalar part first / last. The only ways vkrot code builds one.
template <class T> Quat<T> quatFromWxyz(T w, T x, T y, T z);
template <class T> Quat<T> quatFromXyzw(T x, T y, T z, T w);

// Hamilton product a·b (b first, then a). Not renormalised: |a·b| = |a||b|.
template <class T> Quat<T> multiply(const Quat<T>& a, const Quat<T>& b);
// (-x, -y, -z, w).
template <class T> Quat<T> conjugate(const Quat<T>& q);
// conj(q)/|q|^2, computed without overflow or underflow of |q|^2; zero q -> NaN.
template <class T> Quat<T> inverse(const Quat<T>& q);
// |q|, without overflow or underflow.
template <class T> T norm(const Quat<T>& q);
// q/|q|, scale-safe (quat_normalize in quat.glsl); zero or non-finite q -> NaN components.
// double: exact for every finite non-zero q, 1e-300..1e300 and subnormals included (scaled by a
// power of two near the largest |component| before squaring). float: quat_safe_scale's 1/max,
// so a subnormal float q gives NaN as on a device that flushes subnormals.
template <class T> Quat<T> normalize(const Quat<T>& q);

// Lengths and normalisation that never overflow or underflow: scaled by the largest |component|
// first (in double by an exact power of two, so subnormal inputs are fine), for any code that
// normalises a user's vector or quaternion. safeLength: 0 for zero, Inf for an infinite
// component, NaN for a NaN one. normalizeScaled: zero or non-finite input -> NaN components.
template <class T> T safeLength(const Vec3<T>& v);
template <class T> T safeLength(const Quat<T>& q);  // == norm(q)
template <class T> Vec3<T> normalizeScaled(const Vec3<T>& v);
template <class T> Quat<T> normalizeScaled(const Quat<T>& q);  // == normalize(q)

// Rotation of `angle` radians about `axis` (any non-zero length). Zero axis: identity when
// angle == 0, NaN otherwise.
template <class T> Quat<T> fromAxisAngle(const Vec3<T>& axis, T angle);
template <class T> struct AxisAngle {
  Vec3<T> axis;  // unit length; (1, 0, 0) for the identity
  T angle;       // radians, in [0, pi]
};
// Axis and angle of q/|q|, angle = 2 atan2(|v|, |w|) in [0, pi] (accurate near 0 and pi).
template <class T> AxisAngle<T> toAxisAngle(const Quat<T>& q);

// Rotation matrix of q/|q|: toMatrix(q) * p == rotate(q, p). glm's column-major storage.
template <class T> Mat3<T> toMatrix(const Quat<T>& q);
// Unit quaternion of a rotation matrix (Shepperd's method: pivot on the largest of the trace
// and the diagonal, so it is accurate for every angle), with w >= 0. For a matrix that is only
// nearly orthonormal the result is the normalised quaternion of its nearest reading. A uniform
// positive scale c R (any c a float or double can hold, subnormal included) gives R's
// quaternion: the matrix is divided by its RMS column length first.
template <class T> Quat<T> fromMatrix(const Mat3<T>& m);

// An Euler-angle convention: three axes (0 = x, 1 = y, 2 = z), each differing from the next, and
// whether the rotations are intrinsic (about the moving frame's axes) or extrinsic (about the
// fixed axes). Angles (a, b, c) go with axes[0], axes[1], axes[2] in that order:
// intrinsic "zyx" with (yaw, pitch, roll) is R = Rz(yaw) Ry(pitch) Rx(roll), and extrinsic "xyz"
// with (roll, pitch, yaw) is the same rotation.
struct EulerSequence {
  std::array<int, 3> axes{2, 1, 0};
  bool intrinsic = true;
};
// Parses "xyz", "zyx", "zxz", ... (the 6 Tait–Bryan and 6 proper Euler sequences). Returns false
// for anything else.
bool parseEulerSequence(std::string_view axes, bool intrinsic, EulerSequence& out);
std::string toString(const EulerSequence& seq);  // e.g. "zyx (intrinsic)"

// Quaternion of the Euler angles (radians) in sequence seq.
template <class T> Quat<T> fromEuler(const EulerSequence& seq, const Vec3<T>& angles);
// Euler angles (radians) of q/|q| in sequence seq. The middle angle is in [-pi/2, pi/2] for
// Tait–Bryan sequences and [0, pi] for proper Euler ones; the others are in (-pi, pi]. At gimbal
// lock (middle angle within 2 eps of its limit) the third angle is set to 0 and the first carries the rest,
// so fromEuler(seq, toEuler(seq, q)) is always the rotation of q.
template <class T> Vec3<T> toEuler(const EulerSequence& seq, const Quat<T>& q);

// The shortest-arc unit quaternion rotating direction `from` onto direction `to` (any non-zero
// lengths). Opposite vectors give a 180° rotation about an axis perpendicular to `from`;
// a zero vector gives NaN.
template <class T> Quat<T> rotationBetween(const Vec3<T>& from, const Vec3<T>& to);

// Rotate p by a unit quaternion: p + w t + v × t, t = 2 v × p (quat_rotate_unit).
template <class T> Vec3<T> rotateUnit(const Quat<T>& q, const Vec3<T>& p);
// Rotate p by q/|q| for any non-zero q: t = (2/|q|^2) v × p (quat_rotate). Zero q -> NaN.
template <class T> Vec3<T> rotate(const Quat<T>& q, const Vec3<T>& p);

// Rodrigues: p cos + (k × p) sin + k (k·p) omc, for a unit axis k, with omc = 1 - cos(angle)
// passed in (2 sin^2(angle/2) is the accurate way to get it) (rodrigues_rotate).
template <class T> Vec3<T> rodriguesRotate(const Vec3<T>& k, T c, T s, T omc, const Vec3<T>& p);
// Rodrigues about an axis of any length (rodrigues_rotate_axis_angle). Zero axis: p when
// angle == 0, NaN otherwise.
template <class T> Vec3<T> rodriguesRotate(const Vec3<T>& axis, T angle, const Vec3<T>& p);

enum class SlerpPath { Shortest, Direct };
// Spherical linear interpolation q0 (t = 0) -> q1 (t = 1) of the normalised inputs
// (quat_slerp). Shortest negates q1 when dot(q0, q1) < 0; Direct never does. t outside [0, 1]
// extrapolates. Result unit length. float: angle error <= 4e-7 rad.
template <class T> Quat<T> slerp(const Quat<T>& q0, const Quat<T>& q1, T t,
                                 SlerpPath path = SlerpPath::Shortest);
// The great-circle arc slerp interpolates on, set up once for many t: the normalised endpoints
// (b negated for Shortest when dot < 0), Omega = 2 atan2(|b - a|, |b + a|) and sinc(Omega).
// slerp(q0, q1, t, path) == slerpOnArc(slerpArc(q0, q1, path), t) exactly.
template <class T> struct SlerpArc {
  Quat<T> a, b;
  T omega;
  T sincOmega;
};
template <class T> SlerpArc<T> slerpArc(const Quat<T>& q0, const Quat<T>& q1,
                                        SlerpPath path = SlerpPath::Shortest);
// normalize(w0 a + w1 b), w0 = (1-t) sinc((1-t) Omega)/sinc(Omega), w1 = t sinc(t Omega)/sinc(Omega).
template <class T> Quat<T> slerpOnArc(const SlerpArc<T>& arc, T t);

// Rigid transform of p by a unit quaternion and a translation: rotateUnit(unit, p) + t
// (transform_rigid.comp). float, q the double-normalised rotation rounded to float: error
// <= 8 eps |p| + eps |t| against R p + t of the double pose (tests/transforms_test.cpp).
template <class T> Vec3<T> transformRigid(const Quat<T>& unit, const Vec3<T>& t, const Vec3<T>& p);

// Per-point pose interpolation (LiDAR de-skew, deskew.comp): the rotation R(tau) =
// slerpOnArc(arc, tau) applied to p by rotateUnit, i.e. exactly the quaternion slerp_arc gives.
template <class T> Vec3<T> deskewRotate(const SlerpArc<T>& arc, T tau, const Vec3<T>& p);
// deskewRotate(arc, tau, p) + (t0 + tau * dt): the translation interpolated linearly, with
// dt = t1 - t0 computed by the caller (the engine does it in double, then rounds). tau = 0 is
// the start pose, 1 the end; other values extrapolate. Error bound: Engine::transformInterpolated.
template <class T> Vec3<T> deskewPoint(const SlerpArc<T>& arc, const Vec3<T>& t0, const Vec3<T>& dt,
                                       T tau, const Vec3<T>& p);

// normalize((1-t) q0 + t q1), q1 negated for Shortest when dot < 0 (quat_nlerp).
template <class T> Quat<T> nlerp(const Quat<T>& q0, const Quat<T>& q1, T t,
                                 SlerpPath path = SlerpPath::Shortest);

// Helpers shared with the shaders' formulas, exposed for tests.
// atan2(y, x) for y, x >= 0: the polynomial of quat_atan2_nonneg for float, std::atan2 for double.
template <class T> T atan2NonNegative(T y, T x);
// sin(x)/x with sinc(0) = 1 (quat_sinc).
template <class T> T sinc(T x);

}  // namespace vkrot::ref

VKROT_API_END
