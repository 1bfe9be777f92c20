"""create_group against SciPy: the same rotations (Cn and Dn also in the same order)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR

from vkrot import Rotation as VR

import vkrot.rotation as vr

from conftest import same_rotation


def canonical_set(quat):
    """The rotations as a sorted list of sign-fixed, rounded quaternions."""
    out = []
    for q in np.atleast_2d(quat):
        lead = q[np.flatnonzero(np.abs(q) > 1e-12)[-1]]   # w first, else the last non-zero
        out.append(tuple(np.round(q if lead > 0 else -q, 9) + 0.0))
    return sorted(out)


@pytest.mark.parametrize("group", ["I", "O", "T", "C1", "C2", "C5", "D1", "D2", "D3", "D7"])
@pytest.mark.parametrize("axis", ["X", "y", "Z"])
def test_same_rotations_as_scipy(group, axis):
    got = VR.create_group(group, axis)
    expected = SR.create_group(group, axis)
    assert not got.single and len(got) == len(expected)
    assert canonical_set(got.as_quat()) == canonical_set(expected.as_quat())
    if group[0] in "CD":
        assert same_rotation(got.as_quat(), expected.as_quat()) < 1e-12
    # A group is closed under composition (numpy: no float32 rounding in the check).
    vr.set_engine("numpy")
    try:
        products = canonical_set(got.as_quat())
        for i in range(len(got)):
            assert set(canonical_set((got[i] * got).as_quat())) <= set(products)
    finally:
        vr.set_engine(None)


@pytest.mark.parametrize("sides", ["left", "right", "both"])
def test_reduce_matches_scipy(sides):
    # Ties between pairs are common with groups, so the indices are checked by what they give:
    # the same smallest magnitude as SciPy, and reduced == l[i] * p * r[j] for the returned i, j.
    g = VR.create_group("O")
    gs = SR.create_group("O")
    q = np.random.default_rng(51).normal(size=(200, 4))
    kwargs_v = {"left": g if sides != "right" else None, "right": g if sides != "left" else None}
    kwargs_s = {"left": gs if sides != "right" else None,
                "right": gs if sides != "left" else None}
    got, li, ri = VR.from_quat(q).reduce(return_indices=True, **kwargs_v)
    expected, lis, ris = SR.from_quat(q).reduce(return_indices=True, **kwargs_s)
    np.testing.assert_allclose(got.magnitude(), expected.magnitude(), rtol=0, atol=1e-12)
    assert li.shape == lis.shape == (200,) and ri.shape == ris.shape == (200,)
    lg = g if sides != "right" else VR.identity(1)
    rg = g if sides != "left" else VR.identity(1)
    vr.set_engine("numpy")
    try:
        again = lg[li] * VR.from_quat(q) * rg[ri]
    finally:
        vr.set_engine(None)
    assert same_rotation(again.as_quat(), got.as_quat()) < 1e-12
    single, i, j = VR.from_quat(q[0]).reduce(left=g, right=g, return_indices=True)
    assert single.single and np.ndim(i) == 0 and np.ndim(j) == 0
    assert VR.identity().reduce().single is False
    assert VR.identity(2).reduce(return_indices=True)[1:] == (None, None)
