"""Euler angles for vkrot.Rotation: all 12 axis sequences, intrinsic (upper case: "XYZ" rotates
about the body's moving axes) and extrinsic (lower case: "xyz" about the fixed axes), in numpy
float64. The conventions, angle ranges and gimbal-lock handling are SciPy 1.10's.
"""

import re
import warnings

import numpy as np

from . import _rotation_math as rm

_AXIS = {"x": 0, "y": 1, "z": 2}

# Within this distance (radians) of 0 or pi the middle angle is a gimbal lock.
_GIMBAL_EPS = 1e-7

GIMBAL_WARNING = ("Gimbal lock detected. Setting third angle to zero since it is not possible "
                  "to uniquely determine all angles.")


def _check_axes(seq):
    """Whether `seq` is intrinsic (upper case); raises ValueError on a bad sequence."""
    intrinsic = re.match(r"^[XYZ]{1,3}$", seq) is not None
    extrinsic = re.match(r"^[xyz]{1,3}$", seq) is not None
    if not (intrinsic or extrinsic):
        raise ValueError("Expected axes from `seq` to be from ['x', 'y', 'z'] or "
                         f"['X', 'Y', 'Z'], got {seq}")
    if any(a == b for a, b in zip(seq, seq[1:])):
        raise ValueError(f"Expected consecutive axes to be different, got {seq}")
    return intrinsic


def _angle_rows(angles, num_axes):
    """(N, num_axes) float64 angles and whether the input was a single rotation."""
    if num_axes == 1:
        if angles.ndim == 0:
            return angles.reshape(1, 1), True
        if angles.ndim == 1:
            return angles[:, None], False
        if angles.ndim == 2 and angles.shape[-1] != 1:
            raise ValueError(f"Expected `angles` parameter to have shape (N, 1), got "
                             f"{angles.shape}.")
        if angles.ndim > 2:
            raise ValueError("Expected float, 1D array, or 2D array for parameter `angles` "
                             f"corresponding to `seq`, got shape {angles.shape}.")
        return angles, False
    if angles.ndim not in (1, 2) or angles.shape[-1] != num_axes:
        raise ValueError("Expected `angles` to be at most 2-dimensional with width equal to "
                         f"number of axes specified, got {angles.shape} for shape")
    if angles.ndim == 1:
        return angles[None, :], True
    return angles, False


def from_euler(seq, angles, degrees):
    """(N, 4) unit quaternions and whether the result is a single rotation."""
    if not isinstance(seq, str) or not 1 <= len(seq) <= 3:
        raise ValueError("Expected axis specification to be a non-empty string of upto 3 "
                         f"characters, got {seq}")
    intrinsic = _check_axes(seq)
    angles = np.asarray(angles, dtype=float)
    if degrees:
        angles = np.deg2rad(angles)
    rows, single = _angle_rows(angles, len(seq))
    result = None
    for column, axis in enumerate(seq.lower()):
        elementary = np.zeros((len(rows), 4))
        elementary[:, _AXIS[axis]] = np.sin(rows[:, column] / 2)
        elementary[:, 3] = np.cos(rows[:, column] / 2)
        if result is None:
            result = elementary
        elif intrinsic:   # about the moving axes: later rotations act first on the body
            result = rm.multiply(result, elementary)
        else:             # about the fixed axes: later rotations are applied after
            result = rm.multiply(elementary, result)
    return result, single


def as_euler(quat, seq, degrees):
    """(N, 3) angles of unit quaternions about the axes of `seq` (Shuster and Markley 2006,
    "General formula for extracting the Euler angles"). Warns (UserWarning) when a rotation is
    in gimbal lock; its third angle is then 0. The middle angle is an arccos: within ~1e-8 rad
    of a lock its rounding error grows to ~sqrt(DBL_EPSILON)."""
    if len(seq) != 3:
        raise ValueError(f"Expected 3 axes, got {seq}.")
    intrinsic = _check_axes(seq)
    # The method is stated for intrinsic sequences; an extrinsic "abc" is the intrinsic "CBA"
    # with the angles reversed.
    axes = seq.lower() if intrinsic else seq.lower()[::-1]
    basis = np.eye(3)
    n1, n2, n3 = (basis[_AXIS[a]] for a in axes)
    sin_l = np.dot(np.cross(n1, n2), n3)
    cos_l = np.dot(n1, n3)
    lam = np.arctan2(sin_l, cos_l)   # 0 for symmetric sequences (zxz), +-pi/2 for the others
    c = np.stack([n2, np.cross(n1, n2), n1])
    turn = np.array([[1, 0, 0], [0, cos_l, sin_l], [0, -sin_l, cos_l]])
    m = c @ rm.to_matrix(quat) @ (c.T @ turn)

    n = len(quat)
    second = np.arccos(np.clip(m[:, 2, 2], -1, 1))
    at_zero = np.abs(second) < _GIMBAL_EPS
    at_pi = np.abs(second - np.pi) < _GIMBAL_EPS
    locked = at_zero | at_pi
    second = second + lam

    first = np.arctan2(m[:, 0, 2], -m[:, 1, 2])
    third = np.arctan2(m[:, 2, 0], m[:, 2, 1])
    # In gimbal lock only the sum (middle angle 0) or difference (pi) of the outer angles is
    # known: the one that ends up third in the caller's sequence is set to 0.
    sum_angle = np.arctan2(m[:, 1, 0] - m[:, 0, 1], m[:, 0, 0] + m[:, 1, 1])
    diff_angle = np.arctan2(m[:, 1, 0] + m[:, 0, 1], m[:, 0, 0] - m[:, 1, 1])
    if intrinsic:
        third = np.where(locked, 0.0, third)
        first = np.where(at_zero, sum_angle, first)
        first = np.where(at_pi & ~at_zero, diff_angle, first)
    else:
        first = np.where(locked, 0.0, first)
        third = np.where(at_zero, sum_angle, third)
        third = np.where(at_pi & ~at_zero, -diff_angle, third)

    # Bring the middle angle into [0, pi] (symmetric) or [-pi/2, pi/2] (the others).
    if axes[0] == axes[2]:
        out_of_range = (second < 0) | (second > np.pi)
    else:
        out_of_range = (second < -np.pi / 2) | (second > np.pi / 2)
    flip = out_of_range & ~locked
    first = np.where(flip, first + np.pi, first)
    second = np.where(flip, 2 * lam - second, second)
    third = np.where(flip, third - np.pi, third)

    angles = np.stack([first, second, third], axis=1).reshape(n, 3)
    angles = np.where(angles < -np.pi, angles + 2 * np.pi, angles)
    angles = np.where(angles > np.pi, angles - 2 * np.pi, angles)
    for _ in range(int(np.count_nonzero(locked))):   # one per locked rotation, as SciPy
        warnings.warn(GIMBAL_WARNING, UserWarning, stacklevel=3)
    if not intrinsic:
        angles = angles[:, ::-1]
    if degrees:
        angles = np.rad2deg(angles)
    return angles
