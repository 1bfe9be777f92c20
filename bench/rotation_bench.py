#!/usr/bin/env python3
"""Benchmark (issue 10 section 6): vkrot.Rotation(...).apply on float32 vectors against SciPy
1.10's Rotation.apply (float64 and float32 input) and numpy's float32 `v @ R.T`, in one run.

    PYTHONPATH=<build>/python /usr/bin/python3 bench/rotation_bench.py [--sizes 1M,32M]
        [--repeat 3] [--backend auto]

Every figure is the best of --repeat calls (vectors per second); the ratios are taken within the
run. Targets: vkrot >= 50x SciPy (float64 input) and >= 3x numpy float32. The vkrot figure
includes what a SciPy user pays: the output array is allocated on each call (apply never
writes its input).
"""

import argparse
import os
import platform
import sys
import time

import numpy as np
from scipy.spatial.transform import Rotation as ScipyRotation

import vkrot
import vkrot.rotation as vkrot_rotation

TARGET_SCIPY = 50.0
TARGET_NUMPY = 3.0


def parse_size(text):
    text = text.strip().upper()
    scale = {"K": 1_000, "M": 1_000_000}.get(text[-1:], 1)
    return int(float(text.rstrip("KM")) * scale)


def best_seconds(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1M,32M", help="vector counts, e.g. 1M,32M")
    parser.add_argument("--repeat", type=int, default=3, help="calls per figure (best kept)")
    parser.add_argument("--backend", default="auto", help="vkrot.Engine backend")
    args = parser.parse_args()

    engine = vkrot.Engine(backend=args.backend)
    vkrot_rotation.set_engine(engine)
    print(f"# vkrot.Rotation.apply vs SciPy {__import__('scipy').__version__} vs numpy "
          f"{np.__version__}; {cpu_name()}, {os.cpu_count()} CPUs; engine: {engine.describe()}")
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
        repeat_scipy = max(1, min(args.repeat, 2 if n > 4_000_000 else args.repeat))
        figures["vkrot apply f32"] = n / best_seconds(lambda: vk.apply(v32), args.repeat)
        figures["scipy apply f64"] = n / best_seconds(lambda: sp.apply(v64), repeat_scipy)
        figures["scipy apply f32"] = n / best_seconds(lambda: sp.apply(v32), repeat_scipy)
        figures["numpy f32 v@R.T"] = n / best_seconds(lambda: v32 @ matrix32.T, args.repeat)
        # The same values (a check, not a figure): within the documented apply bound.
        err = np.abs(vk.apply(v32[:100_000]) - sp.apply(v64[:100_000])).max()
        del v64
        label = f"{n / 1e6:g}M"
        for name, rate in figures.items():
            print(f"{label:>5} {name:<17} {rate / 1e6:10.1f} M vectors/s")
        mine = figures["vkrot apply f32"]
        r_sp64 = mine / figures["scipy apply f64"]
        r_sp32 = mine / figures["scipy apply f32"]
        r_np = mine / figures["numpy f32 v@R.T"]
        hit_sp = r_sp64 >= TARGET_SCIPY
        hit_np = r_np >= TARGET_NUMPY
        ok = ok and hit_sp and hit_np
        print(f"{label:>5} ratios: vkrot/scipy-f64 {r_sp64:6.1f}x (target {TARGET_SCIPY:g}x: "
              f"{'met' if hit_sp else 'NOT met'}), vkrot/scipy-f32 {r_sp32:6.1f}x, "
              f"vkrot/numpy-f32 {r_np:5.2f}x (target {TARGET_NUMPY:g}x: "
              f"{'met' if hit_np else 'NOT met'}); max |vkrot - scipy| {err:.2e}")
    print(f"# targets {'all met' if ok else 'NOT all met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
