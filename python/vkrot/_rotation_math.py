"""Quaternion conversions for vkrot.Rotation, in numpy float64 (no engine needed).

Every quaternion here is scalar-last, (x, y, z, w), one per row of an (N, 4) array. The
formulas are the textbook ones (Shepperd/Markley for matrices, the half-angle series near zero
for rotation vectors); see python/ROTATION.md for the accuracy of each.
"""

import numpy as np

# Below this angle (radians) the rotation-vector scale factors use their Taylor series: the
# closed forms divide two small numbers there. The series' first omitted term is ~angle^6/1e5.
_SMALL_ANGLE = 1e-3


def normalize_rows(quat):
    """Each row divided by its Euclidean norm; raises ValueError on a zero row."""
    norms = np.sqrt((quat * quat).sum(axis=1, keepdims=True))
    if not norms.all():   # (a NaN norm passes, as in SciPy)
        raise ValueError("Found zero norm quaternions in `quat`.")
    return quat / norms


def broadcast_length(n, m):
    """The length of a one-to-many or N-to-N pairing of n and m rows (1 pairs with anything)."""
    return m if n == 1 else n


def multiply(p, q):
    """Hamilton products p[i] * q[i] (q applied first); p or q may have one row."""
    px, py, pz, pw = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
    qx, qy, qz, qw = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    out = np.empty((broadcast_length(len(p), len(q)), 4))
    out[:, 0] = pw * qx + px * qw + py * qz - pz * qy
    out[:, 1] = pw * qy + py * qw + pz * qx - px * qz
    out[:, 2] = pw * qz + pz * qw + px * qy - py * qx
    out[:, 3] = pw * qw - px * qx - py * qy - pz * qz
    return out


def multiply_broadcast(p, q):
    """Hamilton products p * q of (..., 4) arrays, numpy-broadcast against each other."""
    px, py, pz, pw = (p[..., k] for k in range(4))
    qx, qy, qz, qw = (q[..., k] for k in range(4))
    return np.stack([pw * qx + px * qw + py * qz - pz * qy,
                     pw * qy + py * qw + pz * qx - px * qz,
                     pw * qz + pz * qw + px * qy - py * qx,
                     pw * qw - px * qx - py * qy - pz * qz], axis=-1)


def to_matrix(quat):
    """(N, 3, 3) rotation matrices of unit quaternions."""
    x, y, z, w = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    xx, yy, zz, ww = x * x, y * y, z * z, w * w
    xy, xz, xw = x * y, x * z, x * w
    yz, yw, zw = y * z, y * w, z * w
    m = np.empty((len(quat), 3, 3))
    m[:, 0, 0] = xx - yy - zz + ww
    m[:, 1, 1] = -xx + yy - zz + ww
    m[:, 2, 2] = -xx - yy + zz + ww
    m[:, 0, 1] = 2 * (xy - zw)
    m[:, 1, 0] = 2 * (xy + zw)
    m[:, 0, 2] = 2 * (xz + yw)
    m[:, 2, 0] = 2 * (xz - yw)
    m[:, 1, 2] = 2 * (yz - xw)
    m[:, 2, 1] = 2 * (yz + xw)
    return m


