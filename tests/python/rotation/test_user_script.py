"""A SciPy user's script, run once as written and once with only the import line swapped for
`from vkrot import Rotation, Slerp`: both run, and every result agrees within the float32 bounds
of the kernel-backed methods (python/ROTATION.md)."""

import numpy as np

SCRIPT = '''
import numpy as np
from scipy.spatial.transform import Rotation, Slerp

out = {}
rng = np.random.default_rng(5)
# A camera pose from yaw/pitch/roll, points into the world frame and back.
pose = Rotation.from_euler("ZYX", [30, -10, 5], degrees=True)
cloud = rng.uniform(-50, 50, size=(1000, 3))
world = pose.apply(cloud)
out["world"] = world
out["back"] = pose.apply(world, inverse=True)
out["cloud32"] = pose.apply(cloud.astype(np.float32))
out["matrix"] = pose.as_matrix()
out["quat"] = pose.as_quat()
out["euler"] = pose.as_euler("zyx", degrees=True)
out["rotvec"] = pose.as_rotvec()
out["mrp"] = pose.as_mrp()
# An IMU track: integrate small increments, interpolate, average.
steps = Rotation.from_rotvec(rng.normal(scale=0.01, size=(200, 3)))
track = [Rotation.identity()]
for i in range(len(steps)):
    track.append(track[-1] * steps[i])
track = Rotation.concatenate(track)
out["track_end"] = track[-1].as_quat()
out["track_angles"] = track.magnitude()
times = np.linspace(0, 10, len(track))
interp = Slerp(times, track)(np.linspace(0, 10, 777))
out["interp"] = interp.as_rotvec()
out["mean"] = track.mean().as_quat()
out["mean_w"] = track.mean(weights=np.linspace(1, 2, len(track))).as_quat()
# Relative orientations, per-pose application, alignment.
rel = track[:-1].inv() * track[1:]
out["rel"] = rel.as_rotvec()
out["per_pose"] = track.apply([1.0, 0.0, 0.0])
est, rssd = Rotation.align_vectors(world[:20], cloud[:20])
out["align"] = est.as_quat()
out["rssd"] = rssd
rand = Rotation.random(50, random_state=1)
out["rand"] = (rand * pose).as_euler("xyz")
out["len"] = len(rand)
out["single"] = Rotation.from_quat([0, 0, 1, 1]).single
'''


def run(script):
    scope = {}
    exec(compile(script, "<user script>", "exec"), scope)
    return scope["out"]


def as_rows(a):
    return np.atleast_2d(np.asarray(a, dtype=np.float64))


def test_swapped_import_gives_the_same_results(kernels):
    expected = run(SCRIPT)
    swapped = SCRIPT.replace("from scipy.spatial.transform import Rotation, Slerp",
                             "from vkrot import Rotation, Slerp")
    assert swapped != SCRIPT
    got = run(swapped)
    assert got.keys() == expected.keys()
    for key in expected:
        e, g = expected[key], got[key]
        if isinstance(e, (bool, int)):
            assert g == e, key
            continue
        e, g = as_rows(e), as_rows(g)
        assert e.shape == g.shape, key
        if key in ("quat", "track_end", "align", "mean", "mean_w"):   # sign is free
            flip = np.sum(e * g, axis=1) < 0
            g[flip] = -g[flip]
        scale = max(1.0, float(np.abs(e).max()))
        if key == "rssd":   # the residual of an exact fit: the rounding noise of `world`
            scale = float(np.abs(expected["world"]).max())
        # The track composes 200 rotations in float32: the error grows with the chain (about
        # 200 x the per-product bound, ~1e-4 rad at the end); one-shot results sit near 1e-6.
        tolerance = 2e-4 if key.startswith(("track", "interp", "mean", "rel", "per_pose")) \
            else 2e-5
        assert np.abs(g - e).max() <= tolerance * scale, (key, np.abs(g - e).max())
