#!/usr/bin/env python3
"""Issue 10 §6 rows 1-2: the cost of calling vkrot from Python, in one run.

  1. a 64-point rotate called from Python vs the same Engine::rotate call looped in C++
     (vkrot._core._time_rotate_cpp: no Python between calls, on the same numpy buffer, so that
     only the call path differs): target <= 1.5x the C++ time;
  2. an in-place rotate of 32 M float32 points from Python vs the C++ loop's throughput:
     target >= 95% of it.

Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--backend cpu-fast]
Prints one line per row with the ratio and whether it meets the target; --json for a dict.
"""

import argparse
import json
import statistics
import sys
import time

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from _timing import cpu_label, interleaved  # noqa: E402

import vkrot  # noqa: E402
from vkrot import _core  # noqa: E402


def python_seconds_per_call(engine, points, quat, reps):
    # The loop is written out (not _timing.per_call): a lambda around the call would add its
    # own call to what is measured.
    rotate = engine.rotate
    start = time.perf_counter()
    for _ in range(reps):
        rotate(points, quat)
    return (time.perf_counter() - start) / reps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", default="cpu-fast")
    ap.add_argument("--small-reps", type=int, default=20000)
    ap.add_argument("--large-points", type=int, default=32 * 1024 * 1024)
    ap.add_argument("--large-reps", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=7, help="best of this many rounds per figure")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    engine = vkrot.Engine(args.backend)
    quat = np.array([0.0, 0.0, 0.38268343, 0.92387953], np.float32)

    # Row 1: 64 points. The Python side passes a (4,) float32 array (no list conversion).
    small = np.ones((64, 3), np.float32)
    python_seconds_per_call(engine, small, quat, 1000)  # warm-up
    rounds = args.rounds
    t = interleaved(rounds,  # so that load changes hit both alike
                    python=lambda: python_seconds_per_call(engine, small, quat, args.small_reps),
                    cpp=lambda: _core._time_rotate_cpp(engine, 64, args.small_reps, small))
    py_small, cpp_small = t["python"], t["cpp"]
    py_s, cpp_s = min(py_small), min(cpp_small)

    # Row 2: 32 M points in place.
    n = args.large_points
    large = np.ones((n, 3), np.float32)
    engine.rotate(large, quat)  # warm-up (pages touched, pool started)
    t = interleaved(rounds,
                    python=lambda: python_seconds_per_call(engine, large, quat, args.large_reps),
                    cpp=lambda: _core._time_rotate_cpp(engine, n, args.large_reps, large))
    py_large, cpp_large = t["python"], t["cpp"]
    py_l, cpp_l = min(py_large), min(cpp_large)
    large = t = None  # frees 384 MB

    rows = {
        "cpu": cpu_label(),
        "backend": engine.describe(),
        "small_python_us": py_s * 1e6,
        "small_cpp_us": cpp_s * 1e6,
        "small_ratio": py_s / cpp_s,
        "small_target": 1.5,
        "large_python_mpts": n / py_l / 1e6,
        "large_cpp_mpts": n / cpp_l / 1e6,
        "large_ratio": cpp_l / py_l,
        "large_target": 0.95,
        "small_spread_python_us": [round(x * 1e6, 3) for x in py_small],
        "small_spread_cpp_us": [round(x * 1e6, 3) for x in cpp_small],
        "median_small_ratio": statistics.median(py_small) / statistics.median(cpp_small),
        "median_large_ratio": statistics.median(cpp_large) / statistics.median(py_large),
    }
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print(f"CPU: {rows['cpu']}; engine: {rows['backend']}; best of {rounds} rounds")
    ok1 = "meets" if rows["small_ratio"] <= 1.5 else "MISSES"
    ok2 = "meets" if rows["large_ratio"] >= 0.95 else "MISSES"
    print(f"1. rotate 64 points: Python {rows['small_python_us']:.2f} us/call, C++ "
          f"{rows['small_cpp_us']:.2f} us/call: {rows['small_ratio']:.2f}x the C++ time "
          f"(target <= 1.5x: {ok1}; median ratio {rows['median_small_ratio']:.2f}x)")
    print(f"2. rotate {n / 1e6:.1f} M points in place: Python {rows['large_python_mpts']:.0f} M "
          f"points/s, C++ {rows['large_cpp_mpts']:.0f} M points/s: {100 * rows['large_ratio']:.1f}% "
          f"of the C++ throughput (target >= 95%: {ok2}; median "
          f"{100 * rows['median_large_ratio']:.1f}%)")


if __name__ == "__main__":
    main()
