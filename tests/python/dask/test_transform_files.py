"""vkrot.dask.transform_files on a two-process LocalCluster: outputs equal a serial run byte for
byte, one Engine per worker process, a worker killed mid-run, a corrupt input."""

import fcntl
import os
import signal
import struct
import termios
import threading
import time

import pytest

import vkrot
import vkrot.dask
from conftest import N_FILES, pose_of


def jobs_into(inputs, out_dir, poses=pose_of):
    return [(src, str(out_dir / os.path.basename(src)), poses(i)) for i, src in enumerate(inputs)]


def assert_outputs(out_dir, serial, names=None):
    names = sorted(serial) if names is None else sorted(names)
    assert sorted(os.listdir(out_dir)) == names, "a partial, temporary or missing file"
    for n in names:
        assert (out_dir / n).read_bytes() == serial[n], n


def test_outputs_equal_a_serial_run_one_engine_per_worker(client, inputs, serial, tmp_path):
    rows = vkrot.dask.transform_files(jobs_into(inputs, tmp_path), client, timeout=60)
    assert_outputs(tmp_path, serial)
    assert [r["src"] for r in rows] == inputs
    for r in rows:
        assert r["error"] is None
        assert r["bytes"] == os.path.getsize(r["dst"])
        assert r["points"] > 0 and r["seconds"] > 0
    worker_pids = {info["pid"] for info in vkrot.dask.worker_engines(client).values()}
    used = [r["worker_pid"] for r in rows]
    assert set(used) <= worker_pids and os.getpid() not in used
    # A worker ran several files with one Engine: a device per worker, not per file.
    assert max(used.count(p) for p in set(used)) >= 2
    for info in vkrot.dask.worker_engines(client).values():
        assert info["engines_created"] == (1 if info["pid"] in used else 0), info


def test_paths_with_one_pose_and_the_threaded_scheduler(client, inputs, tmp_path):
    class Rot:  # duck-typed like vkrot.Rotation
        def __init__(self, q):
            self.q = q

        def as_quat(self):
            return self.q
    import numpy as np
    q = np.array([0.0, 0.0, np.sin(0.2), np.cos(0.2)])
    expected = tmp_path / "expected"
    expected.mkdir()
    for src in inputs[:5]:
        vkrot.transform_file(src, expected / os.path.basename(src), rotation=q,
                             translation=[1, 2, 3])
    for k, out in enumerate(["cluster", "threads"]):
        d = tmp_path / out
        d.mkdir()
        rows = vkrot.dask.transform_files(inputs[:5], client=None if k == 0 else "threads",
                                          output=d, pose=(Rot(q), [1, 2, 3]), timeout=60)
        assert [r["dst"] for r in rows] == [str(d / os.path.basename(s)) for s in inputs[:5]]
        for src in inputs[:5]:
            n = os.path.basename(src)
            assert (d / n).read_bytes() == (expected / n).read_bytes()
        # client=None: the default client (the cluster's workers); "threads": this process.
        pids = {r["worker_pid"] for r in rows}
        assert (os.getpid() not in pids) if k == 0 else (pids == {os.getpid()})


def test_bad_jobs_are_rejected_before_any_task(tmp_path, inputs):
    with pytest.raises(vkrot.InvalidArgumentError, match="jobs\\[1\\]"):
        vkrot.dask.transform_files([(inputs[0], str(tmp_path / "a"), pose_of(0)),
                                    (inputs[1], str(tmp_path / "b"), [[2, 0], [0, 2]])], "threads")
    with pytest.raises(vkrot.InvalidArgumentError, match="output="):
        vkrot.dask.transform_files(inputs[:2], "threads", pose=pose_of(0))
    with pytest.raises(vkrot.InvalidArgumentError, match="same output"):
        vkrot.dask.transform_files([(inputs[0], str(tmp_path / "a"), pose_of(0)),
                                    (inputs[1], str(tmp_path / "a"), pose_of(0))], "threads")
    assert os.listdir(tmp_path) == []


def readers_of(path, pids):
    """The pids among `pids` that have `path` open."""
    found = []
    for pid in pids:
        try:
            for fd in os.listdir(f"/proc/{pid}/fd"):
                try:
                    if os.readlink(f"/proc/{pid}/fd/{fd}") == str(path):
                        found.append(pid)
                        break
                except OSError:
                    pass
        except OSError:
            pass
    return found


