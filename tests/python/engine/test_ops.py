"""Each array operation against a float64 numpy reference on the same float32 inputs, on every
backend, with the documented bounds as tolerances (conftest.py)."""

import numpy as np
import pytest

from conftest import (DESKEW_ROTATION, EPS, ROTATE_EPS, SLERP_ANGLE, SLERP_NORM_EPS, apply,
                      assert_within, axis_angle_quat, hamilton, quat_angle, quat_matrix, rng,
                      random_quats, slerp_ref)

N = 5000  # above the small-call batching threshold on every backend, a few ms each


def points(n=N, width=3, seed=0, scale=10.0):
    p = (rng(seed).normal(size=(n, width)) * scale).astype(np.float32)
    return p


def rotate_bound(p):
    return ROTATE_EPS * EPS * np.linalg.norm(np.asarray(p, np.float64)[:, :3], axis=1) + 1e-30


@pytest.mark.parametrize("width", [3, 4])
def test_rotate_uniform(engine, width):
    p = points(width=width)
    before = p.copy()
    q = np.array([0.3, -0.5, 0.2, 0.75])
    q32 = (q / np.linalg.norm(q)).astype(np.float32)  # what the engine gets, then normalised
    out = engine.rotate(p, q)
    assert out is p
    assert_within(p[:, :3], apply(quat_matrix(q32), before[:, :3]), rotate_bound(before), "rotate")
    if width == 4:
        np.testing.assert_array_equal(p[:, 3], before[:, 3])  # w copied through


def test_rotate_wxyz_order(engine):
    p = points()
    q = np.array([0.3, -0.5, 0.2, 0.75])  # x, y, z, w
    a = engine.rotate(p.copy(), q, order="xyzw")
    b = engine.rotate(p.copy(), q[[3, 0, 1, 2]], order="wxyz")
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("width", [3, 4])
def test_rotate_per_point(engine, width):
    p = points(width=width)
    before = p.copy()
    q = random_quats(N).astype(np.float32)
    engine.rotate(p, q)
    assert_within(p[:, :3], apply(quat_matrix(q), before[:, :3]), rotate_bound(before),
                  "per-point rotate")


def test_rotate_per_point_float64_quats_wxyz(engine):
    p = points()
    before = p.copy()
    q = random_quats(N, seed=3)  # float64, converted to float32 by the binding
    engine.rotate(p, q[:, [3, 0, 1, 2]], order="wxyz")
    assert_within(p, apply(quat_matrix(q.astype(np.float32)), before), rotate_bound(before),
                  "per-point rotate, wxyz")


def test_rotate_into_out(engine):
    p = points()
    before = p.copy()
    out = np.empty_like(p)
    q = np.array([0, 0, np.sin(0.4), np.cos(0.4)])
    r = engine.rotate(p, q, out=out)
    assert r is out
    np.testing.assert_array_equal(p, before)  # input untouched
    assert_within(out, apply(quat_matrix(q.astype(np.float32)), before), rotate_bound(before),
                  "rotate out=")


def test_rotate_copy_converts(engine):
    p = points().astype(np.float16)[::2]  # another dtype and strides
    before = p.copy()
    q = np.array([0.1, 0.2, 0.3, 0.9])
    r = engine.rotate(p, q, copy=True)
    assert r.dtype == np.float32 and r.flags.c_contiguous and r.shape == p.shape
    np.testing.assert_array_equal(p, before)  # the input is never modified with copy=True
    src = before.astype(np.float32)
    assert_within(r, apply(quat_matrix((q / np.linalg.norm(q)).astype(np.float32)), src),
                  rotate_bound(src), "rotate copy=True")


def test_rotate_axis_angle(engine):
    p = points()
    before = p.copy()
    axis, angle = np.array([1.0, -2.0, 0.5]), 2.1
    engine.rotate_axis_angle(p, axis, angle)
    assert_within(p, apply(quat_matrix(axis_angle_quat(axis, angle)), before),
                  rotate_bound(before), "rotate_axis_angle")


def test_rotate_axis_angle_per_point(engine):
    p = points()
    before = p.copy()
    g = rng(4)
    rows = np.concatenate([g.normal(size=(N, 3)), g.uniform(-4, 4, size=(N, 1))], axis=1)
    rows[7] = [0, 0, 0, 0]  # zero axis, zero angle: unchanged
    engine.rotate_axis_angle(p, rows)
    r32 = rows.astype(np.float32).astype(np.float64)
    m = quat_matrix(axis_angle_quat(r32[:, :3], r32[:, 3]))
    assert_within(p, apply(m, before), rotate_bound(before), "rotate_axis_angle per point")
    np.testing.assert_array_equal(p[7], before[7])
    # axis (N, 3) with angle (N,) is the same call.
    q = before.copy()
    engine.rotate_axis_angle(q, rows[:, :3], rows[:, 3])
    np.testing.assert_array_equal(p, q)


