"""Numpy arrays to and from the protocol's packed little-endian byte arrays (vkrot/v1/rotation.proto).

Shapes and dtypes are checked here, before anything is sent, with a ValueError or TypeError that
names the argument; values (a zero quaternion, a matrix that is not a rotation, ...) are checked by
the server, whose message comes back in a vkrot.ServiceError.
"""

import numbers

import numpy as np

from .v1 import rotation_pb2 as pb

_QUAT_ORDERS = {"xyzw": pb.QUAT_ORDER_XYZW, "wxyz": pb.QUAT_ORDER_WXYZ}
_SLERP_PATHS = {"shortest": pb.SLERP_PATH_SHORTEST, "direct": pb.SLERP_PATH_DIRECT}


def quat_order(order):
    """The QuatOrder of 'xyzw' or 'wxyz'; any other value (None included) is a ValueError."""
    if order is None:
        raise ValueError("a quaternion needs its component order named: order='xyzw' or order='wxyz'")
    try:
        return _QUAT_ORDERS[order]
    except (KeyError, TypeError):
        raise ValueError(f"order must be 'xyzw' or 'wxyz', not {order!r}") from None


def slerp_path(path):
    """The SlerpPath of 'shortest' or 'direct'."""
    try:
        return _SLERP_PATHS[path]
    except (KeyError, TypeError):
        raise ValueError(f"path must be 'shortest' or 'direct', not {path!r}") from None


def _float_array(value, name):
    a = np.asarray(value)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"{name} must hold real numbers, not {a.dtype}")
    return a


def vector(value, n, name):
    """A sequence of exactly n numbers as a list of Python floats (for repeated double fields)."""
    a = _float_array(value, name)
    if a.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), not {a.shape}")
    return [float(x) for x in a.astype(np.float64)]


def scalar(value, name):
    """One real number as a Python float."""
    if isinstance(value, (numbers.Real, np.floating, np.integer)) and not isinstance(value, bool):
        return float(value)
    a = _float_array(value, name)
    if a.shape != ():
        raise ValueError(f"{name} must be one number, not an array of shape {a.shape}")
    return float(a)


def float32_rows(value, columns, name, count=None):
    """A float array of shape (N, columns), or (N,) when columns is None, as packed little-endian
    float32 (any real dtype is accepted and rounded to float32); N must be count when given."""
    a = _float_array(value, name)
    if columns is None:
        expected, ok = "(N,)", a.ndim == 1
    else:
        expected, ok = f"(N, {columns})", a.ndim == 2 and a.shape[1] == columns
    if not ok:
        raise ValueError(f"{name} must have shape {expected}, not {a.shape}")
    if count is not None and a.shape[0] != count:
        raise ValueError(f"{name} has {a.shape[0]} rows but there are {count} points")
    return np.ascontiguousarray(a, dtype="<f4")


class PointArray:
    """A points argument: float32 (N, 3) -> XYZ_F32, float32 (N, 4) -> XYZW_F32 (w copied
    through), float64 (N, 3) -> XYZ_F64. `array` is the caller's array (written in place on the
    shared-memory path); `wire` is its little-endian contiguous form."""

    def __init__(self, points, name="points"):
        if not isinstance(points, np.ndarray):
            points = np.asarray(points)
        if points.ndim != 2 or points.shape[1] not in (3, 4):
            raise ValueError(f"{name} must have shape (N, 3) or (N, 4), not {points.shape}")
        kind, size = points.dtype.kind, points.dtype.itemsize
        if kind == "f" and size == 4:
            self.layout = pb.POINT_LAYOUT_XYZ_F32 if points.shape[1] == 3 else pb.POINT_LAYOUT_XYZW_F32
            self.wire_dtype = np.dtype("<f4")
        elif kind == "f" and size == 8:
            if points.shape[1] != 3:
                raise ValueError(f"float64 {name} must have shape (N, 3) (the protocol carries float64 "
                                 f"xyz only), not {points.shape}")
            self.layout = pb.POINT_LAYOUT_XYZ_F64
            self.wire_dtype = np.dtype("<f8")
        else:
            raise TypeError(f"{name} must be float32 (N, 3) or (N, 4), or float64 (N, 3), not {points.dtype}")
        self.array = points
        self.count = points.shape[0]
        self.columns = points.shape[1]
        self.stride = self.columns * self.wire_dtype.itemsize
        self._wire = None

    @property
    def wire(self):
        if self._wire is None:
            self._wire = np.ascontiguousarray(self.array, dtype=self.wire_dtype)
        return self._wire

    def message(self, lo, hi):
        """Points [lo, hi) inline."""
        return pb.Points(layout=self.layout, data=self.wire[lo:hi].tobytes())

    def decode(self, data, lo, hi, out):
        """Writes the response bytes for points [lo, hi) into out[lo:hi]; False if their size is wrong."""
        if len(data) != (hi - lo) * self.stride:
            return False
        out[lo:hi] = np.frombuffer(data, dtype=self.wire_dtype).reshape(hi - lo, self.columns)
        return True


