"""Timing helpers shared by the Python benchmarks (python_bench.py, rotation_bench.py,
dask_bench.py): the CPU's name for the report, best-of timings, and interleaved rounds so that
the load of a shared machine hits the figures being compared alike.

Every figure is the minimum over its runs (the run least disturbed by other processes); the
scripts print ratios taken between figures of the same run."""

import os
import platform
import time

__all__ = ["cpu_name", "cpu_label", "seconds", "best_seconds", "per_call", "interleaved"]


def cpu_name():
    """The CPU's model name (/proc/cpuinfo), else what platform knows."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def cpu_label():
    """"<model name>, <n> logical CPUs" (the affinity mask's count where known)."""
    try:
        n = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        n = os.cpu_count()
    return f"{cpu_name()}, {n} logical CPUs"


def seconds(fn):
    """Wall seconds of one call fn()."""
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def best_seconds(fn, repeat):
    """The fastest of `repeat` calls fn(), in seconds."""
    return min(seconds(fn) for _ in range(max(repeat, 1)))


def per_call(fn, reps):
    """Seconds per call of fn() looped `reps` times (for calls too short to time one by one)."""
    start = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - start) / max(reps, 1)


def interleaved(rounds, **measures):
    """Runs each measure (a function returning seconds) once per round, round after round, so
    that a change of load hits all of them alike. Returns {name: [seconds per round]}."""
    out = {name: [] for name in measures}
    for _ in range(max(rounds, 1)):
        for name, measure in measures.items():
            out[name].append(measure())
    return out
