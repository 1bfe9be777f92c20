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
