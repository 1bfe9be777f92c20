"""vkrot.Client against a real `vkrot serve` (conftest.py), every result compared with the
float64 numpy references in quat_reference.py, computed from the same float32 inputs.

Tolerances (DESIGN.md's float32 budget): rotation 8 eps |p| per point with one rotation, 16 eps
|p| with per-point rotations (normalised in float on the device); translations add 4 eps of the
magnitudes involved; slerp 1.5e-6 per component (angle error 4e-7 rad plus | |q| - 1 | <= 4 eps);
compose 8 eps |a| |b|.
"""

import os

import grpc
import numpy as np
import pytest

import quat_reference as ref
import vkrot

EPS = ref.EPS32
ORDERS = ["xyzw", "wxyz"]


def cloud(n, seed, columns=3, dtype=np.float32, scale=10.0):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-scale, scale, size=(n, columns))).astype(dtype)


def assert_points(out, expected, points, factor=8.0, extra=0.0):
    """out (float32/64) within factor eps |p| (+ extra per point) of the float64 expectation."""
    out64 = np.asarray(out, dtype=np.float64)[:, :3]
    size = np.linalg.norm(np.asarray(points, dtype=np.float64)[:, :3], axis=1)
    err = np.linalg.norm(out64 - expected, axis=1)
    bound = factor * EPS * size + extra + 1e-30
    worst = int(np.argmax(err / bound))
    assert np.all(err <= bound), (f"point {worst}: error {err[worst]:.3g} > {bound[worst]:.3g} "
                                  f"(max error {err.max():.3g})")


class StubSpy:
    """Wraps a client's stub and records which RPCs it made."""

    def __init__(self, stub):
        self._stub = stub
        self.calls = []

    def __getattr__(self, name):
        self.calls.append(name)
        return getattr(self._stub, name)


def spy(client):
    client._stub = StubSpy(client._stub)
    return client._stub


# -- information ---------------------------------------------------------------------------

def test_info(unix_client, tcp_client):
    info = unix_client.info()
    assert info["version"] and info["backend"] in ("vulkan", "cpu-fast", "cpu")
    assert info["backend"] == os.environ.get("VKROT_TEST_BACKEND", info["backend"])
    assert info["limits"]["max_message_bytes"] >= 4_194_304 + 4096  # an OS1-128 frame and more
    assert info["limits"]["max_queue_bytes"] > 0
    assert info["shared_memory"] is True
    assert tcp_client.info()["shared_memory"] is False
    unix_client.ping()


# -- Rotate --------------------------------------------------------------------------------

@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("layout", ["xyz32", "xyzw32", "xyz64"])
def test_rotate_quaternion(client, order, layout):
    columns, dtype = {"xyz32": (3, np.float32), "xyzw32": (4, np.float32), "xyz64": (3, np.float64)}[layout]
    points = cloud(5000, 1, columns, dtype)
    q_xyzw = np.array([0.3, -0.5, 0.2, 0.8])  # not unit: the server normalises
    out = client.rotate(points, quaternion=ref.from_xyzw(q_xyzw, order), order=order)
    assert out.dtype == dtype and out.shape == points.shape
    assert_points(out, ref.apply(ref.quat_matrix(q_xyzw), points), points)
    if columns == 4:
        np.testing.assert_array_equal(out[:, 3], points[:, 3])  # w copied through


def test_rotate_axis_angle_matrix_euler(client):
    points = cloud(3000, 2)
    axis, angle = np.array([1.0, 2.0, -0.5]), 0.7
    out = client.rotate(points, axis=axis, angle=angle)
    assert_points(out, ref.apply(ref.axis_angle_matrix(axis, angle), points), points)

    R = ref.euler_matrix("zyx", [0.4, -0.3, 1.2], True)
    assert_points(client.rotate(points, matrix=R), ref.apply(R, points), points)
    M = np.eye(4)
    M[:3, :3] = R
    assert_points(client.rotate(points, matrix=M), ref.apply(R, points), points)

    for seq, intrinsic in [("zyx", True), ("xyz", False), ("zxz", True), ("yxy", False)]:
        angles = [0.4, -0.3, 1.2]
        out = client.rotate(points, euler=seq, angles=angles, intrinsic=intrinsic)
        assert_points(out, ref.apply(ref.euler_matrix(seq, angles, intrinsic), points), points)


