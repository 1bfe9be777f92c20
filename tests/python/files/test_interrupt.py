"""Ctrl-C during vkrot.transform_file: a KeyboardInterrupt (nothing else, nothing chained), no
output file or temporary left, an existing destination untouched, the engine still usable.

The input comes through a named pipe written by the test, so that SIGINT arrives while the job
is provably in the middle of its input (half of the data sent, the rest held back until the
signal has been delivered): no timing guess decides whether the job was still running."""

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import vkrot

Q = [0.0, 0.0, 0.38268343236508984, 0.9238795325112867]   # 45 degrees about z, xyzw
N = 200_000


def xyz_bytes(n, seed):
    rng = np.random.default_rng(seed)
    p = rng.uniform(-100, 100, (n, 3))
    return "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in p).encode()


def listing(path):
    return sorted(os.listdir(path))


def feed(fifo, data, between):
    """Writes the first half of `data` into `fifo`, calls between(), then the rest; returns the
    thread doing it (errors it meets are kept in thread.error)."""
    def run():
        try:
            with open(fifo, "wb") as f:
                half = len(data) // 2
                f.write(data[:half])
                f.flush()
                between()
                try:
                    f.write(data[half:])
                except BrokenPipeError:
                    pass    # the job stopped reading: that is allowed
        except BaseException as e:  # noqa: BLE001 (reported by the test)
            th.error = e
    th = threading.Thread(target=run, daemon=True)
    th.error = None
    th.start()
    return th


@pytest.mark.parametrize("existing", [False, True], ids=["new dst", "existing dst"])
def test_ctrl_c_mid_job_raises_keyboard_interrupt_and_leaves_no_output(tmp_path, engine,
                                                                     existing):
    data = xyz_bytes(N, seed=11)
    work = tmp_path / "work"
    work.mkdir()
    fifo = tmp_path / "in.xyz"
    os.mkfifo(fifo)
    dst = work / "out.xyz"
    if existing:
        dst.write_bytes(b"keep me")
    main = threading.main_thread().ident

    def interrupt():
        time.sleep(0.05)                 # the job has the first half in hand
        signal.pthread_kill(main, signal.SIGINT)

    returned = []
    th = feed(fifo, data, interrupt)
    with pytest.raises(KeyboardInterrupt) as info:
        vkrot.transform_file(fifo, dst, rotation=Q, engine=engine)
        returned.append(True)            # reached only if the job ended before the signal
        time.sleep(1)
    th.join(30)
    assert not th.is_alive() and th.error is None, th.error
    assert not returned, "the job finished: SIGINT came too late to test anything"
    # Clean: Python's own KeyboardInterrupt, not wrapped in or chained to a vkrot error.
    assert info.type is KeyboardInterrupt
    assert not isinstance(info.value, vkrot.Error)
    assert info.value.__cause__ is None and info.value.__context__ is None
    assert listing(work) == (["out.xyz"] if existing else []), "partial or temporary file left"
    if existing:
        assert dst.read_bytes() == b"keep me"
    # The engine is not left half-way: the same job from a regular file works.
    src = tmp_path / "in2.xyz"
    src.write_bytes(data)
    stats = vkrot.transform_file(src, dst, rotation=Q, engine=engine)
    assert stats["points"] == N
    assert listing(work) == ["out.xyz"]


CHILD = r"""
import sys, vkrot
engine = vkrot.Engine(backend="cpu-fast")
print("ready", flush=True)
vkrot.transform_file(sys.argv[1], sys.argv[2], rotation=[0, 0, 0.6, 0.8], engine=engine)
print("finished", flush=True)
"""


def test_ctrl_c_ends_a_python_process_cleanly_without_output(tmp_path):
    """A real Ctrl-C: SIGINT to a python3 running transform_file. It dies of the usual
    KeyboardInterrupt traceback (and the signal, as CPython does for an uncaught one), with no
    C++ terminate, no vkrot error text, and no file left in the output directory."""
    data = xyz_bytes(N, seed=12)
    work = tmp_path / "work"
    work.mkdir()
    fifo = tmp_path / "in.xyz"
    os.mkfifo(fifo)
    child = subprocess.Popen([sys.executable, "-B", "-c", CHILD, str(fifo), str(work / "o.xyz")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert child.stdout.readline() == b"ready\n"

        def interrupt():
            time.sleep(0.05)
            child.send_signal(signal.SIGINT)
        th = feed(fifo, data, interrupt)
        out, err = child.communicate(timeout=60)
        th.join(30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    text = err.decode()
    assert child.returncode in (-signal.SIGINT, 1), (child.returncode, text)
    assert b"finished" not in out
    assert text.rstrip().endswith("KeyboardInterrupt"), text
    for bad in ("terminate called", "vkrot.Error", "vkrot.errors", "Abort"):
        assert bad not in text, text
    assert listing(work) == [], "partial or temporary file left"
