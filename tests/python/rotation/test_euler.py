"""Euler angles, all 12 sequences, intrinsic and extrinsic, against SciPy (numpy float64)."""

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR

from vkrot import Rotation as VR

from conftest import DOUBLE, angle_diff, edge_quats, random_quats, same_rotation

BASES = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"]
SEQUENCES = BASES + [s.upper() for s in BASES]

# Near a gimbal lock the middle angle is arccos(x) with x within rounding of +-1: an error of
# 1e-16 in x moves it by ~1.5e-8 rad, so there the bound is sqrt-of-epsilon sized.
GIMBAL_MIDDLE = 1e-7


def record(fn):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = fn()
    return out, [str(w.message) for w in caught if issubclass(w.category, UserWarning)]


@pytest.mark.parametrize("seq", SEQUENCES)
@pytest.mark.parametrize("degrees", [False, True])
def test_random_both_ways(seq, degrees):
    q = random_quats(1000, 11)
    v, s = VR.from_quat(q), SR.from_quat(q)
    angles = s.as_euler(seq, degrees=degrees)
    scale = np.pi / 180 if degrees else 1.0
    assert angle_diff(v.as_euler(seq, degrees=degrees) * scale, angles * scale) < 1e-13
    assert same_rotation(VR.from_euler(seq, angles, degrees=degrees).as_quat(),
                         SR.from_euler(seq, angles, degrees=degrees).as_quat()) < DOUBLE


@pytest.mark.parametrize("seq", SEQUENCES)
def test_edge_rotations(seq):
    q = edge_quats()
    (vang, vwarn), (sang, swarn) = (record(lambda: VR.from_quat(q).as_euler(seq)),
                                    record(lambda: SR.from_quat(q).as_euler(seq)))
    assert vwarn == swarn
    assert angle_diff(vang[:, [0, 2]], sang[:, [0, 2]]) < 1e-6
    assert angle_diff(vang[:, 1], sang[:, 1]) < GIMBAL_MIDDLE
    # Whatever the angles, they are the same rotation.
    assert same_rotation(VR.from_euler(seq, vang).as_quat(), q / np.linalg.norm(
        q, axis=1)[:, None]) < 1e-7


@pytest.mark.parametrize("seq", SEQUENCES)
def test_gimbal_lock_matches_scipy(seq):
    symmetric = seq[0].lower() == seq[2].lower()
    for middle in ([0.0, np.pi] if symmetric else [np.pi / 2, -np.pi / 2]):
        angles = np.array([[0.3, middle, 0.2], [-2.0, middle, 1.1], [0.1, middle + 3e-8, 0.4],
                           [2.5, middle, -2.9]])
        (vang, vwarn), (sang, swarn) = (record(lambda: VR.from_euler(seq, angles).as_euler(seq)),
                                        record(lambda: SR.from_euler(seq, angles).as_euler(seq)))
        assert len(swarn) > 0 and vwarn == swarn, (vwarn, swarn)
        np.testing.assert_array_equal(vang[:, 2], 0.0)         # SciPy: the third angle is 0
        assert angle_diff(vang[:, 0], sang[:, 0]) < 1e-6
        assert angle_diff(vang[:, 1], sang[:, 1]) < GIMBAL_MIDDLE
        assert same_rotation(VR.from_euler(seq, vang).as_quat(),
                             SR.from_euler(seq, angles).as_quat()) < 1e-7


def test_single_and_short_sequences():
    for seq, angles in (("x", 0.5), ("x", [0.5]), ("x", [[0.5]]), ("Z", [0.1, 0.2]),
                        ("xy", [1.0, 2.0]), ("YZ", [[1.0, 2.0], [0.3, 0.4]]),
                        ("zyx", [10, 20, 30])):
        v, s = VR.from_euler(seq, angles), SR.from_euler(seq, angles)
        assert v.single == s.single
        assert v.as_quat().shape == s.as_quat().shape
        np.testing.assert_allclose(v.as_quat(), s.as_quat(), rtol=0, atol=DOUBLE)
    np.testing.assert_allclose(VR.from_euler("xyz", [90, 0, 0], degrees=True).as_quat(),
                               [np.sqrt(0.5), 0, 0, np.sqrt(0.5)], atol=DOUBLE)
    assert VR.from_euler("zxy", [1, 2, 3]).as_euler("zxy").shape == (3,)
    assert VR.from_euler("zxy", [[1, 2, 3]]).as_euler("zxy").shape == (1, 3)
