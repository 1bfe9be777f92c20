"""Float64 numpy references for the service's operations, written out here so that the client's
results are checked against maths that shares no code with the server. Quaternions are x, y, z, w
unless a function takes an `order`. Conventions as in DESIGN.md: right-handed, counter-clockwise
positive angles, p' = q p q^-1, compose(a, b) applies b first.
"""

import numpy as np

EPS32 = float(np.finfo(np.float32).eps)


def to_xyzw(q, order):
    """Quaternion(s) in `order` ("xyzw" or "wxyz") as xyzw float64."""
    q = np.asarray(q, dtype=np.float64)
    return q if order == "xyzw" else np.roll(q, -1, axis=-1)


def from_xyzw(q, order):
    """xyzw quaternion(s) in `order`."""
    q = np.asarray(q, dtype=np.float64)
    return q if order == "xyzw" else np.roll(q, 1, axis=-1)


def normalize(q):
    q = np.asarray(q, dtype=np.float64)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_matrix(q):
    """Rotation matrix (or (N, 3, 3) matrices) of xyzw quaternion(s) q/|q|."""
    x, y, z, w = np.moveaxis(normalize(q), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def axis_angle_matrix(axis, angle):
    """Rodrigues: R = I + sin(a) K + (1 - cos(a)) K^2 for the unit axis k (any non-zero length);
    batched over leading dimensions."""
    k = np.asarray(axis, dtype=np.float64)
    k = k / np.linalg.norm(k, axis=-1, keepdims=True)
    angle = np.asarray(angle, dtype=np.float64)[..., None, None]
    zero = np.zeros(k.shape[:-1])
    kx, ky, kz = np.moveaxis(k, -1, 0)
    K = np.stack([np.stack([zero, -kz, ky], -1), np.stack([kz, zero, -kx], -1),
                  np.stack([-ky, kx, zero], -1)], -2)
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)


def _basic(axis, angle):
    e = np.zeros(3)
    e["xyz".index(axis)] = 1.0
    return axis_angle_matrix(e, angle)


def euler_matrix(sequence, angles, intrinsic):
    """Intrinsic (i, j, k) with (a, b, c): R = Ri(a) Rj(b) Rk(c); extrinsic: Rk(c) Rj(b) Ri(a)."""
    r = [_basic(axis, a) for axis, a in zip(sequence, angles)]
    return r[0] @ r[1] @ r[2] if intrinsic else r[2] @ r[1] @ r[0]


def apply(R, points):
    """R p for one matrix or one matrix per point (float64)."""
    p = np.asarray(points, dtype=np.float64)[:, :3]
    return p @ R.T if R.ndim == 2 else np.einsum("nij,nj->ni", R, p)


def hamilton(a, b):
    """The Hamilton product a b of xyzw quaternions (b applied first), not renormalised."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    av, aw = a[..., :3], a[..., 3:]
    bv, bw = b[..., :3], b[..., 3:]
    v = aw * bv + bw * av + np.cross(av, bv)
    w = aw * bw - np.sum(av * bv, axis=-1, keepdims=True)
    return np.concatenate([v, w], axis=-1)


def slerp(q0, q1, t, shortest=True):
    """Slerp of xyzw quaternions (broadcast), normalised inputs; t outside [0, 1] extrapolates.
    The angle between them, 2 atan2(|q1 - q0|, |q1 + q0|), is accurate for every angle."""
    q0, q1 = np.broadcast_arrays(normalize(q0), normalize(q1))
    t = np.asarray(t, dtype=np.float64)[..., None]
    if shortest:
        q1 = np.where(np.sum(q0 * q1, axis=-1, keepdims=True) < 0, -q1, q1)
    omega = 2 * np.arctan2(np.linalg.norm(q1 - q0, axis=-1, keepdims=True),
                           np.linalg.norm(q1 + q0, axis=-1, keepdims=True))
    small = omega < 1e-9
    s = np.where(small, 1.0, np.sin(omega))
    out = np.where(small, (1 - t) * q0 + t * q1,
                   (np.sin((1 - t) * omega) * q0 + np.sin(t * omega) * q1) / s)
    return normalize(out)


def random_quaternions(rng, n):
    """n random unit xyzw quaternions (float64), uniform on the sphere."""
    return normalize(rng.normal(size=(n, 4)))
