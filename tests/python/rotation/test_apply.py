"""Rotation.apply (vkrot's rotate kernel) against SciPy: shapes, broadcasting, precision."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR

from vkrot import Rotation as VR

from conftest import APPLY_KERNEL, DOUBLE, FLT_EPS, edge_quats, random_quats


def relative_bound(mode, dtype):
    """Error bound per |v|: float32 vectors APPLY_KERNEL on the kernels, or the float64 product
    rounded to float32 (eps/2 per component) in numpy; float64 vectors run in numpy float64
    in both modes."""
    if dtype != np.float32:
        return DOUBLE
    return APPLY_KERNEL if mode == "kernels" else FLT_EPS


def check(mode, got, expected, vectors):
    """Asserts |got - expected| <= bound |v| row by row; returns the largest error / |v|."""
    rel = relative_bound(mode, got.dtype)
    got = np.atleast_2d(got).astype(np.float64)
    expected = np.atleast_2d(expected)
    err = np.linalg.norm(got - expected, axis=1)
    norms = np.linalg.norm(np.atleast_2d(vectors).astype(np.float64), axis=1)
    norms = np.broadcast_to(norms, err.shape)
    assert np.all(err <= rel * norms + 1e-300), float(np.max(err / np.maximum(norms, 1e-300)))
    return float(np.max(err / np.maximum(norms, 1e-300), initial=0))


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("inverse", [False, True])
def test_broadcasting_and_values(engine_mode, dtype, inverse):
    rng = np.random.default_rng(21)
    quats = np.concatenate([random_quats(300, 22), edge_quats()])
    n = len(quats)
    vectors = (rng.normal(scale=100, size=(n, 3))).astype(dtype)
    cases = [
        (quats[5], vectors),             # one rotation, N vectors
        (quats[5:6], vectors),           # a stack of one, N vectors
        (quats, vectors),                # N and N
        (quats, vectors[7]),             # N rotations, one (3,) vector
        (quats, vectors[7:8]),           # N rotations, one (1, 3) vector
        (quats[3], vectors[7]),          # single and (3,): (3,)
        (quats[3], vectors[7:8]),        # single and (1, 3): (1, 3)
        (quats[3:4], vectors[7]),        # stack of one and (3,): (1, 3)
    ]
    for q, v in cases:
        before = v.copy()
        got = VR.from_quat(q).apply(v, inverse=inverse)
        expected = SR.from_quat(q).apply(v, inverse=inverse)
        assert got.shape == expected.shape, (np.shape(q), v.shape)
        assert got.dtype == dtype      # float32 stays float32 (SciPy: float64)
        check(engine_mode, got, expected, np.broadcast_to(v, expected.shape))
        np.testing.assert_array_equal(v, before)   # the input is never written


def test_edge_rotations_and_vectors(engine_mode):
    quats = edge_quats()
    vectors = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1e-30, 0, 0], [0, 0, 0],
                        [3e6, -4e6, 1e5], [1e-3, 2e-3, -5e-4]] * 3, dtype=np.float64)[:len(quats)]
    for dtype in (np.float32, np.float64):
        v = vectors.astype(dtype)
        check(engine_mode, VR.from_quat(quats).apply(v), SR.from_quat(quats).apply(v), v)
        for q in quats:
            check(engine_mode, VR.from_quat(q).apply(v), SR.from_quat(q).apply(v), v)


def test_other_inputs_are_float64(engine_mode):
    r = VR.from_euler("z", 90, degrees=True)
    out = r.apply([1, 0, 0])
    assert out.dtype == np.float64 and out.shape == (3,)
    np.testing.assert_allclose(out, [0, 1, 0], atol=1e-6)
    strided = np.arange(30, dtype=np.float32).reshape(5, 6)[:, ::2]
    got = r.apply(strided)
    assert got.dtype == np.float32 and got.shape == (5, 3)
    check(engine_mode, got, SR.from_euler("z", 90, degrees=True).apply(strided), strided)
    assert r.apply(np.zeros((0, 3), np.float32)).shape == (0, 3)


def test_large_batch_per_point(kernels):
    rng = np.random.default_rng(23)
    q = rng.normal(size=(200_000, 4))
    v = rng.normal(size=(200_000, 3)).astype(np.float32)
    check("kernels", VR.from_quat(q).apply(v), SR.from_quat(q).apply(v), v)
    check("kernels", VR.from_quat(q[0]).apply(v, inverse=True),
          SR.from_quat(q[0]).apply(v, inverse=True), v)


def test_out_and_in_place(engine_mode):
    # vkrot's extension: apply(..., out=) writes the result there; out=vectors is in place.
    rng = np.random.default_rng(24)
    q = random_quats(500, 25)
    for dtype in (np.float32, np.float64):
        v = (rng.normal(size=(500, 3)) * 10).astype(dtype)
        expected = SR.from_quat(q).apply(v)
        out = np.empty_like(v)
        assert VR.from_quat(q).apply(v, out=out) is out
        check(engine_mode, out, expected, v)
        single = SR.from_quat(q[0]).apply(v, inverse=True)
        work = v.copy()
        assert VR.from_quat(q[0]).apply(work, inverse=True, out=work) is work
        check(engine_mode, work, single, v)
        one = np.empty(3, dtype)
        assert VR.from_quat(q[0]).apply(v[0], out=one) is one
        check(engine_mode, one, SR.from_quat(q[0]).apply(v[0]), v[0])
        many = np.empty((500, 3), dtype)
        VR.from_quat(q).apply(v[0], out=many)
        check(engine_mode, many, SR.from_quat(q).apply(v[0]), np.broadcast_to(v[0], (500, 3)))
    with pytest.raises(ValueError, match="out must have shape"):
        VR.from_quat(q).apply(np.zeros((500, 3), np.float32), out=np.zeros((500, 3)))
    with pytest.raises(ValueError, match="C-contiguous"):
        VR.from_quat(q[0]).apply(np.zeros((4, 3)), out=np.zeros((3, 4)).T)
    with pytest.raises(TypeError, match="numpy array"):
        VR.identity().apply([1.0, 2.0, 3.0], out=[0.0, 0.0, 0.0])
