"""The shared-memory path: arrays on a Client.shared_region() are sent by region, offset and
count, rotated in place by the server, with no point bytes on the socket (a Deskew's times
there travel by reference too); over TCP the server
refuses to register a region; the server checks bounds against the region's size."""

import grpc
import numpy as np
import pytest

import quat_reference as ref
import vkrot
from test_client import DESKEW_END, DESKEW_START, DESKEW_TOL, assert_points, cloud, deskew_poses, \
    deskew_reference, spy
from vkrot.v1 import rotation_pb2 as pb


@pytest.mark.parametrize("kind", ["memfd", "shm"])
def test_rotate_in_place(unix_client, kind):
    n = 20_000
    source = cloud(n, 21)
    with unix_client.shared_region(n * 12 + 4096, kind=kind) as region:
        assert region.id != 0
        points = region.array((n, 3), np.float32, offset=4096)
        points[:] = source
        q = ref.normalize([0.2, 0.3, -0.4, 0.8])
        out = unix_client.rotate(points, quaternion=q, order="xyzw")
        assert out is points
        expected = ref.apply(ref.quat_matrix(q), source)
        assert_points(points, expected, source)

        # A slice of the array: only those points move (offset = 4096 + 1000 * 12).
        before = points.copy()
        unix_client.rotate(points[1000:2000], axis=[0, 0, 1], angle=np.pi / 2)
        np.testing.assert_array_equal(points[:1000], before[:1000])
        np.testing.assert_array_equal(points[2000:], before[2000:])
        expected = ref.apply(ref.axis_angle_matrix([0, 0, 1], np.pi / 2), before[1000:2000])
        assert_points(points[1000:2000], expected, before[1000:2000])
    assert region.id == 0


def test_layouts_and_calls_in_place(unix_client):
    n = 5000
    with unix_client.shared_region(n * 24) as region:
        xyzw = region.array((n, 4), np.float32)
        xyzw[:] = cloud(n, 22, columns=4)
        w = xyzw[:, 3].copy()
        source = xyzw.copy()
        R = ref.euler_matrix("zyx", [0.3, 0.2, 0.1], True)
        unix_client.rotate(xyzw, matrix=R)
        assert_points(xyzw, ref.apply(R, source), source)
        np.testing.assert_array_equal(xyzw[:, 3], w)

        far = region.array((n, 3), np.float64)  # the same bytes, now float64 xyz
        far[:] = np.array([4.0e6, -3.0e6, 120.0]) + cloud(n, 23, dtype=np.float64, scale=50.0)
        source = far.copy()
        pose = vkrot.Pose(axis=[0, 0, 1], angle=0.25, translation=[10.0, 0.0, 0.0])
        assert unix_client.transform(far, pose) is far
        expected = ref.apply(ref.axis_angle_matrix([0, 0, 1], 0.25), source) + [10.0, 0.0, 0.0]
        extent = np.linalg.norm(source.max(axis=0) - source.min(axis=0))
        assert np.abs(far - expected).max() <= 16 * ref.EPS32 * extent + 1e-9 * 5e6

        pts = region.array((n, 3), np.float32)
        pts[:] = cloud(n, 24, scale=40.0)
        source = pts.copy()
        times = np.linspace(0.0, 0.1, n, dtype=np.float32)
        start, end = deskew_poses()
        unix_client.deskew(pts, times, start, end, 0.0, 0.1)
        assert_points(pts, deskew_reference(source, times, DESKEW_START, DESKEW_END, 0.0, 0.1), source,
                      **DESKEW_TOL)


class RequestSpy:
    """Wraps a client's stub and keeps the last request of each unary RPC."""

    def __init__(self, stub):
        self._stub = stub
        self.last = {}

    def __getattr__(self, name):
        method = getattr(self._stub, name)

        def call(request, **kwargs):
            self.last[name] = request
            return method(request, **kwargs)
        return call


