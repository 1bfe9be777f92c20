#!/usr/bin/env python3
"""Benchmark (issue 10 section 6): vkrot.Rotation(...).apply on float32 vectors against SciPy
1.10's Rotation.apply (float64 and float32 input) and numpy's float32 `v @ R.T`, in one run.

    PYTHONPATH=<build>/python /usr/bin/python3 bench/rotation_bench.py [--sizes 1M,32M]
        [--repeat 3] [--backend auto]

Every figure is the best of --repeat calls (vectors per second); the ratios are taken within the
run. Targets: vkrot >= 50x SciPy (float64 input) and >= 3x numpy float32. "vkrot apply f32" is
what a SciPy user's call costs: a new output array on each call (apply never writes its input;
at 32 M vectors the fresh pages of that array cost about as much as the rotation). "out=v" is
vkrot's in-place extension, apply(v, out=v), which allocates nothing. "cache" is the first with
vkrot.rotation.set_output_cache(1 GiB) (opt-in): a result dropped before the next call leaves
its touched buffer to it, as in a loop over many clouds.
"""

import argparse
import sys

import numpy as np
from scipy.spatial.transform import Rotation as ScipyRotation

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from _timing import best_seconds, cpu_label  # noqa: E402

import vkrot  # noqa: E402
import vkrot.rotation as vkrot_rotation  # noqa: E402

TARGET_SCIPY = 50.0
TARGET_NUMPY = 3.0


def parse_size(text):
    text = text.strip().upper()
    scale = {"K": 1_000, "M": 1_000_000}.get(text[-1:], 1)
    return int(float(text.rstrip("KM")) * scale)


