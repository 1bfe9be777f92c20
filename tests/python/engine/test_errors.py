"""Every bad input raises the right class, before any work, with a message naming the argument."""

import numpy as np
import pytest

import vkrot


@pytest.fixture
def e(fast_engine):
    return fast_engine


P = np.zeros((8, 3), np.float32)
Q = np.array([0, 0, 0, 1.0])


def pts():
    return P.copy()


def raises(cls, word, fn, *args, **kwargs):
    with pytest.raises(cls) as info:
        fn(*args, **kwargs)
    assert word in str(info.value), f"{word!r} not in {str(info.value)!r}"
    return info.value


@pytest.mark.parametrize("dtype", [np.int32, np.float16, np.int64, np.complex64])
def test_points_dtype_is_type_error(e, dtype):
    err = raises(TypeError, "points", e.rotate, np.zeros((8, 3), dtype), Q)
    assert "copy=True" in str(err)


def test_points_float64_xyzw_is_type_error(e):
    raises(TypeError, "points", e.rotate, np.zeros((8, 4)), Q)
    r = e.rotate(np.ones((8, 4)), Q, copy=True)  # converted to float32
    assert r.dtype == np.float32


def test_points_not_contiguous_is_type_error(e):
    a = np.zeros((16, 3), np.float32)
    err = raises(TypeError, "points", e.rotate, a[::2], Q)
    assert "C-contiguous" in str(err) and "copy=True" in str(err)
    raises(TypeError, "points", e.rotate, np.zeros((3, 8), np.float32).T, Q)
    raises(TypeError, "points", e.rotate, [[1.0, 2.0, 3.0]], Q)  # a list, not an array


@pytest.mark.parametrize("shape", [(8, 5), (8,), (2, 8, 3), (8, 2)])
def test_points_shape(e, shape):
    err = raises(vkrot.InvalidArgumentError, "points", e.rotate, np.zeros(shape, np.float32), Q)
    assert isinstance(err, ValueError) and isinstance(err, vkrot.Error)


def test_read_only_points(e):
    a = pts()
    a.flags.writeable = False
    raises(vkrot.InvalidArgumentError, "read-only", e.rotate, a, Q)
    assert e.rotate(a, Q, out=np.empty_like(a)) is not a  # out= is fine


@pytest.mark.parametrize("quat,word", [(np.zeros(4), "zero"), ([0, 0, np.nan, 1], "finite"),
                                       ([np.inf, 0, 0, 1], "finite"), ([1, 2, 3], "shape"),
                                       (np.ones((7, 4)), "7"), (np.ones((8, 3)), "shape"),
                                       (["a", "b", "c", "d"], "dtype")])
def test_bad_quat(e, quat, word):
    cls = TypeError if word == "dtype" else vkrot.InvalidArgumentError
    err = raises(cls, "quat", e.rotate, pts(), quat)
    assert word in str(err)


def test_order(e):
    err = raises(vkrot.InvalidArgumentError, "order", e.rotate, pts(), Q, order="zyxw")
    assert "xyzw" in str(err) and "wxyz" in str(err)
    raises(vkrot.InvalidArgumentError, "order", e.compose, np.ones((2, 4)), Q, order="XYZW")
    raises(vkrot.InvalidArgumentError, "order", e.slerp, Q, Q, [0.5], order="")


def test_out(e):
    raises(TypeError, "out", e.rotate, pts(), Q, out=np.empty((8, 3)))
    raises(vkrot.InvalidArgumentError, "out", e.rotate, pts(), Q, out=np.empty((9, 3), np.float32))
    raises(TypeError, "out", e.rotate, pts(), Q, out=np.empty((16, 3), np.float32)[::2])
    raises(TypeError, "out", e.rotate, pts(), Q, out=[0] * 24)
    raises(TypeError, "out", e.compose, np.ones((2, 4), np.float32), Q, out=np.empty((2, 4)))
    raises(vkrot.InvalidArgumentError, "out", e.slerp, Q, Q, [0.1, 0.2],
           out=np.empty((3, 4), np.float32))


def test_partial_overlap_rejected_by_the_engine(e):
    buf = np.zeros((9, 3), np.float32)
    with pytest.raises(vkrot.InvalidArgumentError):
        e.rotate(buf[:-1], Q, out=buf[1:])


