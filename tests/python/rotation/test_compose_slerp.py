"""Composition (vkrot's compose kernel) and Slerp (the slerp kernel) against SciPy."""

import numpy as np
from scipy.spatial.transform import Rotation as SR, Slerp as SS

from vkrot import Rotation as VR, Slerp as VS

from conftest import COMPOSE_KERNEL, DOUBLE, SLERP_KERNEL, edge_quats, random_quats, same_rotation


def tol(mode, kernel_bound):
    return kernel_bound if mode == "kernels" else DOUBLE


def test_composition_broadcasting(engine_mode):
    a = np.concatenate([random_quats(200, 31), edge_quats()])
    b = np.concatenate([random_quats(200, 32), edge_quats()[::-1]])
    for qa, qb in ((a, b), (a[0], b), (a, b[0]), (a[0], b[0]), (a[:1], b[0]), (a[0], b[:1])):
        got, expected = VR.from_quat(qa) * VR.from_quat(qb), SR.from_quat(qa) * SR.from_quat(qb)
        assert got.single == expected.single
        assert got.as_quat().shape == expected.as_quat().shape
        # The Hamilton product fixes the sign: compared as quaternions, not up to sign.
        np.testing.assert_allclose(got.as_quat(), expected.as_quat(), rtol=0,
                                   atol=tol(engine_mode, COMPOSE_KERNEL))
        np.testing.assert_allclose(np.linalg.norm(np.atleast_2d(got.as_quat()), axis=1), 1,
                                   atol=DOUBLE)


def test_composition_with_inverse_is_identity(engine_mode):
    r = VR.from_quat(random_quats(100, 33))
    assert same_rotation((r * r.inv()).as_quat(), np.tile([0, 0, 0, 1.0], (100, 1))) <= tol(
        engine_mode, COMPOSE_KERNEL)


def test_slerp_random_keys(engine_mode):
    rng = np.random.default_rng(34)
    times = np.cumsum(rng.uniform(0.1, 2.0, size=12))
    keys = random_quats(12, 35)
    t = np.concatenate([rng.uniform(times[0], times[-1], size=2000), times])
    got = VS(times, VR.from_quat(keys))(t)
    expected = SS(times, SR.from_quat(keys))(t)
    assert same_rotation(got.as_quat(), expected.as_quat()) <= tol(engine_mode, SLERP_KERNEL)
    one = VS(times, VR.from_quat(keys))(times[3] + 0.01)
    assert one.single
    assert same_rotation(one.as_quat(), SS(times, SR.from_quat(keys))(times[3] + 0.01).as_quat()
                         ) <= tol(engine_mode, SLERP_KERNEL)


def test_slerp_edge_cases(engine_mode):
    s = np.sqrt(0.5)
    tiny = 1e-8
    keys = np.array([
        [0, 0, 0, 1], [0, 0, 0, -1],                     # antipodal: the same rotation
        [0.1, 0.2, 0.3, 0.9], [-0.1, -0.2, -0.3, -0.9],  # antipodal, not the identity
        [s, 0, 0, s], [s, 0, 0, -s],                     # q1 = -conj: the short way round
        [0, 0, 0, 1], [1, 0, 0, 0],                      # 180 degrees
        [0, 0, 0, 1], [np.sin(tiny / 2), 0, 0, np.cos(tiny / 2)],  # a tiny arc
    ])
    times = np.arange(len(keys), dtype=float)
    t = np.linspace(0, len(keys) - 1, 301)
    got = VS(times, VR.from_quat(keys))(t)
    expected = SS(times, SR.from_quat(keys))(t)
    assert same_rotation(got.as_quat(), expected.as_quat()) <= tol(engine_mode, SLERP_KERNEL)
    # Antipodal keys stay put.
    flat = VS([0, 1], VR.from_quat(keys[2:4]))(np.linspace(0, 1, 11))
    assert same_rotation(flat.as_quat(), np.tile(keys[2] / np.linalg.norm(keys[2]), (11, 1))
                         ) <= tol(engine_mode, SLERP_KERNEL)
