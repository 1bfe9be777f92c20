"""Conversions, construction and container semantics against SciPy (numpy float64 paths)."""

import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR

from vkrot import Rotation as VR

from conftest import DOUBLE, edge_quats, random_quats, same_rotation


def close(a, b):
    """Equal up to the rounding of the normalisation (SciPy sums the squares in another order)."""
    assert np.shape(a) == np.shape(b)
    np.testing.assert_allclose(a, b, rtol=0, atol=DOUBLE)


def inputs():
    return np.concatenate([random_quats(2000, 1), edge_quats()])


def test_quat_is_normalised_and_keeps_sign():
    q = inputs() * 3.5
    np.testing.assert_allclose(VR.from_quat(q).as_quat(), SR.from_quat(q).as_quat(),
                               rtol=0, atol=DOUBLE)
    np.testing.assert_allclose(VR.from_quat(q[5]).as_quat(), SR.from_quat(q[5]).as_quat(),
                               rtol=0, atol=DOUBLE)
    assert VR.from_quat(q[5]).as_quat().shape == (4,)
    assert VR(q, normalize=False).as_quat()[0, 0] == q[0, 0]


def test_matrix_both_ways():
    q = inputs()
    m = SR.from_quat(q).as_matrix()
    np.testing.assert_allclose(VR.from_quat(q).as_matrix(), m, rtol=0, atol=DOUBLE)
    assert same_rotation(VR.from_matrix(m).as_quat(), SR.from_matrix(m).as_quat()) < DOUBLE
    assert VR.from_matrix(m[3]).as_matrix().shape == (3, 3)
    # Not orthonormal: SciPy's nearby rotation (Markley's estimate), same value.
    skewed = m[:50] + np.random.default_rng(2).normal(scale=0.05, size=(50, 3, 3))
    np.testing.assert_allclose(VR.from_matrix(skewed).as_quat(), SR.from_matrix(skewed).as_quat(),
                               rtol=0, atol=DOUBLE)
    scaled = np.diag([1.0, 1.0, 2.0])
    np.testing.assert_allclose(VR.from_matrix(scaled).as_matrix(),
                               SR.from_matrix(scaled).as_matrix(), rtol=0, atol=DOUBLE)


@pytest.mark.parametrize("degrees", [False, True])
def test_rotvec_both_ways(degrees):
    q = inputs()
    rv = SR.from_quat(q).as_rotvec(degrees=degrees)
    np.testing.assert_allclose(VR.from_quat(q).as_rotvec(degrees=degrees), rv, rtol=0,
                               atol=DOUBLE * (180 if degrees else 1))
    big = np.random.default_rng(3).normal(scale=4, size=(500, 3))   # angles past 2 pi too
    big = np.concatenate([big, [[0, 0, 0], [1e-9, 0, 0], [0, 0, np.pi], [0, -np.pi, 0]]])
    np.testing.assert_allclose(VR.from_rotvec(big, degrees=degrees).as_quat(),
                               SR.from_rotvec(big, degrees=degrees).as_quat(), rtol=0,
                               atol=DOUBLE)


def test_tiny_angles_keep_relative_precision():
    rv = np.array([[1e-8, 0, 0], [0, 2e-8, -1e-8], [3e-12, 0, 0]])
    back = VR.from_rotvec(rv).as_rotvec()
    np.testing.assert_allclose(back, SR.from_rotvec(rv).as_rotvec(), rtol=1e-12, atol=0)
    np.testing.assert_allclose(back, rv, rtol=1e-12, atol=0)
    np.testing.assert_allclose(VR.from_rotvec(rv).magnitude(), np.linalg.norm(rv, axis=1),
                               rtol=1e-12)


def test_mrp_both_ways():
    q = inputs()
    np.testing.assert_allclose(VR.from_quat(q).as_mrp(), SR.from_quat(q).as_mrp(), rtol=0,
                               atol=DOUBLE)
    p = np.random.default_rng(4).normal(scale=2, size=(500, 3))
    np.testing.assert_allclose(VR.from_mrp(p).as_quat(), SR.from_mrp(p).as_quat(), rtol=0,
                               atol=DOUBLE)
    assert VR.from_mrp(p[0]).as_mrp().shape == (3,)


