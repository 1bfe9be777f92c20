"""mean and align_vectors (numpy float64) against SciPy."""

import warnings

import numpy as np
from scipy.spatial.transform import Rotation as SR

from vkrot import Rotation as VR

from conftest import DOUBLE, random_quats, same_rotation


def test_mean_with_and_without_weights():
    q = random_quats(500, 41)
    w = np.random.default_rng(42).uniform(0, 3, size=500)
    for weights in (None, w):
        got, expected = VR.from_quat(q).mean(weights), SR.from_quat(q).mean(weights)
        assert got.single and expected.single
        assert same_rotation(got.as_quat(), expected.as_quat()) < 1e-10
    # A tight cluster: the mean is inside it.
    cluster = (VR.from_rotvec([0.3, -0.2, 0.1]) * VR.from_rotvec(
        np.random.default_rng(43).normal(scale=1e-3, size=(50, 3)))).mean()
    assert (cluster.inv() * VR.from_rotvec([0.3, -0.2, 0.1])).magnitude() < 1e-3


def test_align_vectors():
    rng = np.random.default_rng(44)
    truth = SR.random(random_state=45)
    b = rng.normal(size=(40, 3))
    a = truth.apply(b) + rng.normal(scale=1e-3, size=(40, 3))
    w = rng.uniform(0.5, 2, size=40)
    for weights in (None, w):
        rv, dv, sv = VR.align_vectors(a, b, weights, return_sensitivity=True)
        rs, ds, ss = SR.align_vectors(a, b, weights, return_sensitivity=True)
        assert rv.single
        assert same_rotation(rv.as_quat(), rs.as_quat()) < 1e-12
        assert abs(dv - ds) < 1e-12
        np.testing.assert_allclose(sv, ss, rtol=1e-10, atol=DOUBLE)
        r2, d2 = VR.align_vectors(a, b, weights)
        assert same_rotation(r2.as_quat(), rs.as_quat()) < 1e-12 and abs(d2 - ds) < 1e-12
    # A reflection-prone set (two vectors): still a proper rotation, as SciPy.
    a2, b2 = a[:2], b[:2]
    assert same_rotation(VR.align_vectors(a2, b2)[0].as_quat(),
                         SR.align_vectors(a2, b2)[0].as_quat()) < 1e-12


def test_align_vectors_degenerate_warns_as_scipy():
    a = np.array([[1.0, 0, 0], [2.0, 0, 0]])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        VR.align_vectors(a, a)
    with warnings.catch_warnings(record=True) as expected:
        warnings.simplefilter("always")
        SR.align_vectors(a, a)
    assert [str(w.message) for w in caught] == [str(w.message) for w in expected]
    assert len(caught) == 1