@pytest.mark.parametrize("matrix,word", [
    (np.diag([2.0, 2.0, 2.0, 1.0]), "pose"),                       # a scale
    (np.diag([1.0, 1.0, -1.0, 1.0]), "pose"),                      # a reflection, det -1
    (np.array([[1, 0.1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]), "pose"),  # shear
    (np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0.5, 0, 0, 1.0]]), "pose"),  # last row
    (np.full((4, 4), np.nan), "pose"),
    (np.eye(3), "pose"),                                           # not 4x4 nor a pair
])
def test_non_rigid_matrix(e, matrix, word):
    raises(vkrot.InvalidArgumentError, word, e.transform, pts(), matrix)


def test_bad_pose_pairs(e):
    raises(vkrot.InvalidArgumentError, "pose[1]", e.transform, pts(), (np.eye(3), [0, 0, np.nan]))
    raises(vkrot.InvalidArgumentError, "pose[0]", e.transform, pts(), (np.zeros(4), [0, 0, 0]))
    raises(vkrot.InvalidArgumentError, "pose[0]", e.transform, pts(), (np.eye(2), [0, 0, 0]))
    raises(vkrot.InvalidArgumentError, "pose", e.transform, pts(), (2 * np.eye(3), [0, 0, 0]))
    raises(vkrot.InvalidArgumentError, "center", e.transform, pts(), np.eye(4), center=[1, 2])


def test_axis_angle_and_rotvec(e):
    raises(vkrot.InvalidArgumentError, "axis", e.rotate_axis_angle, pts(), [0, 0, 0], 1.0)
    raises(vkrot.InvalidArgumentError, "angle", e.rotate_axis_angle, pts(), [0, 0, 1], np.nan)
    raises(vkrot.InvalidArgumentError, "axis", e.rotate_axis_angle, pts(), np.ones((8, 3)))
    raises(vkrot.InvalidArgumentError, "axis", e.rotate_axis_angle, pts(), np.ones((7, 4)))
    raises(vkrot.InvalidArgumentError, "rotvec", e.rotate_rotvec, pts(), np.ones((7, 3)))
    raises(vkrot.InvalidArgumentError, "rotvec", e.rotate_rotvec, pts(), [1, 2])


def test_slerp_and_compose_arguments(e):
    q = np.ones((4, 4), np.float32)
    raises(vkrot.InvalidArgumentError, "path", e.slerp, q, q, np.zeros(4), path="longest")
    raises(vkrot.InvalidArgumentError, "t", e.slerp, q, q, np.zeros(3))
    raises(vkrot.InvalidArgumentError, "q1", e.slerp, q, np.ones((5, 4)), np.zeros(4))
    raises(vkrot.InvalidArgumentError, "q0", e.slerp, np.zeros(4), Q, [0.5])
    raises(vkrot.InvalidArgumentError, "b", e.compose, q, np.ones((3, 4)))
    raises(vkrot.InvalidArgumentError, "b", e.compose, q, np.zeros(4))
    raises(vkrot.InvalidArgumentError, "a", e.compose, np.ones((4, 3)), Q)


def test_deskew_arguments(e):
    pose = np.eye(4)
    raises(vkrot.InvalidArgumentError, "times", e.deskew, pts(), np.zeros(7), pose, pose)
    raises(vkrot.InvalidArgumentError, "times", e.deskew, pts(), np.zeros(8), pose, pose)
    t = np.arange(8.0)
    t[3] = np.nan
    raises(vkrot.InvalidArgumentError, "element 3", e.deskew, pts(), t, pose, pose)
    raises(vkrot.InvalidArgumentError, "time_range", e.deskew, pts(), np.arange(8.0), pose, pose,
           time_range=(1.0, 1.0))
    raises(vkrot.InvalidArgumentError, "start_pose", e.deskew, pts(), np.arange(8.0),
           np.diag([1, 1, 1, 2.0]), pose)
    raises(vkrot.InvalidArgumentError, "end_pose", e.deskew, pts(), np.arange(8.0), pose,
           (Q, [np.nan, 0, 0]))


def test_bad_backend():
    raises(vkrot.InvalidArgumentError, "backend", vkrot.Engine, "gpu")
