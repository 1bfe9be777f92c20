// Internal to vkrot._core: the docstrings of vkrot.Engine's array operations (help()).
#pragma once

namespace vkrot::python::docs {

inline constexpr const char* kConventions = R"(
Conventions (shared by every operation):
  * Quaternions are stored x, y, z, w (scalar last, as SciPy's Rotation.as_quat()); name
    order="wxyz" for scalar-first input and output. Any other order is InvalidArgumentError.
  * A rotation by q maps p to p' = q p q^-1 (active, right-handed, counter-clockwise positive,
    angles in radians). A uniform quaternion (4,) is normalised in double on the host; per-point
    quaternions (N, 4) are normalised on the device (a zero one gives NaN in its point only).
  * Points are float32 (N, 3) or (N, 4) (w copied through unchanged), C-contiguous: they are
    worked on IN PLACE, with no copy, when out is None or out is points, and the same array is
    returned. (N, 3) float64 points take the far-from-origin double path (runs of points share
    an offset in double; the device sees float residuals), result float64. Any other dtype
    or strides raise TypeError unless copy=True, which converts into a new array
    (float64 (N, 3) stays float64, the rest becomes float32), works on it and returns it; the
    input is then never modified. out= may be a separate array of the points' shape and dtype
    (a partial overlap with points is rejected).
  * Quaternion and parameter inputs may be float32 or float64 (or lists); kernels run in float32.
  * The GIL is released during the engine call (except for a rotate of at most 1024 points on
    a CPU backend, about a microsecond: there releasing it would cost more than the call, as
    numpy keeps it for small loops); an Engine may be shared by threads.
  * Errors: TypeError for a wrong dtype or layout, vkrot.InvalidArgumentError (a ValueError)
    for a wrong shape, order or value (zero or non-finite quaternion, non-rigid matrix, NaN
    pose), other vkrot.Error subclasses from the engine; messages name the argument.
)";

inline constexpr const char* kRotate = R"(rotate(points, quat, *, order="xyzw", out=None, copy=False) -> the output array

Rotates points by one quaternion (quat of shape (4,)) or point i by quat[i] (shape (N, 4)):
p' = q p q^-1, in place by default.

Accuracy (float32, against the same inputs in double, q normalised in double):
  |p' - R p| <= 8 FLT_EPSILON |p| per point (FLT_EPSILON = 2^-23 ~ 1.19e-7).
float64 points (double path): |p' - R p| <= 8.5 FLT_EPSILON |p - o| + a few DBL_EPSILON of the
magnitudes, with |p - o| <= |p| / 2 for the run's offset o: map coordinates near 4e6 m stay
accurate to well under a millimetre.

Example:
  engine.rotate(points, [0, 0, 0.7071068, 0.7071068])   # 90 degrees about z, in place
)";

inline constexpr const char* kRotateAxisAngle = R"(rotate_axis_angle(points, axis, angle=None, *, out=None, copy=False) -> the output array

Rodrigues rotation by `angle` radians about `axis` (any non-zero length; sine and cosine once,
in double, on the host): axis (3,) with a scalar angle; axis (N, 3) with angle (N,); or, with
angle=None, axis (N, 4) rows (axis x, y, z, angle) per point. A zero axis leaves its point
unchanged when the angle is 0 (per point; NaN otherwise; uniform: InvalidArgumentError).
Accuracy: <= 8 FLT_EPSILON |p| per point (float64 points: as rotate's double path).
)";

inline constexpr const char* kRotateRotvec = R"(rotate_rotvec(points, rotvec, *, out=None, copy=False) -> the output array

Rotation by rotation vectors (axis * angle in radians, SciPy's as_rotvec()): one (3,) for all
points or (N, 3), one per point; a zero vector is the identity. Runs the Rodrigues kernel with
axis = rotvec, angle = |rotvec| (in double). Accuracy: <= 8 FLT_EPSILON |p| per point.
)";

inline constexpr const char* kSlerp = R"(slerp(q0, q1, t, *, order="xyzw", out=None, path="shortest") -> (N, 4) float32

Spherical linear interpolation q0 (t = 0) -> q1 (t = 1) of the normalised inputs; t outside
[0, 1] extrapolates; results unit length, in `order`.
  * element-wise: q0 (N, 4), q1 (N, 4), t (N,) (either quaternion may be one (4,), repeated;
    t may be a scalar);
  * one pair at many t: q0 (4,), q1 (4,), t (M,) -> (M, 4) (the arc set up once, in double).
path: "shortest" (q1 negated when dot(q0, q1) < 0) or "direct". out: a float32 (N, 4) array
to write (it may be q0 or q1 itself when they are float32 xyzw).
Accuracy: angle to the exact slerp <= 4e-7 rad (t in [-0.5, 1.5]) and | |q| - 1 | <= 4 FLT_EPSILON.
)";

inline constexpr const char* kCompose = R"(compose(a, b, *, order="xyzw", out=None) -> (N, 4) float32

The Hamilton product a[i]·b[i] (b applied first, then a: as SciPy's r_a * r_b and the matrix
product A·B); b may be one quaternion (4,) for all, a one (4,) repeated over b's rows. Not
renormalised. out may be a (or b) itself when it is float32 xyzw.
Accuracy: each component within 4 FLT_EPSILON |a| |b| of the product of the float32 inputs in
double (a float32 sum of four products; the tests hold it to this).
)";

inline constexpr const char* kTransform = R"(transform(points, pose, *, center=None, order="xyzw", out=None, copy=False) -> the output array

Rigid transform p' = R p + t, or about a center c: p' = R (p - c) + c + t. pose is a (4, 4)
row-major matrix [R t; 0 0 0 1] (as the CLI's --matrix), a pair (R, t) with R a (3, 3) matrix
or a (4,) quaternion (in `order`), or an object with as_quat() (vkrot.Rotation, t = 0). A
matrix must be rigid: orthonormal (max |(R^T R - I)_ij| <= 1e-6), det +1, last row 0 0 0 1;
anything else (scale, shear, reflection, perspective row, NaN) is InvalidArgumentError saying
which check failed.
Accuracy (float32): |p' - (R p + t)| <= 8 FLT_EPSILON |p| + FLT_EPSILON |t|; float64 points: the
double path (the offset and t added in double).
)";

inline constexpr const char* kDeskew = R"(deskew(points, times, start_pose, end_pose, *, time_range=None, rotate_only=False, order="xyzw", out=None, copy=False) -> the output array

LiDAR de-skew: point i gets the pose interpolated at tau[i] = (times[i] - T0) / (T1 - T0)
(computed in double, as the CLI does), R(tau) the shortest-path slerp start -> end and t(tau)
= t0 + tau (t1 - t0); tau outside [0, 1] extrapolates. time_range = (T0, T1); None: the min and
max of times. Poses as transform's. rotate_only applies R(tau) only (for normals).
Accuracy, tau in [-0.5, 1.5]: <= (8e-7 + 8.5 FLT_EPSILON) |p| + 1.5 FLT_EPSILON |t0| +
2 FLT_EPSILON |tau| |t1 - t0| (rotate_only: (8e-7 + 8 FLT_EPSILON) |p|).
)";

inline constexpr const char* kAsync = R"(

The *_async twin takes the same arguments and returns a vkrot.Future at once (arguments are
checked before it returns; engine errors arrive through Future.result()). The Future holds
every array until the call has finished.)";

}  // namespace vkrot::python::docs