def test_rotate_rotvec(engine):
    p = points()
    before = p.copy()
    rv = np.array([0.3, -1.2, 2.0])
    engine.rotate_rotvec(p, rv)
    angle = np.linalg.norm(rv)
    assert_within(p, apply(quat_matrix(axis_angle_quat(rv, angle)), before), rotate_bound(before),
                  "rotate_rotvec")
    # Per point, a zero vector is the identity.
    p2 = before.copy()
    rvs = rng(5).normal(size=(N, 3))
    rvs[3] = 0
    engine.rotate_rotvec(p2, rvs)
    ax = rvs.astype(np.float32).astype(np.float64)
    ang = np.linalg.norm(rvs, axis=1).astype(np.float32).astype(np.float64)
    assert_within(p2, apply(quat_matrix(axis_angle_quat(ax, ang)), before), rotate_bound(before),
                  "rotate_rotvec per point")
    np.testing.assert_array_equal(p2[3], before[3])


def check_slerp(out, expected):
    assert out.dtype == np.float32 and out.shape == expected.shape
    angle = quat_angle(out, expected)
    assert np.max(angle) <= SLERP_ANGLE, f"slerp angle error {np.max(angle):.3g} rad"
    norm_err = np.abs(np.linalg.norm(out.astype(np.float64), axis=1) - 1)
    assert np.max(norm_err) <= SLERP_NORM_EPS * EPS


def test_slerp_elementwise(engine):
    q0 = random_quats(N, 6).astype(np.float32)
    q1 = random_quats(N, 7).astype(np.float32)
    t = rng(8).uniform(-0.5, 1.5, size=N).astype(np.float32)
    out = engine.slerp(q0, q1, t)
    check_slerp(out, slerp_ref(q0, q1, t))
    # wxyz in and out: the same quaternions reordered.
    w = engine.slerp(q0[:, [3, 0, 1, 2]], q1[:, [3, 0, 1, 2]], t, order="wxyz")
    np.testing.assert_array_equal(w, out[:, [3, 0, 1, 2]])


