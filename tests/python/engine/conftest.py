"""Fixtures and float64 numpy references for the array API's tests (vkrot.Engine).

Every accuracy test runs on the three backends: "cpu-fast" (SIMD), "vulkan" (lavapipe on CI)
and "cpu" (the scalar reference). Tolerances are the engine's documented float32 bounds
(src/include/vkrot/bounds.hpp, engine.hpp), evaluated against numpy float64 on the same
float32 inputs."""

import numpy as np
import pytest

import vkrot

EPS = float(np.finfo(np.float32).eps)  # FLT_EPSILON = 2^-23
ROTATE_EPS = 8.0                        # rotate, Rodrigues: <= 8 eps |p|
SLERP_ANGLE = 4e-7                      # slerp: angle error <= 4e-7 rad
SLERP_NORM_EPS = 4.0                    # | |q| - 1 | <= 4 eps
DESKEW_ROTATION = 2 * SLERP_ANGLE       # de-skew's rotation part, radians of 3-D rotation

BACKENDS = ["cpu-fast", "vulkan", "cpu"]

_engines = {}


def engine_for(backend):
    if backend not in _engines:
        _engines[backend] = vkrot.Engine(backend)
    return _engines[backend]


@pytest.fixture(params=BACKENDS)
def engine(request):
    e = engine_for(request.param)
    assert e.backend == request.param
    return e


@pytest.fixture
def fast_engine():
    return engine_for("cpu-fast")


def rng(seed=0):
    return np.random.default_rng(seed)


def random_quats(n, seed=1):
    q = rng(seed).normal(size=(n, 4))
    return q


def quat_matrix(q):
    """Rotation matrices of q/|q| (x, y, z, w), float64, shape (..., 3, 3)."""
    q = np.asarray(q, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    m = np.empty(q.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - w * z)
    m[..., 0, 2] = 2 * (x * z + w * y)
    m[..., 1, 0] = 2 * (x * y + w * z)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - w * x)
    m[..., 2, 0] = 2 * (x * z - w * y)
    m[..., 2, 1] = 2 * (y * z + w * x)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def apply(m, p):
    """m p for one (3, 3) or per-point (N, 3, 3) matrices, float64."""
    p = np.asarray(p, dtype=np.float64)
    if m.ndim == 2:
        return p @ m.T
    return np.einsum("nij,nj->ni", m, p)


def axis_angle_quat(axis, angle):
    axis = np.asarray(axis, dtype=np.float64)
    angle = np.asarray(angle, dtype=np.float64)
    n = np.linalg.norm(axis, axis=-1, keepdims=True)
    u = np.divide(axis, n, out=np.zeros_like(axis), where=n > 0)
    s = np.sin(0.5 * angle)[..., None]
    return np.concatenate([u * s, np.cos(0.5 * angle)[..., None]], axis=-1)


def hamilton(a, b):
    """a * b (b first), x, y, z, w, float64."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def slerp_ref(q0, q1, t, shortest=True):
    """Slerp of the normalised inputs in float64 as q0 (q0^-1 q1)^t (through axis and angle)."""
    q0 = np.asarray(q0, dtype=np.float64)
    q1 = np.asarray(q1, dtype=np.float64)
    q0 = q0 / np.linalg.norm(q0, axis=-1, keepdims=True)
    q1 = q1 / np.linalg.norm(q1, axis=-1, keepdims=True)
    t = np.asarray(t, dtype=np.float64)
    shape = np.broadcast_shapes(q0.shape[:-1], q1.shape[:-1], t.shape)
    q0 = np.broadcast_to(q0, shape + (4,))
    q1 = np.broadcast_to(q1, shape + (4,))
    t = np.broadcast_to(t, shape)
    if shortest:
        q1 = np.where((np.sum(q0 * q1, axis=-1) < 0)[..., None], -q1, q1)
    conj = q0 * np.array([-1, -1, -1, 1.0])
    d = hamilton(conj, q1)
    v = d[..., :3]
    s = np.linalg.norm(v, axis=-1)
    half = np.arctan2(s, d[..., 3])
    k = np.divide(v, s[..., None], out=np.zeros_like(v), where=s[..., None] > 0)
    p = np.concatenate([k * np.sin(t * half)[..., None], np.cos(t * half)[..., None]], axis=-1)
    return hamilton(q0, p)


def quat_angle(a, b):
    """The angle between a/|a| and b/|b| on the quaternion sphere, signs aligned (the metric of
    the slerp bound): 2 atan2(|a - b|, |a + b|)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    b = np.where((np.sum(a * b, axis=-1) < 0)[..., None], -b, b)
    return 2 * np.arctan2(np.linalg.norm(a - b, axis=-1), np.linalg.norm(a + b, axis=-1))


def assert_within(actual, expected, bound, what):
    """Per-row |actual - expected| <= bound (bound per row), with the worst row in the message."""
    err = np.linalg.norm(np.asarray(actual, np.float64) - np.asarray(expected, np.float64), axis=-1)
    bound = np.broadcast_to(np.asarray(bound, np.float64), err.shape)
    ratio = err / bound
    worst = int(np.argmax(np.where(np.isnan(ratio), np.inf, ratio)))
    assert np.all(np.isfinite(err)) and ratio[worst] <= 1.0, (
        f"{what}: row {worst} error {err[worst]:.3g} > bound {bound[worst]:.3g} "
        f"({ratio[worst]:.3f} of it)")
    return float(ratio[worst])