def accuracy():
    """Largest differences from SciPy per method on seeded batches (kernels: the engine set)."""
    from scipy.spatial.transform import Slerp as ScipySlerp
    eps = float(np.finfo(np.float32).eps)
    rng = np.random.default_rng(7)
    q = rng.normal(size=(100_000, 4))
    q2 = rng.normal(size=(100_000, 4))
    v = (rng.normal(size=(100_000, 3)) * 100).astype(np.float32)
    vk, sp = vkrot.Rotation.from_quat(q), ScipyRotation.from_quat(q)
    vk2, sp2 = vkrot.Rotation.from_quat(q2), ScipyRotation.from_quat(q2)
    norms = np.linalg.norm(v.astype(np.float64), axis=1)

    def up_to_sign(a, b):
        return float(np.minimum(np.abs(a - b).max(axis=1), np.abs(a + b).max(axis=1)).max())

    rows = []
    for name, got, exp in (("apply f32 (per-point)", vk.apply(v), sp.apply(v)),
                           ("apply f32 (one rotation)", vk[0].apply(v), sp[0].apply(v)),
                           ("apply f64 (per-point, numpy)", vk.apply(v.astype(np.float64)),
                            sp.apply(v.astype(np.float64)))):
        err = np.linalg.norm(got.astype(np.float64) - exp, axis=1) / norms
        rows.append((name, f"{err.max() / eps:.2f} eps |v|"))
    comp = np.abs((vk * vk2).as_quat() - (sp * sp2).as_quat()).max()
    rows.append(("* (compose)", f"{comp / eps:.2f} eps per component"))
    times = np.arange(1000.0)
    t = rng.uniform(0, 999, size=100_000)
    sl = up_to_sign(vkrot.Slerp(times, vk[:1000])(t).as_quat(),
                    ScipySlerp(times, sp[:1000])(t).as_quat())
    rows.append(("Slerp", f"{sl:.2e} per component"))
    for name, f in (("as_matrix", lambda r: r.as_matrix()), ("as_rotvec", lambda r: r.as_rotvec()),
                    ("as_mrp", lambda r: r.as_mrp()), ("magnitude", lambda r: r.magnitude()),
                    ("as_euler zyx", lambda r: r.as_euler("zyx")),
                    ("as_euler ZXZ", lambda r: r.as_euler("ZXZ"))):
        rows.append((name, f"{np.abs(f(vk) - f(sp)).max():.2e}"))
    m = sp.as_matrix()
    fm = up_to_sign(vkrot.Rotation.from_matrix(m).as_quat(),
                    ScipyRotation.from_matrix(m).as_quat())
    rows.append(("from_matrix", f"{fm:.2e}"))
    mean = up_to_sign(vk.mean().as_quat()[None], sp.mean().as_quat()[None])
    rows.append(("mean", f"{mean:.2e}"))
    a = sp[0].apply(v[:1000].astype(np.float64))
    ra, da = vkrot.Rotation.align_vectors(a, v[:1000])
    rs, ds = ScipyRotation.align_vectors(a, v[:1000])
    rows.append(("align_vectors", f"{up_to_sign(ra.as_quat()[None], rs.as_quat()[None]):.2e} "
                 f"(rssd {abs(da - ds):.1e})"))
    print("# max |vkrot - scipy| per method, 100k seeded rotations (eps = FLT_EPSILON):")
    for name, text in rows:
        print(f"#   {name:<26} {text}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1M,32M", help="vector counts, e.g. 1M,32M")
    parser.add_argument("--repeat", type=int, default=3, help="calls per figure (best kept)")
    parser.add_argument("--backend", default="auto", help="vkrot.Engine backend")
    args = parser.parse_args()

    engine = vkrot.Engine(backend=args.backend)
    vkrot_rotation.set_engine(engine)
    print(f"# vkrot.Rotation.apply vs SciPy {__import__('scipy').__version__} vs numpy "
          f"{np.__version__}; {cpu_label()}; engine: {engine.describe()}")
    angles = [30.0, -20.0, 75.0]
    vk = vkrot.Rotation.from_euler("zyx", angles, degrees=True)
    sp = ScipyRotation.from_euler("zyx", angles, degrees=True)
    matrix32 = sp.as_matrix().astype(np.float32)
    rng = np.random.default_rng(1)
    ok = True
    for n in (parse_size(s) for s in args.sizes.split(",")):
        v32 = (rng.standard_normal((n, 3), dtype=np.float32) * 100).astype(np.float32)
        v64 = v32.astype(np.float64)
        vk.apply(v32[:1000])    # warm the engine (device, threads) outside the timing
        figures = {}
        # Small sizes are over in a millisecond: more calls, so that the best of them is not a
        # victim of the other processes on a shared machine.
        reps = args.repeat if n > 4_000_000 else max(args.repeat, 15)
        reps_scipy = min(reps, 2) if n > 4_000_000 else min(reps, 5)
        figures["vkrot apply f32"] = n / best_seconds(lambda: vk.apply(v32), reps)
        # The same calls with vkrot.rotation.set_output_cache on (opt-in): each result, dropped
        # before the next call, leaves its buffer (already touched) to the next one.
        vkrot_rotation.set_output_cache(1 << 30)
        figures["vkrot apply f32 cache"] = n / best_seconds(lambda: vk.apply(v32), reps)
        vkrot_rotation.set_output_cache(0)
        work = v32.copy()
        figures["vkrot apply f32 out=v"] = n / best_seconds(lambda: vk.apply(work, out=work), reps)
        work = None   # frees 384 MB at 32 M before the SciPy runs
        figures["scipy apply f64"] = n / best_seconds(lambda: sp.apply(v64), reps_scipy)
        figures["scipy apply f32"] = n / best_seconds(lambda: sp.apply(v32), reps_scipy)
        figures["numpy f32 v@R.T"] = n / best_seconds(lambda: v32 @ matrix32.T, reps)
        # The same values (a check, not a figure): within the documented apply bound.
        err = np.abs(vk.apply(v32[:100_000]) - sp.apply(v64[:100_000])).max()
        v64 = None
        label = f"{n / 1e6:g}M"
        for name, rate in figures.items():
            print(f"{label:>5} {name:<22} {rate / 1e6:10.1f} M vectors/s")
        for name in ("vkrot apply f32", "vkrot apply f32 cache", "vkrot apply f32 out=v"):
            mine = figures[name]
            r_sp64 = mine / figures["scipy apply f64"]
            r_sp32 = mine / figures["scipy apply f32"]
            r_np = mine / figures["numpy f32 v@R.T"]
            hit_sp = r_sp64 >= TARGET_SCIPY
            hit_np = r_np >= TARGET_NUMPY
            ok = ok and hit_sp and hit_np
            print(f"{label:>5} {name}: /scipy-f64 {r_sp64:6.1f}x (target {TARGET_SCIPY:g}x: "
                  f"{'met' if hit_sp else 'NOT met'}), /scipy-f32 {r_sp32:6.1f}x, /numpy-f32 "
                  f"{r_np:5.2f}x (target {TARGET_NUMPY:g}x: {'met' if hit_np else 'NOT met'})")
        print(f"{label:>5} max |vkrot - scipy| {err:.2e} (|v| ~ 100 to 500)")
    print(f"# targets {'all met' if ok else 'NOT all met'}")
    accuracy()
    return 0


if __name__ == "__main__":
    sys.exit(main())
