"""Every bad call raises what SciPy raises: the same exception class and message."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR, Slerp as SS

from vkrot import Rotation as VR, Slerp as VS

# Each case: a function of (Rotation, Slerp) that must fail.
CASES = [
    lambda R, S: R.from_quat([[1, 2, 3]]),
    lambda R, S: R.from_quat([[1, 2, 3, 4], [0, 0, 0, 0]]),
    lambda R, S: R.from_quat(np.zeros((2, 2, 4))),
    lambda R, S: R.from_matrix(np.eye(4)),
    lambda R, S: R.from_matrix(np.zeros(3)),
    lambda R, S: R.from_rotvec([1, 2]),
    lambda R, S: R.from_rotvec(np.zeros((1, 1, 3))),
    lambda R, S: R.from_mrp([1, 2]),
    lambda R, S: R.from_euler("xyzx", [1, 2, 3, 4]),
    lambda R, S: R.from_euler("", []),
    lambda R, S: R.from_euler("xyY", [1, 2, 3]),
    lambda R, S: R.from_euler("xxy", [1, 2, 3]),
    lambda R, S: R.from_euler("xya", [1, 2, 3]),
    lambda R, S: R.from_euler("xy", [1, 2, 3]),
    lambda R, S: R.from_euler("xy", [[1, 2, 3]]),
    lambda R, S: R.from_euler("xyz", [[[1, 2, 3]]]),
    lambda R, S: R.from_euler("x", [[1, 2]]),
    lambda R, S: R.identity().as_euler("xy"),
    lambda R, S: R.identity().as_euler("xxy"),
    lambda R, S: R.identity().as_euler("xYz"),
    lambda R, S: R.identity().apply([1, 2]),
    lambda R, S: R.identity().apply(np.zeros((2, 2, 3))),
    lambda R, S: R.identity(2).apply([[1, 2, 3]] * 3),
    lambda R, S: R.identity(3).apply(np.zeros((0, 3))),
    lambda R, S: R.identity(2) * R.identity(3),
    lambda R, S: len(R.identity()),
    lambda R, S: R.identity()[0],
    lambda R, S: R.identity().mean(),
    lambda R, S: R.identity(2).mean([1, 2, 3]),
    lambda R, S: R.identity(2).mean([[1, 2]]),
    lambda R, S: R.identity(2).mean([1, -2]),
    lambda R, S: R.align_vectors([1, 2, 3], [1, 2, 3]),
    lambda R, S: R.align_vectors([[1, 2, 3]], [1, 2, 3]),
    lambda R, S: R.align_vectors([[1, 2, 3]], [[1, 2, 3]] * 2),
    lambda R, S: R.align_vectors([[1, 2, 3]] * 2, [[1, 2, 3]] * 2, [1, -1]),
    lambda R, S: R.align_vectors([[1, 2, 3]] * 2, [[1, 2, 3]] * 2, [1, 2, 3]),
    lambda R, S: R.align_vectors([[1, 2, 3]] * 2, [[1, 2, 3]] * 2, [[1, 2]]),
    lambda R, S: R.concatenate([R.identity(), 3]),
    lambda R, S: R.identity(2).__setitem__(0, 3),
    lambda R, S: R.identity().__setitem__(0, R.identity()),
    lambda R, S: R.identity(2)[5],
    lambda R, S: S([0, 1], R.identity()),
    lambda R, S: S([0], R.identity(1)),
    lambda R, S: S([[0, 1]], R.identity(2)),
    lambda R, S: S([0, 1, 2], R.identity(2)),
    lambda R, S: S([0, 0], R.identity(2)),
    lambda R, S: S([0, 1], R.identity(2))(2),
    lambda R, S: S([0, 1], R.identity(2))(-0.5),
    lambda R, S: S([0, 1], R.identity(2))([[0.5]]),
    lambda R, S: R.create_group("C0"),
    lambda R, S: R.create_group("D0"),
    lambda R, S: R.create_group("c3"),
    lambda R, S: R.create_group("C-1"),
    lambda R, S: R.create_group("C3.5"),
    lambda R, S: R.create_group("II"),
    lambda R, S: R.create_group(3),
    lambda R, S: R.create_group("C3", axis=2),
    lambda R, S: R.create_group("C3", axis="xy"),
]


def outcome(fn, R, S):
    try:
        fn(R, S)
    except Exception as e:   # noqa: BLE001 - the class and message are compared
        return type(e), str(e)
    return None, None


@pytest.mark.parametrize("case", range(len(CASES)))
def test_same_error_as_scipy(case):
    expected = outcome(CASES[case], SR, SS)
    assert expected[0] is not None, "the case must fail in SciPy"
    got = outcome(CASES[case], VR, VS)
    assert issubclass(got[0], expected[0]) if got[0] else False, (got, expected)
    assert got[1] == expected[1]


def test_mul_with_a_non_rotation_is_a_type_error():
    with pytest.raises(TypeError):
        VR.identity() * 3
    with pytest.raises(TypeError):
        VR.identity() * np.eye(3)