def unread(fd):
    """Bytes waiting in the pipe `fd`."""
    return struct.unpack("i", fcntl.ioctl(fd, termios.FIONREAD, b"\0\0\0\0"))[0]


def has_open_under(pid, directory):
    """Whether process `pid` has a file open in `directory` (its temporary output)."""
    try:
        return any(os.readlink(f"/proc/{pid}/fd/{fd}").startswith(str(directory) + os.sep)
                   for fd in os.listdir(f"/proc/{pid}/fd"))
    except OSError:
        return False


def wait_for_reader(client, path, exclude=(), timeout=45):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            pids = [p for p in client.run(os.getpid).values() if p not in exclude]
        except Exception:  # noqa: BLE001 - a worker restarting
            pids = []
        found = readers_of(path, pids)
        if found:
            return found[0]
        time.sleep(0.05)
    raise AssertionError(f"no worker opened {path} within {timeout} s")


def test_a_worker_killed_mid_run(client, inputs, serial, tmp_path):
    """File 7 is read from a FIFO that gets part of its bytes, then its worker is SIGKILLed while
    the task is mid-run (its temporary output open); Dask reruns it on another worker, which
    gets the whole file, and every output is right with no partial or temporary file left."""
    out = tmp_path / "out"
    out.mkdir()
    fifo = tmp_path / "scan07.ply"
    os.mkfifo(fifo)
    writer = os.open(fifo, os.O_RDWR)  # a writer, so the readers' open() does not block
    jobs = jobs_into(inputs, out)
    jobs[7] = (str(fifo), jobs[7][1], jobs[7][2])
    result = {}

    def run():
        try:
            result["rows"] = vkrot.dask.transform_files(jobs, client, timeout=90)
        except BaseException as e:  # noqa: BLE001 - checked below
            result["error"] = e
    th = threading.Thread(target=run, daemon=True)
    th.start()
    with open(inputs[7], "rb") as f:
        data = f.read()
    # The job reads the first 64 KiB before it parses the header and opens its output.
    first = 65536 + 4096
    assert len(data) > first + 4096
    try:
        victim = wait_for_reader(client, fifo)
        # Part of the file: the victim parses the header, opens its (temporary) output and
        # waits for the rest of its first chunk. Kill it once it has read every byte given.
        view = memoryview(data)[:first]
        while view:
            view = view[os.write(writer, view):]
        deadline = time.monotonic() + 30
        while not (unread(writer) == 0 and has_open_under(victim, out)):
            assert time.monotonic() < deadline, "the first worker did not start writing"
            time.sleep(0.02)
        os.kill(victim, signal.SIGKILL)
        wait_for_reader(client, fifo, exclude=(victim,))
        view = memoryview(data)  # the rerun reads the whole file from the start
        while view:
            view = view[os.write(writer, view):]
    finally:
        os.close(writer)
    th.join(120)
    assert not th.is_alive(), "transform_files did not return"
    assert "error" not in result, result.get("error")
    rows = result["rows"]
    assert all(r["error"] is None for r in rows)
    assert rows[7]["worker_pid"] != victim
    assert_outputs(out, serial)


def test_a_corrupt_input_fails_its_own_task_only(client, inputs, serial, tmp_path):
    bad = tmp_path / "scan05.ply"
    with open(inputs[5], "rb") as f:
        bad.write_bytes(f.read()[:-100])
    out = tmp_path / "out"
    out.mkdir()
    jobs = jobs_into(inputs, out)
    jobs[5] = (str(bad), jobs[5][1], jobs[5][2])
    with pytest.raises(vkrot.InputError) as e:
        vkrot.dask.transform_files(jobs, client, timeout=60)
    assert str(bad) in str(e.value) and "byte offset" in str(e.value), str(e.value)
    rows = e.value.table
    assert [r["error"] is None for r in rows] == [i != 5 for i in range(N_FILES)]
    assert rows[5]["error"].startswith("InputError: ") and str(bad) in rows[5]["error"]
    names = [n for n in sorted(serial) if n != "scan05.ply"]
    assert_outputs(out, serial, names)
    # errors="report": the same table returned.
    out2 = tmp_path / "out2"
    out2.mkdir()
    jobs = [(s, str(out2 / os.path.basename(d)), p) for s, d, p in jobs]
    rows = vkrot.dask.transform_files(jobs, client, errors="report", timeout=60)
    assert rows[5]["points"] is None and "byte offset" in rows[5]["error"]
    assert_outputs(out2, serial, names)