@pytest.mark.parametrize("order", ORDERS)
def test_rotate_per_point(client, order):
    rng = np.random.default_rng(3)
    points = cloud(4000, 3)
    q = (ref.random_quaternions(rng, len(points)) * rng.uniform(0.5, 2.0, (len(points), 1))).astype(np.float32)
    out = client.rotate(points, quaternion=ref.from_xyzw(q, order), order=order)
    assert_points(out, ref.apply(ref.quat_matrix(q.astype(np.float64)), points), points, 16.0)

    axes = rng.normal(size=(len(points), 3)).astype(np.float32)
    angles = rng.uniform(-np.pi, np.pi, len(points)).astype(np.float32)
    out = client.rotate(points, axis=axes, angle=angles)
    assert_points(out, ref.apply(ref.axis_angle_matrix(axes, angles), points), points, 16.0)


def test_float64_far_from_origin(client):
    """Map coordinates near 4e6 m: rotated around an offset, so the error scales with the
    cloud's extent (~170 m here), not with 4e6 (where a float step is 0.25 m)."""
    points = np.array([4.0e6, -3.0e6, 120.0]) + cloud(2000, 4, dtype=np.float64, scale=50.0)
    R = ref.axis_angle_matrix([0.2, 0.1, 1.0], 0.3)
    out = client.rotate(points, matrix=R)
    assert out.dtype == np.float64
    extent = np.linalg.norm(points.max(axis=0) - points.min(axis=0))
    err = np.abs(out - ref.apply(R, points)).max()
    assert err <= 16 * EPS * extent + 1e-9 * 5e6, err


def test_empty_input(client):
    out = client.rotate(np.zeros((0, 3), np.float32), quaternion=[0, 0, 0, 1], order="xyzw")
    assert out.shape == (0, 3) and out.dtype == np.float32


# -- Slerp and Compose ---------------------------------------------------------------------

@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("path", ["shortest", "direct"])
def test_slerp_element_wise(client, order, path):
    rng = np.random.default_rng(5)
    n = 3000
    q0 = ref.random_quaternions(rng, n).astype(np.float32)
    q1 = ref.random_quaternions(rng, n).astype(np.float32)
    t = rng.uniform(-0.25, 1.25, n).astype(np.float32)
    out = client.slerp(ref.from_xyzw(q0, order), ref.from_xyzw(q1, order), t, order=order, path=path)
    assert out.dtype == np.float32 and out.shape == (n, 4)
    expected = ref.slerp(q0, q1, t, shortest=(path == "shortest"))
    np.testing.assert_allclose(ref.to_xyzw(out, order), expected, rtol=0, atol=1.5e-6)


@pytest.mark.parametrize("order", ORDERS)
def test_slerp_arc(client, order):
    q0 = ref.normalize([0.1, 0.2, 0.3, 0.9])
    q1 = ref.normalize([-0.4, 0.1, 0.8, -0.2])  # dot < 0: the shortest path negates q1
    t = np.linspace(-0.5, 1.5, 1001).astype(np.float32)
    out = client.slerp(ref.from_xyzw(q0, order), ref.from_xyzw(q1, order), t, order=order)
    expected = ref.slerp(q0.astype(np.float32), q1.astype(np.float32), t)
    np.testing.assert_allclose(ref.to_xyzw(out, order), expected, rtol=0, atol=1.5e-6)


@pytest.mark.parametrize("order", ORDERS)
def test_compose(client, order):
    rng = np.random.default_rng(6)
    n = 2000
    a = (ref.random_quaternions(rng, n) * 1.5).astype(np.float32)
    b = ref.random_quaternions(rng, n).astype(np.float32)
    bound = 8 * EPS * 1.5 + 1e-7
    out = client.compose(ref.from_xyzw(a, order), ref.from_xyzw(b, order), order=order)
    np.testing.assert_allclose(ref.to_xyzw(out, order), ref.hamilton(a, b), rtol=0, atol=bound)

    one = np.array([0.2, -0.1, 0.5, 0.8])
    out = client.compose(ref.from_xyzw(a, order), ref.from_xyzw(one, order), order=order)
    # b_one is normalised by the server (a Quaternion message); a[i] b is not renormalised.
    np.testing.assert_allclose(ref.to_xyzw(out, order), ref.hamilton(a, ref.normalize(one)), rtol=0, atol=bound)