def quaternion(value, order, name="quaternion"):
    """One quaternion in the order named, as a Quaternion message (normalised by the server)."""
    return pb.Quaternion(order=quat_order(order), components=vector(value, 4, name))


def euler(sequence, angles, intrinsic):
    """An Euler message: sequence such as 'zyx', three angles in radians."""
    if not isinstance(sequence, str):
        raise TypeError(f"euler must be an axis sequence such as 'zyx', not {sequence!r}")
    if angles is None:
        raise ValueError("euler needs angles=[a, b, c] (radians)")
    return pb.Euler(sequence=sequence, intrinsic=bool(intrinsic), angles=vector(angles, 3, "angles"))


def matrix(value):
    """A row-major 3x3 or 4x4 matrix as a Matrix message."""
    a = _float_array(value, "matrix")
    if a.shape not in ((3, 3), (4, 4), (9,), (16,)):
        raise ValueError(f"matrix must have shape (3, 3) or (4, 4), not {a.shape}")
    return pb.Matrix(row_major=[float(x) for x in a.astype(np.float64).reshape(-1)])


def rotation(quaternion_=None, order=None, axis=None, angle=None, matrix_=None, euler_=None,
             angles=None, intrinsic=True, count=None, per_point=False):
    """The one rotation named by keyword arguments, as (field name, message or PerPoint).

    With per_point, a (count, 4) quaternion array or a (count, 3) axis array with (count,) angles
    gives a PerPoint (sliced per chunk); otherwise quaternions and axes are single ones."""
    given = [k for k, v in (("quaternion", quaternion_), ("axis", axis), ("matrix", matrix_),
                            ("euler", euler_)) if v is not None]
    if len(given) != 1:
        named = ", ".join(given) if given else "none"
        raise ValueError("exactly one rotation must be given: quaternion=, axis= with angle=, matrix= "
                         f"or euler= with angles= (given: {named})")
    if angle is not None and axis is None:
        raise ValueError("angle= goes with axis=")
    if angles is not None and euler_ is None:
        raise ValueError("angles= goes with euler=")
    if quaternion_ is not None:
        q = np.asarray(quaternion_)
        if per_point and q.ndim == 2:
            order_value = quat_order(order)
            data = float32_rows(q, 4, "quaternion", count)
            return "per_point_quaternions", PerPoint(data, lambda d: pb.PerPointQuaternions(
                order=order_value, data=d))
        return "quaternion", quaternion(q, order)
    if order is not None:
        raise ValueError("order= goes with quaternion=")
    if axis is not None:
        if angle is None:
            raise ValueError("axis= needs angle= (radians)")
        a = np.asarray(axis)
        if per_point and a.ndim == 2:
            axes = float32_rows(a, 3, "axis", count)
            angles_ = float32_rows(np.broadcast_to(np.asarray(angle), (a.shape[0],)), None, "angle")
            data = np.ascontiguousarray(np.concatenate([axes, angles_[:, None]], axis=1), dtype="<f4")
            return "per_point_axis_angles", PerPoint(data, lambda d: pb.PerPointAxisAngles(data=d))
        return "axis_angle", pb.AxisAngle(axis=vector(a, 3, "axis"), angle=scalar(angle, "angle"))
    if matrix_ is not None:
        return "matrix", matrix(matrix_)
    return "euler", euler(euler_, angles, intrinsic)


class PerPoint:
    """Per-point rotations: `data` (count, k) little-endian float32, `make` builds the message."""

    def __init__(self, data, make):
        self.data = data
        self.make = make
        self.bytes_per_point = data.shape[1] * 4

    def message(self, lo, hi):
        return self.make(self.data[lo:hi].tobytes())