def test_slerp_direct_path(engine):
    q0 = random_quats(N, 9).astype(np.float32)
    q1 = random_quats(N, 10).astype(np.float32)
    q1 = np.where((np.sum(q0 * q1, axis=1) < 0)[:, None], -q1, q1)  # direct arcs up to pi/2
    q1[: N // 2] *= -1  # ... and their antipodes: "shortest" and "direct" differ there
    t = rng(11).uniform(0, 1, size=N).astype(np.float32)
    d = engine.slerp(q0, q1, t, path="direct")
    s = engine.slerp(q0, q1, t, path="shortest")
    check_slerp(s, slerp_ref(q0, q1, t, shortest=True))
    ok = np.sum(q0.astype(np.float64) * q1, axis=1) >= 0  # the direct bound's domain
    check_slerp(d[ok], slerp_ref(q0[ok], q1[ok], t[ok], shortest=False))


def test_slerp_one_pair_many_t(engine):
    q0 = np.array([0.0, 0.0, 0.0, 1.0])
    q1 = np.array([0.2, -0.4, 0.6, 0.5])
    t = np.linspace(-0.5, 1.5, 3001)
    out = engine.slerp(q0, q1, t)
    assert out.shape == (3001, 4)
    check_slerp(out, slerp_ref(q0, q1, t.astype(np.float32)))


def test_slerp_into_q0(engine):
    q0 = random_quats(N, 12).astype(np.float32)
    q1 = random_quats(N, 13).astype(np.float32)
    t = np.full(N, 0.25, np.float32)
    expected = engine.slerp(q0, q1, t)
    r = engine.slerp(q0, q1, 0.25, out=q0)  # scalar t, in place
    assert r is q0
    np.testing.assert_array_equal(q0, expected)


def test_compose(engine):
    a = random_quats(N, 14).astype(np.float32)
    b = random_quats(N, 15).astype(np.float32)
    out = engine.compose(a, b)
    ref = hamilton(a, b)
    bound = 4 * EPS * np.linalg.norm(a.astype(np.float64), axis=1) * np.linalg.norm(b, axis=1)
    assert np.max(np.abs(out - ref) / bound[:, None]) <= 1.0
    # One b for all, and wxyz.
    one = np.array([0.1, 0.7, -0.2, 0.6], np.float32)
    o1 = engine.compose(a, one)
    ref1 = hamilton(a, one)
    assert np.max(np.abs(o1 - ref1) / (bound[:, None] / np.linalg.norm(b, axis=1)[:, None]
                                       * np.linalg.norm(one))) <= 1.0
    w = engine.compose(a[:, [3, 0, 1, 2]], one[[3, 0, 1, 2]], order="wxyz")
    np.testing.assert_array_equal(w, o1[:, [3, 0, 1, 2]])
    # In place into a.
    expected = engine.compose(a, b)
    assert engine.compose(a, b, out=a) is a
    np.testing.assert_array_equal(a, expected)


def test_compose_matches_sequential_rotation(engine):
    # (a.b) applied = a applied after b: the convention of SciPy's r_a * r_b.
    a = random_quats(1, 16)[0]
    b = random_quats(1, 17)[0]
    ab = engine.compose(a.astype(np.float32)[None], b.astype(np.float32))[0]
    p = points(100)
    seq = engine.rotate(engine.rotate(p.copy(), b), a)
    once = engine.rotate(p.copy(), ab)
    assert np.max(np.abs(seq - once)) <= 40 * EPS * np.max(np.abs(p))


def rigid_bound(p, t):
    return (ROTATE_EPS * EPS * np.linalg.norm(np.asarray(p, np.float64), axis=1)
            + EPS * np.linalg.norm(t) + 1e-30)


def test_transform_matrix_and_pair(engine):
    p = points()
    before = p.copy()
    q = np.array([0.3, 0.1, -0.6, 0.7])
    q /= np.linalg.norm(q)
    r = quat_matrix(q)
    t = np.array([10.0, -3.5, 100.25])
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = t
    engine.transform(p, m)
    assert_within(p, apply(r, before) + t, rigid_bound(before, t), "transform (4, 4)")
    for pose, order in [((r, t), "xyzw"), ((q, t), "xyzw"), ((q[[3, 0, 1, 2]], t), "wxyz"),
                        ([r, list(t)], "xyzw")]:
        p2 = before.copy()
        engine.transform(p2, pose, order=order)
        assert_within(p2, apply(r, before) + t, rigid_bound(before, t), f"transform {order}")


def test_transform_center(engine):
    p = points()
    before = p.copy()
    q = np.array([0, 0, np.sin(0.6), np.cos(0.6)])
    c = np.array([5.0, -2.0, 1.0])
    t = np.array([0.5, 0.0, -1.0])
    engine.transform(p, (q, t), center=c)
    expected = apply(quat_matrix(q), before - c) + c + t
    tn = np.linalg.norm(c - apply(quat_matrix(q), c[None])[0] + t)
    assert_within(p, expected, rigid_bound(before, tn) + ROTATE_EPS * EPS * np.linalg.norm(c),
                  "transform center=")


def test_deskew(engine):
    n = N
    p = points(n)
    before = p.copy()
    times = np.linspace(100.0, 100.1, n)  # seconds: tau from 0 to 1, in double
    q0 = np.array([0.0, 0.0, 0.05, 1.0])
    q1 = np.array([0.02, -0.01, 0.2, 1.0])
    t0, t1 = np.array([1.0, 2.0, 0.0]), np.array([1.5, 2.2, -0.1])
    engine.deskew(p, times, (q0, t0), (q1, t1))
    # T0, T1 = the min and max of times; tau in double, then float32, as the binding does.
    tau = ((times - times.min()) / (times.max() - times.min())).astype(np.float32).astype(np.float64)
    rq = slerp_ref(q0, q1, tau)
    expected = apply(quat_matrix(rq), before) + t0 + tau[:, None] * (t1 - t0)
    bound = ((DESKEW_ROTATION + (ROTATE_EPS + 0.5) * EPS) * np.linalg.norm(before, axis=1)
             + 1.5 * EPS * np.linalg.norm(t0) + 2 * EPS * np.abs(tau) * np.linalg.norm(t1 - t0))
    assert_within(p, expected, bound, "deskew")
    # time_range: tau from -0.5 to 1.5 (extrapolation) and rotate_only.
    p2 = before.copy()
    engine.deskew(p2, times, (q0, t0), (q1, t1), time_range=(100.025, 100.075), rotate_only=True)
    tau2 = ((times - 100.025) / (100.075 - 100.025)).astype(np.float32).astype(np.float64)
    expected2 = apply(quat_matrix(slerp_ref(q0, q1, tau2)), before)
    assert_within(p2, expected2,
                  (DESKEW_ROTATION + ROTATE_EPS * EPS) * np.linalg.norm(before, axis=1) + 1e-30,
                  "deskew rotate_only")


def test_stats_and_describe(engine):
    s0 = engine.stats()
    engine.rotate(points(10), [0, 0, 0, 1])
    s1 = engine.stats()
    assert s1["calls"] == s0["calls"] + 1
    assert s1["bytes_in"] >= s0["bytes_in"]
    assert set(s1) >= {"calls", "submits", "calls_per_submit", "bytes_in", "bytes_out",
                       "queue_waits", "staging_bytes", "peak_staging_bytes"}
    words = {"vulkan": "Vulkan", "cpu-fast": "CPU fast path", "cpu": "CPU reference"}
    assert engine.describe().startswith(words[engine.backend])


def test_help_explains_conventions_and_bounds():
    import vkrot
    doc = vkrot.Engine.rotate.__doc__
    for words in ["xyzw", "wxyz", "IN PLACE", "q p q^-1", "normalised", "8 FLT_EPSILON |p|",
                  "copy=True", "float64"]:
        assert words in doc, words
    assert "4e-7 rad" in vkrot.Engine.slerp.__doc__
    assert "8 FLT_EPSILON |p| + FLT_EPSILON |t|" in vkrot.Engine.transform.__doc__
    assert vkrot.Future.result.__doc__.startswith("result(timeout=None)")
