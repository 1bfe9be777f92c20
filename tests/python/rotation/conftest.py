"""Shared fixtures of the vkrot.Rotation tests: every comparison runs against SciPy 1.10's
scipy.spatial.transform (the reference), once on vkrot's kernels (the default engine) and,
where the method has a kernel, once with set_engine("numpy") (float64 throughout)."""

import os

import numpy as np
import pytest

import vkrot
import vkrot.rotation as vr

FLT_EPS = float(np.finfo(np.float32).eps)

# Per-method bounds (python/ROTATION.md derives each).
# apply, kernel: the engine's rotate bound 8 eps |v| (vkrot/bounds.hpp kRotateEps) plus the
# rounding of the unit quaternion to float32 (|dq| <= eps/2, a rotation error <= 2 |dq| |v|).
APPLY_KERNEL = (8 + 1) * FLT_EPS
# compose, kernel: both inputs rounded to float32 (eps/2 each), the four-term float products
# (<= 2 eps), renormalised in double: per quaternion component.
COMPOSE_KERNEL = 4 * FLT_EPS
# slerp, kernel: the kernel's sphere-angle bound 4e-7 rad (kSlerpAngle) plus the rounding of
# both keys to float32; per quaternion component.
SLERP_KERNEL = 4e-7 + 2 * FLT_EPS
# float64 numpy paths: a few double roundings of quantities of order 1.
DOUBLE = 1e-12


def _default_engine():
    """The engine under test: the default (Engine("auto")), or Engine(backend=$VKROT_TEST_BACKEND)
    when that is set (e.g. "vulkan": lavapipe on CI)."""
    backend = os.environ.get("VKROT_TEST_BACKEND")
    vr.set_engine(vkrot.Engine(backend=backend) if backend else None)
    assert not isinstance(vr.get_engine(), str), "vkrot._core missing: no engine"


@pytest.fixture(params=["kernels", "numpy"])
def engine_mode(request):
    """Runs the test on the default Engine (which must exist: the extension is installed) and
    again with numpy float64; yields the mode name."""
    if request.param == "numpy":
        vr.set_engine("numpy")
    else:
        _default_engine()
    yield request.param
    vr.set_engine(None)


@pytest.fixture
def kernels():
    """The Engine under test, required."""
    _default_engine()
    yield vr.get_engine()
    vr.set_engine(None)


def same_rotation(q1, q2):
    """Largest component difference of two (N, 4) quaternion stacks, up to the sign per row."""
    q1 = np.atleast_2d(q1)
    q2 = np.atleast_2d(q2)
    d = np.minimum(np.abs(q1 - q2).max(axis=1), np.abs(q1 + q2).max(axis=1))
    return float(d.max()) if len(d) else 0.0


def angle_diff(a, b):
    """Largest difference of angles, modulo 2 pi."""
    d = np.abs((np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi)
    return float(d.max()) if d.size else 0.0


def random_quats(n, seed):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, 4))


# The edge cases every conversion sees: identity, 180 degrees about axes and diagonals, tiny
# angles (1e-8 rad), angles near pi, a negative-w sign, and exactly axis-aligned quarter turns.
def edge_quats():
    s = np.sqrt(0.5)
    tiny = 1e-8
    q = [
        [0, 0, 0, 1], [0, 0, 0, -1],
        [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [s, s, 0, 0], [0.5, 0.5, 0.5, 0.5],
        [1, 1, 1, 0], [np.sin(tiny / 2), 0, 0, np.cos(tiny / 2)],
        [0, np.sin(tiny / 2), np.sin(tiny / 2), np.cos(tiny / 2)],
        [np.cos(tiny / 2), 0, 0, np.sin(tiny / 2)],     # pi - 1e-8 about x
        [s, 0, 0, s], [0, s, 0, -s], [0, 0, s, s], [-0.2, 0.3, -0.5, -0.8],
    ]
    return np.array(q, dtype=float)