def test_magnitude_inv_identity():
    q = inputs()
    np.testing.assert_allclose(VR.from_quat(q).magnitude(), SR.from_quat(q).magnitude(),
                               rtol=0, atol=DOUBLE)
    m = VR.from_quat(q[4]).magnitude()
    assert isinstance(m, float) and abs(m - SR.from_quat(q[4]).magnitude()) < DOUBLE
    close(VR.from_quat(q).inv().as_quat(), SR.from_quat(q).inv().as_quat())
    np.testing.assert_array_equal(VR.identity().as_quat(), SR.identity().as_quat())
    np.testing.assert_array_equal(VR.identity(3).as_quat(), SR.identity(3).as_quat())
    assert VR.identity().single and not VR.identity(1).single
    assert VR.identity(0).as_quat().shape == (0, 4)


def test_random_gives_scipys_draws():
    for state in (7, np.random.RandomState(8), np.random.default_rng(9)):
        state2 = state if isinstance(state, int) else pickle.loads(pickle.dumps(state))
        close(VR.random(5, random_state=state).as_quat(),
              SR.random(5, random_state=state2).as_quat())
    close(VR.random(random_state=3).as_quat(), SR.random(random_state=3).as_quat())
    assert VR.random(random_state=3).single


def test_single_and_stack_semantics():
    single = VR.from_quat([0, 0, 0, 1])
    with pytest.raises(TypeError, match=r"^Single rotation has no len\(\)\.$"):
        len(single)
    with pytest.raises(TypeError, match=r"^Single rotation is not subscriptable\.$"):
        single[0]
    with pytest.raises(TypeError, match=r"^Single rotation is not subscriptable\.$"):
        single[0] = single
    assert bool(single) and bool(VR.identity(0))
    q = random_quats(6, 5)
    v, s = VR.from_quat(q), SR.from_quat(q)
    assert len(v) == 6 and not v.single
    for index in (2, -1, slice(1, 4), [0, 3, 3], np.array([True, False] * 3)):
        close(v[index].as_quat(), s[index].as_quat())
        assert v[index].single == s[index].single
    with pytest.raises(IndexError):
        v[6]
    v[1:3] = VR.identity(2)
    s[1:3] = SR.identity(2)
    close(v.as_quat(), s.as_quat())
    with pytest.raises(TypeError, match="^value must be a Rotation object$"):
        v[0] = 3


def test_concatenate_and_pickle():
    parts_v = [VR.from_quat(random_quats(3, 6)), VR.identity(), VR.from_quat(random_quats(1, 7))]
    parts_s = [SR.from_quat(random_quats(3, 6)), SR.identity(), SR.from_quat(random_quats(1, 7))]
    c = VR.concatenate(parts_v)
    close(c.as_quat(), SR.concatenate(parts_s).as_quat())
    assert not c.single and len(c) == 5
    with pytest.raises(TypeError, match="^input must contain Rotation objects only$"):
        VR.concatenate([VR.identity(), 3])
    back = pickle.loads(pickle.dumps(c))
    np.testing.assert_array_equal(back.as_quat(), c.as_quat())
    assert pickle.loads(pickle.dumps(VR.identity())).single


def test_repr_names_the_quaternions():
    assert repr(VR.identity()) == "Rotation.from_quat([0., 0., 0., 1.])"
    assert repr(VR.identity(2)).startswith("Rotation.from_quat([[0., 0., 0., 1.],")


def test_empty_stacks_give_empty_results(engine_mode):
    # SciPy 1.10 raises "Invalid shape in axis 0: 0." on most of these (ROTATION.md).
    empty = VR.from_quat(np.zeros((0, 4)))
    assert len(empty) == 0
    assert empty.as_matrix().shape == (0, 3, 3)
    assert empty.as_rotvec().shape == (0, 3) and empty.as_mrp().shape == (0, 3)
    assert empty.as_euler("xyz").shape == (0, 3) and empty.magnitude().shape == (0,)
    assert (empty * VR.identity()).as_quat().shape == (0, 4)
    assert (VR.identity() * empty).as_quat().shape == (0, 4)
    assert empty.apply([1.0, 2.0, 3.0]).shape == (0, 3)
    assert VR.identity().apply(np.zeros((0, 3), np.float32)).shape == (0, 3)
    assert VR.from_euler("x", np.zeros(0)).as_quat().shape == (0, 4)