@pytest.mark.parametrize("encoding", ["f32", "f64", "u32ns"])
def test_deskew_times_by_reference(unix_client, encoding):
    """Times on a region travel by reference too (DeskewRequest.shared_times): no time bytes
    are sent, and the result has the bits of the same times sent inline."""
    n = 6000
    rng = np.random.default_rng(27)
    source = cloud(n, 28, scale=40.0)
    start, end = deskew_poses()
    with unix_client.shared_region(64 + n * 8) as region:
        if encoding == "u32ns":
            base, t0, t1 = 1.7e9, 1.7e9 + 0.01, 1.7e9 + 0.11
            times = region.array(n, np.uint32, offset=64)
            times[:] = rng.integers(0, 120_000_000, n, dtype=np.uint32)
            s, kwargs, expected = base + times.astype(np.float64) * 1e-9, dict(base_time=base), \
                pb.TIME_U32_NANOSECONDS
        else:
            t0, t1 = 0.25, 0.35
            dtype = np.float32 if encoding == "f32" else np.float64
            times = region.array(n, dtype, offset=64)
            times[:] = rng.uniform(0.24, 0.36, n)
            s, kwargs = times.astype(np.float64), {}
            expected = pb.TIME_F32_SECONDS if encoding == "f32" else pb.TIME_F64_SECONDS
        inline = unix_client.deskew(source, times.copy(), start, end, t0, t1, **kwargs)
        spy_ = unix_client._stub = RequestSpy(unix_client._stub)
        by_reference = unix_client.deskew(source, times, start, end, t0, t1, **kwargs)
        request = spy_.last["Deskew"]
        assert request.WhichOneof("times") == "shared_times"
        assert (request.shared_times.region_id, request.shared_times.offset) == (region.id, 64)
        assert request.shared_times.encoding == expected
        np.testing.assert_array_equal(by_reference, inline)
        assert_points(by_reference, deskew_reference(source, s, DESKEW_START, DESKEW_END, t0, t1), source,
                      **DESKEW_TOL)
        # Past the region's end (a count the region cannot hold): OUT_OF_RANGE from the server.
        request.shared_times.offset = 64 + 8
        if encoding != "f64":
            request.shared_times.encoding = pb.TIME_F64_SECONDS
        with pytest.raises(vkrot.ServiceError) as e:
            unix_client._call("Deskew", request)
        assert e.value.code == grpc.StatusCode.OUT_OF_RANGE, e.value
        assert "shared_times" in e.value.message


def test_no_point_bytes_and_per_point_chunks(make_client):
    """Per-point quaternions still travel, in chunks (the stream names successive offsets of
    the region); the points never do."""
    c = make_client(chunk_bytes=16 << 10)
    n = 10_000  # 16 B of quaternion per point: 10 chunks
    rng = np.random.default_rng(25)
    with c.shared_region(n * 12) as region:
        points = region.array((n, 3), np.float32)
        points[:] = source = cloud(n, 26)
        calls = spy(c)
        q = ref.random_quaternions(rng, n).astype(np.float32)
        assert c.rotate(points, quaternion=q, order="xyzw") is points
        assert calls.calls == ["RotateStream"]
        assert_points(points, ref.apply(ref.quat_matrix(q.astype(np.float64)), source), source, 16.0)

        calls.calls.clear()
        points[:] = source
        c.rotate(points, quaternion=[0, 0, 0, 1], order="xyzw")  # one call whatever the size
        assert calls.calls == ["Rotate"]
        np.testing.assert_array_equal(points, source)


def test_refused_over_tcp(tcp_client):
    with pytest.raises(vkrot.ServiceError) as e:
        tcp_client.shared_region(4096)
    assert e.value.code in (grpc.StatusCode.PERMISSION_DENIED, grpc.StatusCode.FAILED_PRECONDITION), e.value
    assert e.value.method == "RegisterRegion"


def test_bounds_and_unregistered(unix_client):
    region = unix_client.shared_region(1200)  # room for 100 xyz float32 points
    outside = [(0, 101), (12, 100), (1188, 2), (2 ** 64 - 12, 1), (0, 2 ** 62)]
    for offset, count in outside:
        request = pb.RotateRequest(shared=pb.SharedPoints(region_id=region.id, offset=offset, count=count,
                                                          layout=pb.POINT_LAYOUT_XYZ_F32),
                                   quaternion=pb.Quaternion(order=pb.QUAT_ORDER_XYZW, components=[0, 0, 0, 1]))
        with pytest.raises(vkrot.ServiceError) as e:
            unix_client._call("Rotate", request)
        assert e.value.code in (grpc.StatusCode.INVALID_ARGUMENT, grpc.StatusCode.OUT_OF_RANGE), (offset, count)
    points = region.array((100, 3))
    points[:] = 1.0
    unix_client.rotate(points, axis=[1, 0, 0], angle=np.pi)  # the whole region is fine
    np.testing.assert_allclose(points, np.tile([1.0, -1.0, -1.0], (100, 1)), atol=1e-6)

    region_id = region.id
    region.close()
    request.shared.region_id, request.shared.offset, request.shared.count = region_id, 0, 1
    with pytest.raises(vkrot.ServiceError) as e:
        unix_client._call("Rotate", request)
    assert e.value.code in (grpc.StatusCode.NOT_FOUND, grpc.StatusCode.INVALID_ARGUMENT), e.value
    # The array outlives the region's registration: it is an ordinary array now, sent inline.
    out = unix_client.rotate(points, axis=[1, 0, 0], angle=np.pi)
    np.testing.assert_allclose(out, 1.0, atol=1e-6)