# -- Transform and Deskew ------------------------------------------------------------------

def test_transform(client):
    points = cloud(3000, 7)
    q = ref.normalize([0.1, 0.7, -0.2, 0.6])
    t = np.array([5.0, -2.0, 0.5])
    R = ref.quat_matrix(q)
    pose = vkrot.Pose(quaternion=ref.from_xyzw(q, "wxyz"), order="wxyz", translation=t)
    tol = dict(factor=16.0, extra=4 * EPS * (np.linalg.norm(t) + 20))
    assert_points(client.transform(points, pose), ref.apply(R, points) + t, points, **tol)

    M = np.eye(4)
    M[:3, :3], M[:3, 3] = R, t
    assert_points(client.transform(points, vkrot.Pose(matrix=M)), ref.apply(R, points) + t, points, **tol)

    c = np.array([1.0, 2.0, 3.0])
    expected = ref.apply(R, points - c) + c + t
    out = client.transform(points, pose, center=c)
    assert_points(out, expected, points, factor=16.0, extra=16 * EPS * (np.linalg.norm(c) + np.linalg.norm(t) + 20))


def deskew_reference(points, s, start, end, t0, t1, rotate_only=False):
    """Per point: tau = (s - t0) / (t1 - t0); R(tau) by slerp of the poses' rotations (xyzw),
    translation linearly."""
    (qa, ta), (qb, tb) = start, end
    tau = (np.asarray(s, np.float64) - t0) / (t1 - t0)
    R = ref.quat_matrix(ref.slerp(qa, qb, tau))
    out = ref.apply(R, points)
    if not rotate_only:
        out += np.asarray(ta) + tau[:, None] * (np.asarray(tb) - np.asarray(ta))
    return out


DESKEW_START = (ref.normalize([0.0, 0.0, 0.0, 1.0]), [0.0, 0.0, 0.0])
DESKEW_END = (ref.normalize([0.0, 0.05, 0.1, 0.99]), [1.2, -0.3, 0.05])


def deskew_poses():
    return (vkrot.Pose(quaternion=DESKEW_START[0], order="xyzw", translation=DESKEW_START[1]),
            vkrot.Pose(quaternion=DESKEW_END[0], order="xyzw", translation=DESKEW_END[1]))


DESKEW_TOL = dict(factor=16.0, extra=2e-6 * 60)  # + tau rounding times the motion and extent


@pytest.mark.parametrize("encoding", ["f32", "f64", "u32ns"])
def test_deskew(client, encoding):
    rng = np.random.default_rng(8)
    n = 4000
    points = cloud(n, 9, scale=40.0)
    start, end = deskew_poses()
    if encoding == "u32ns":
        base, t0, t1 = 1.7e9, 1.7e9 + 0.01, 1.7e9 + 0.11  # unix time: only double holds it
        ns = rng.integers(0, 120_000_000, n, dtype=np.uint32)  # past the end: extrapolated
        s, times, kwargs = base + ns.astype(np.float64) * 1e-9, ns, dict(base_time=base)
    else:
        t0, t1 = 0.25, 0.35
        dtype = np.float32 if encoding == "f32" else np.float64
        times = rng.uniform(0.24, 0.36, n).astype(dtype)
        s, kwargs = times.astype(np.float64), {}
    out = client.deskew(points, times, start, end, t0, t1, **kwargs)
    assert_points(out, deskew_reference(points, s, DESKEW_START, DESKEW_END, t0, t1), points, **DESKEW_TOL)
    out = client.deskew(points, times, start, end, t0, t1, rotate_only=True, **kwargs)
    assert_points(out, deskew_reference(points, s, DESKEW_START, DESKEW_END, t0, t1, True), points,
                  **DESKEW_TOL)


