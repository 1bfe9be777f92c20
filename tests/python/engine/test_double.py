"""(N, 3) float64 points take the far-from-origin double path: coordinates near 4e6 m keep the
documented bound (8.5 eps |p - o| with |p - o| <= |p| / 2 for the run's offset o, plus double
roundings), i.e. sub-millimetre, where a float32 transform errs by decimetres."""

import numpy as np

from conftest import DESKEW_ROTATION, EPS, ROTATE_EPS, apply, quat_matrix, slerp_ref

CENTRE = np.array([4.1e6, -3.9e6, 250.0])
RADIUS = 30.0  # points within +-30 m per axis: |p - o| <= sqrt(3) * 30


def cloud(n=4000, seed=0):
    return CENTRE + np.random.default_rng(seed).uniform(-RADIUS, RADIUS, size=(n, 3))


def bound(p, t=0.0, rotation_eps=ROTATE_EPS + 0.5):
    pn = np.linalg.norm(p, axis=1)
    local = np.minimum(0.5 * pn, np.sqrt(3) * RADIUS)
    return rotation_eps * EPS * local + 8 * np.finfo(np.float64).eps * (3 * pn + 2 * np.linalg.norm(t))


def check(actual, expected, b):
    assert actual.dtype == np.float64
    err = np.linalg.norm(actual - expected, axis=1)
    assert np.all(err <= b), f"worst {np.max(err / b):.3f} of the bound"
    assert np.max(err) < 1e-4  # well under a millimetre at 4e6 m


def test_rotate_far_from_origin(engine):
    p = cloud()
    before = p.copy()
    q = np.array([0.1, -0.2, 0.3, 0.9])
    r = engine.rotate(p, q)
    assert r is p  # in place, float64 stays float64
    check(p, apply(quat_matrix(q), before), bound(before))
    # A float32 transform of the same coordinates is far worse: the double path matters.
    f = engine.rotate(before.astype(np.float32), q)
    assert np.max(np.linalg.norm(f - apply(quat_matrix(q), before), axis=1)) > 0.05


def test_per_point_quats_far_from_origin(engine):
    p = cloud(seed=1)
    before = p.copy()
    q = np.random.default_rng(2).normal(size=(len(p), 4)).astype(np.float32)
    engine.rotate(p, q)
    check(p, apply(quat_matrix(q), before), bound(before))


def test_transform_far_from_origin(engine):
    p = cloud(seed=3)
    before = p.copy()
    q = np.array([0.0, 0.0, np.sin(0.3), np.cos(0.3)])
    t = np.array([-8.2e6, 7.7e6, 10.0])  # moves the cloud back near the origin: exact in double
    out = np.empty_like(p)
    engine.transform(p, (q, t), out=out)
    np.testing.assert_array_equal(p, before)
    check(out, apply(quat_matrix(q), before) + t, bound(before, t))
    engine.rotate_axis_angle(p, [0, 0, 1], 0.6)
    check(p, apply(quat_matrix(q), before), bound(before))


def test_deskew_far_from_origin(engine):
    p = cloud(seed=4)
    before = p.copy()
    times = np.linspace(0.0, 0.1, len(p))
    q0, q1 = np.array([0, 0, 0, 1.0]), np.array([0, 0.01, 0.1, 1.0])
    t0, t1 = np.array([0.0, 0, 0]), np.array([1.0, 0.5, 0])
    engine.deskew(p, times, (q0, t0), (q1, t1))
    tau = (times / 0.1).astype(np.float32).astype(np.float64)
    expected = apply(quat_matrix(slerp_ref(q0, q1, tau)), before) + tau[:, None] * (t1 - t0)
    check(p, expected, bound(before, t1, DESKEW_ROTATION / EPS + ROTATE_EPS + 0.5))


def test_copy_keeps_float64(engine):
    p = cloud(100)[::2]  # not contiguous: converted, still float64
    r = engine.rotate(p, [0, 0, 0, 1.0], copy=True)
    assert r.dtype == np.float64 and r.flags.c_contiguous
    np.testing.assert_allclose(r, p, rtol=0, atol=1e-5)  # float residuals of |r| <= 52 m