def from_matrix(m):
    """Unit quaternions of (N, 3, 3) matrices (Markley 2008, "Unit quaternion from rotation
    matrix"): the largest of trace, m00, m11, m22 picks the best-conditioned of four formulas.
    A matrix that is not orthonormal gives the quaternion of a nearby rotation."""
    n = len(m)
    diag = np.stack([m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=1)
    trace = diag.sum(axis=1)
    pick = np.argmax(np.concatenate([diag, trace[:, None]], axis=1), axis=1)
    quat = np.empty((n, 4))
    rows = np.arange(n)
    # Trace largest: w dominates.
    t = pick == 3
    quat[t, 0] = m[t, 2, 1] - m[t, 1, 2]
    quat[t, 1] = m[t, 0, 2] - m[t, 2, 0]
    quat[t, 2] = m[t, 1, 0] - m[t, 0, 1]
    quat[t, 3] = 1 + trace[t]
    # A diagonal element largest: that vector component dominates.
    d = ~t
    i = pick[d]
    j = (i + 1) % 3
    k = (j + 1) % 3
    r = rows[d]
    md = m[d]
    sub = np.arange(len(r))
    quat[r, i] = 1 - trace[d] + 2 * md[sub, i, i]
    quat[r, j] = md[sub, j, i] + md[sub, i, j]
    quat[r, k] = md[sub, k, i] + md[sub, i, k]
    quat[r, 3] = md[sub, k, j] - md[sub, j, k]
    return normalize_rows(quat)


def from_rotvec(rotvec):
    """Unit quaternions of (N, 3) rotation vectors (axis * angle in radians)."""
    angle = np.sqrt(np.einsum("ij,ij->i", rotvec, rotvec))
    small = angle <= _SMALL_ANGLE
    a2 = angle * angle
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(small, 0.5 - a2 / 48 + a2 * a2 / 3840, np.sin(angle / 2) / angle)
    quat = np.empty((len(rotvec), 4))
    quat[:, :3] = scale[:, None] * rotvec
    quat[:, 3] = np.cos(angle / 2)
    return quat


def _with_nonnegative_w(quat):
    """The same rotations with w >= 0 (q and -q are one rotation)."""
    return np.where(quat[:, 3:4] < 0, -quat, quat)


def to_rotvec(quat):
    """(N, 3) rotation vectors, angles in [0, pi]."""
    q = _with_nonnegative_w(quat)
    s = np.sqrt(np.einsum("ij,ij->i", q[:, :3], q[:, :3]))
    angle = 2 * np.arctan2(s, q[:, 3])
    small = angle <= _SMALL_ANGLE
    a2 = angle * angle
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(small, 2 + a2 / 12 + 7 * a2 * a2 / 2880, angle / np.sin(angle / 2))
    return scale[:, None] * q[:, :3]


def from_mrp(mrp):
    """Unit quaternions of (N, 3) modified Rodrigues parameters (|p| = tan(angle / 4))."""
    p2 = np.einsum("ij,ij->i", mrp, mrp)
    quat = np.empty((len(mrp), 4))
    quat[:, :3] = 2 * mrp / (1 + p2)[:, None]
    quat[:, 3] = (1 - p2) / (1 + p2)
    return quat


def to_mrp(quat):
    """(N, 3) modified Rodrigues parameters of angles <= pi (|p| <= 1)."""
    q = _with_nonnegative_w(quat)
    return q[:, :3] / (1 + q[:, 3])[:, None]


def magnitude(quat):
    """Rotation angles in [0, pi]."""
    s = np.sqrt(np.einsum("ij,ij->i", quat[:, :3], quat[:, :3]))
    return 2 * np.arctan2(s, np.abs(quat[:, 3]))


def apply(quat, vectors, inverse):
    """R(quat[i]) vectors[i] (or the inverse) in float64, broadcast as Rotation.apply does."""
    m = to_matrix(quat)
    v = np.asarray(vectors, dtype=np.float64)
    if len(m) == 1:
        return v @ (m[0] if inverse else m[0].T)
    if inverse:
        return np.einsum("ikj,ik->ij", m, v)
    return np.einsum("ijk,ik->ij", m, v)


def slerp_target(q0, q1):
    """q1 or -q1, whichever the arc from q0 ends at: q1 when dot(q0, q1) > 0, else -q1 (SciPy's
    choice, which also settles the tie of two rotations exactly 180 degrees apart)."""
    dot = np.einsum("ij,ij->i", q0, q1)
    return np.where((dot > 0)[:, None], q1, -q1)


def slerp(q0, q1, t):
    """Shortest-arc slerp of unit quaternions, row by row, q0 at t = 0 and +-q1 at t = 1."""
    rel = multiply(q0 * np.array([-1, -1, -1, 1]), slerp_target(q0, q1))
    return multiply(q0, from_rotvec(to_rotvec(rel) * t[:, None]))


def chordal_mean(quat, weights):
    """The rotation minimising the weighted squared Frobenius distance of matrices: the
    eigenvector of the largest eigenvalue of sum w q q^T (Markley et al. 2007)."""
    k = (weights[:, None] * quat).T @ quat
    _, vectors = np.linalg.eigh(k)
    return vectors[:, -1]


def random_source(random_state):
    """A numpy RandomState/Generator from SciPy's `random_state` forms (None, int, instance)."""
    if random_state is None or random_state is np.random:
        return np.random.mtrand._rand
    if isinstance(random_state, (int, np.integer)):
        return np.random.RandomState(random_state)
    if isinstance(random_state, (np.random.RandomState, np.random.Generator)):
        return random_state
    raise ValueError(f"{random_state!r} cannot be used to seed a numpy.random.RandomState "
                     "instance")