def test_os1_128_frame_in_one_message(make_client):
    """262,144 points xyz + float32 times = 4,194,304 B of payload: past gRPC's default 4 MiB
    limit, within the server's default --max-message-bytes; one unary Deskew."""
    c = make_client(chunk_bytes=8 << 20)
    calls = spy(c)
    n = 262_144
    points = cloud(n, 10, scale=60.0)
    times = np.linspace(0.0, 0.1, n, dtype=np.float32)
    start, end = deskew_poses()
    out = c.deskew(points, times, start, end, 0.0, 0.1)
    assert calls.calls == ["Deskew"]
    assert_points(out, deskew_reference(points, times, DESKEW_START, DESKEW_END, 0.0, 0.1), points,
                  **DESKEW_TOL)


# -- chunked streaming ---------------------------------------------------------------------

def test_streamed_in_chunks(make_client):
    """With 64 KiB chunks, large calls go through the streaming RPCs (Slerp and Compose as
    several calls) and give the reference's results."""
    c = make_client("tcp", chunk_bytes=64 << 10)
    calls = spy(c)
    rng = np.random.default_rng(11)
    n = 50_001  # not a multiple of any chunk
    points = cloud(n, 12)
    q = ref.normalize([0.3, 0.1, -0.6, 0.7])
    assert_points(c.rotate(points, quaternion=q, order="xyzw"), ref.apply(ref.quat_matrix(q), points), points)
    assert calls.calls == ["RotateStream"]

    per_point = ref.random_quaternions(rng, n).astype(np.float32)
    out = c.rotate(points, quaternion=per_point, order="xyzw")
    assert_points(out, ref.apply(ref.quat_matrix(per_point.astype(np.float64)), points), points, 16.0)

    pose = vkrot.Pose(quaternion=q, order="xyzw", translation=[1, 2, 3])
    out = c.transform(points, pose)
    assert_points(out, ref.apply(ref.quat_matrix(q), points) + [1, 2, 3], points, 16.0, 4 * EPS * 20)

    times = rng.uniform(0.0, 0.1, n).astype(np.float32)
    start, end = deskew_poses()
    out = c.deskew(points, times, start, end, 0.0, 0.1)
    assert_points(out, deskew_reference(points, times, DESKEW_START, DESKEW_END, 0.0, 0.1), points,
                  **DESKEW_TOL)
    assert calls.calls == ["RotateStream", "RotateStream", "TransformStream", "DeskewStream"]

    calls.calls.clear()
    q0, q1 = (ref.random_quaternions(rng, 5000).astype(np.float32) for _ in range(2))
    t = rng.uniform(0, 1, 5000).astype(np.float32)
    np.testing.assert_allclose(c.slerp(q0, q1, t, order="xyzw"), ref.slerp(q0, q1, t), atol=1.5e-6)
    np.testing.assert_allclose(c.compose(q0, q1, order="xyzw"), ref.hamilton(q0, q1), atol=8 * EPS)
    per_call = (64 << 10) // 36  # q0, q1 and t: 36 bytes per element
    assert calls.calls.count("Slerp") == -(-5000 // per_call) and "Compose" in calls.calls


def test_unary_limit_and_streaming(small_server):
    """A server limited to 1 MiB: a 2.4 MB unary call is RESOURCE_EXHAUSTED naming the flag to
    raise; the same call in 256 KiB chunks goes through."""
    points = cloud(200_000, 13)
    with vkrot.Client(small_server.unix, timeout=60, chunk_bytes=8 << 20) as c:
        with pytest.raises(vkrot.ServiceError) as e:
            c.rotate(points, quaternion=[0, 0, 0, 1], order="xyzw")
        assert e.value.code == grpc.StatusCode.RESOURCE_EXHAUSTED
        assert "--max-message-bytes" in e.value.message
    with vkrot.Client(small_server.unix, timeout=60, chunk_bytes=256 << 10) as c:
        q = ref.normalize([0.0, 0.6, 0.0, 0.8])
        assert_points(c.rotate(points, quaternion=q, order="xyzw"), ref.apply(ref.quat_matrix(q), points), points)
