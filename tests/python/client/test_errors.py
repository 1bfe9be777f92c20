"""Bad input: shapes and dtypes are refused by the client before anything is sent (ValueError,
TypeError naming the argument); values only the server checks come back as
vkrot.ServiceError(INVALID_ARGUMENT) with the server's message naming the field. The server stays
up throughout (the next call works)."""

import grpc
import numpy as np
import pytest

import vkrot
from vkrot.v1 import rotation_pb2 as pb

POINTS = np.ones((10, 3), np.float32)
ID = dict(quaternion=[0, 0, 0, 1], order="xyzw")


@pytest.mark.parametrize("points, error, words", [
    (np.ones((10, 3), np.int32), TypeError, "int32"),
    (np.ones((10, 3), np.float16), TypeError, "float16"),
    (np.ones((10, 5), np.float32), ValueError, "(N, 3) or (N, 4)"),
    (np.ones(30, np.float32), ValueError, "(N, 3) or (N, 4)"),
    (np.ones((10, 4), np.float64), ValueError, "float64"),
])
def test_points_dtype_and_shape(unix_client, points, error, words):
    with pytest.raises(error, match=None) as e:
        unix_client.rotate(points, **ID)
    assert words in str(e.value) and "points" in str(e.value)


def test_rotation_arguments(unix_client):
    c = unix_client
    with pytest.raises(ValueError, match="order"):
        c.rotate(POINTS, quaternion=[0, 0, 0, 1])
    with pytest.raises(ValueError, match="order must be"):
        c.rotate(POINTS, quaternion=[0, 0, 0, 1], order="wxzy")
    with pytest.raises(ValueError, match="exactly one rotation"):
        c.rotate(POINTS)
    with pytest.raises(ValueError, match="exactly one rotation"):
        c.rotate(POINTS, quaternion=[0, 0, 0, 1], order="xyzw", axis=[0, 0, 1], angle=1.0)
    with pytest.raises(ValueError, match=r"quaternion must have shape \(4,\)"):
        c.rotate(POINTS, quaternion=[0, 0, 1], order="xyzw")
    with pytest.raises(ValueError, match="quaternion has 9 rows but there are 10 points"):
        c.rotate(POINTS, quaternion=np.ones((9, 4), np.float32), order="xyzw")
    with pytest.raises(ValueError, match="needs angle"):
        c.rotate(POINTS, axis=[0, 0, 1])
    with pytest.raises(ValueError, match="times must have shape"):
        c.deskew(POINTS, np.zeros(9, np.float32), vkrot.Pose(), vkrot.Pose(), 0.0, 1.0)
    with pytest.raises(TypeError, match="uint32 nanoseconds"):
        c.deskew(POINTS, np.zeros(10, np.int64), vkrot.Pose(), vkrot.Pose(), 0.0, 1.0)
    with pytest.raises(ValueError, match="q1 has 3 rows but q0 has 2"):
        c.slerp(np.ones((2, 4)), np.ones((3, 4)), [0.5, 0.5], order="xyzw")
    with pytest.raises(ValueError, match="4x4 matrix carries the translation"):
        vkrot.Pose(matrix=np.eye(4), translation=[1, 2, 3])


def server_refuses(call, *words):
    """The call is INVALID_ARGUMENT and the server's message has each of `words`."""
    with pytest.raises(vkrot.ServiceError) as e:
        call()
    assert e.value.code == grpc.StatusCode.INVALID_ARGUMENT, e.value
    assert e.value.message, "the server's message is empty"
    for word in words:
        assert word in e.value.message.lower(), e.value.message
    return e.value


def test_values_the_server_refuses(client):
    server_refuses(lambda: client.rotate(POINTS, quaternion=[0, 0, 0, 0], order="wxyz"), "quaternion")
    server_refuses(lambda: client.rotate(POINTS, quaternion=[0, np.nan, 0, 1], order="xyzw"), "quaternion")
    server_refuses(lambda: client.rotate(POINTS, axis=[0, 0, 0], angle=1.0), "axis")
    server_refuses(lambda: client.rotate(POINTS, matrix=2 * np.eye(3)), "matrix")
    server_refuses(lambda: client.rotate(POINTS, euler="xxy", angles=[0, 0, 0]), "xxy")
    server_refuses(lambda: client.deskew(POINTS, np.zeros(10, np.float32), vkrot.Pose(), vkrot.Pose(),
                                         1.0, 1.0), "time")
    server_refuses(lambda: client.transform(POINTS, vkrot.Pose(quaternion=[0, 0, 0, 0], order="xyzw")),
                   "quaternion")
    error = server_refuses(lambda: client.slerp([0, 0, 0, 0], [0, 0, 0, 1], [0.5], order="xyzw"))
    assert str(error).startswith("Slerp: INVALID_ARGUMENT: ")
    # Still serving.
    np.testing.assert_array_equal(client.rotate(POINTS, **ID), POINTS)


def test_malformed_payloads(client):
    """Requests the client never makes, sent raw: the server names the field."""
    q = pb.Quaternion(order=pb.QUAT_ORDER_XYZW, components=[0, 0, 0, 1])
    bad = [
        pb.RotateRequest(points=pb.Points(layout=pb.POINT_LAYOUT_XYZ_F32, data=b"\0" * 13), quaternion=q),
        pb.RotateRequest(points=pb.Points(layout=pb.POINT_LAYOUT_UNSPECIFIED, data=b"\0" * 12), quaternion=q),
        pb.RotateRequest(points=pb.Points(layout=pb.POINT_LAYOUT_XYZ_F32, data=b"\0" * 12),
                         quaternion=pb.Quaternion(order=pb.QUAT_ORDER_UNSPECIFIED, components=[0, 0, 0, 1])),
        pb.RotateRequest(points=pb.Points(layout=pb.POINT_LAYOUT_XYZ_F32, data=b"\0" * 12),
                         quaternion=pb.Quaternion(order=pb.QUAT_ORDER_XYZW, components=[0, 0, 1])),
        pb.RotateRequest(points=pb.Points(layout=pb.POINT_LAYOUT_XYZ_F32, data=b"\0" * 24),
                         per_point_quaternions=pb.PerPointQuaternions(order=pb.QUAT_ORDER_XYZW,
                                                                      data=b"\0" * 16)),
        pb.RotateRequest(points=pb.Points(layout=pb.POINT_LAYOUT_XYZ_F32, data=b"\0" * 12)),
    ]
    for request in bad:
        server_refuses(lambda: client._call("Rotate", request))
    np.testing.assert_array_equal(client.rotate(POINTS, **ID), POINTS)
