"""vkrot.transform_file against the CLI's `vkrot rotate` on the same files, byte for byte; its
progress reports; all-or-nothing output on every failure."""

import io
import os
import threading
import time

import numpy as np
import pytest
import tqdm

import vkrot
from plyfiles import csv, make_ply, make_xyz

Q = np.array([0.1, -0.4, 0.3, 0.85])
Q = Q / np.linalg.norm(Q)          # x, y, z, w
T = np.array([12.5, -3.0, 1e3])


def rigid_matrix(q, t):
    x, y, z, w = q
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = t
    return m


class DuckRotation:
    """Anything with as_quat() (vkrot.Rotation, SciPy's) is a rotation."""

    def __init__(self, q):
        self.q = np.asarray(q)

    def as_quat(self):
        return self.q


# (name, transform_file keywords, the CLI's flags)
CASES = [
    ("quat", dict(rotation=Q), [f"--quat-xyzw={csv(Q)}"]),
    ("quat+translate", dict(rotation=Q, translation=T),
     [f"--quat-xyzw={csv(Q)}", f"--translate={csv(T)}"]),
    ("matrix", dict(rotation=rigid_matrix(Q, T)), [f"--matrix={csv(rigid_matrix(Q, T))}"]),
    ("center", dict(rotation=Q, center=[1.5, -2, 3]),
     [f"--quat-xyzw={csv(Q)}", "--center=1.5,-2,3"]),
    ("centroid", dict(rotation=Q, center="centroid"),
     [f"--quat-xyzw={csv(Q)}", "--center", "centroid"]),
    ("ascii out", dict(rotation=Q, format="ascii"), [f"--quat-xyzw={csv(Q)}", "--format", "ascii"]),
    ("big-endian out", dict(rotation=Q, format="binary_big_endian"),
     [f"--quat-xyzw={csv(Q)}", "--format", "binary_big_endian"]),
    ("xyz out", dict(rotation=Q, translation=T, format="xyz"),
     [f"--quat-xyzw={csv(Q)}", f"--translate={csv(T)}", "--format", "xyz"]),
    ("deskew", dict(deskew=dict(start_pose=[0, 0, 0, 1], end_pose=(Q, T), time_property="time")),
     ["--start-quat-wxyz=1,0,0,0", f"--end-quat-wxyz={csv(np.roll(Q, 1))}",
      f"--end-translate={csv(T)}", "--time-property", "time"]),
    ("deskew range", dict(deskew=([0, 0, 0, 1], Q, "time", (0.0, 0.2))),
     ["--start-quat-wxyz=1,0,0,0", f"--end-quat-wxyz={csv(np.roll(Q, 1))}",
      "--time-property", "time", "--time-range=0,0.2"]),
]


@pytest.mark.parametrize("name,kwargs,flags", CASES, ids=[c[0] for c in CASES])
def test_same_bytes_as_the_cli(tmp_path, cli, engine, name, kwargs, flags):
    src = tmp_path / "in.ply"
    make_ply(src, n=3000, seed=1, faces=5)
    ours, theirs = tmp_path / "ours.ply", tmp_path / "cli.ply"
    stats = vkrot.transform_file(src, ours, engine=engine, **kwargs)
    cli("rotate", *flags, "--backend", "cpu-fast", src, "-o", theirs)
    assert ours.read_bytes() == theirs.read_bytes()
    assert stats["points"] == 3000
    assert stats["bytes_written"] == ours.stat().st_size
    assert stats["has_normals"]


@pytest.mark.parametrize("fmt", ["ascii", "binary_big_endian"])
def test_other_encodings_and_xyz_input_as_the_cli(tmp_path, cli, engine, fmt):
    src = tmp_path / "in.ply"
    make_ply(src, n=500, seed=2, fmt=fmt)
    xyz = tmp_path / "in.xyz"
    make_xyz(xyz, n=500, seed=3)
    for s in (src, xyz):
        ours, theirs = tmp_path / ("ours" + s.suffix), tmp_path / ("cli" + s.suffix)
        vkrot.transform_file(s, ours, rotation=Q, translation=T, engine=engine)
        cli("rotate", f"--quat-xyzw={csv(Q)}", f"--translate={csv(T)}", "--backend", "cpu-fast",
            s, "-o", theirs)
        assert ours.read_bytes() == theirs.read_bytes()


def test_default_engine_is_shared_and_matches_the_cli_default(tmp_path, cli):
    src = tmp_path / "in.ply"
    make_ply(src, n=800, seed=4)
    vkrot.transform_file(src, tmp_path / "a.ply", rotation=Q)
    vkrot.transform_file(src, tmp_path / "b.ply", rotation=DuckRotation(Q))
    cli("rotate", f"--quat-xyzw={csv(Q)}", src, "-o", tmp_path / "cli.ply")
    assert (tmp_path / "a.ply").read_bytes() == (tmp_path / "cli.ply").read_bytes()
    assert (tmp_path / "b.ply").read_bytes() == (tmp_path / "cli.ply").read_bytes()
    from vkrot import files
    assert files.default_engine() is files.default_engine()
    assert files.engines_created() == 1


def test_rotation_forms_agree(tmp_path, engine):
    src = tmp_path / "in.ply"
    make_ply(src, n=400, seed=5)
    outs = []
    for i, kw in enumerate([dict(rotation=Q, translation=T), dict(rotation=(Q, T)),
                            dict(rotation=(DuckRotation(Q), T)),
                            dict(rotation=DuckRotation(Q), translation=T),
                            dict(rotation=2.5 * Q, translation=T)]):
        out = tmp_path / f"{i}.ply"
        vkrot.transform_file(src, out, engine=engine, **kw)
        outs.append(out.read_bytes())
    assert all(o == outs[0] for o in outs)


def test_check_reports_the_bound(tmp_path, engine):
    src = tmp_path / "in.ply"
    make_ply(src, n=2000, seed=6)
    stats = vkrot.transform_file(src, tmp_path / "o.ply", rotation=Q, translation=T, check=True,
                                 engine=engine)
    assert 0 < stats["check_max_bound_use"] <= 1
    assert stats["check_max_abs"] > 0


def only(tmp_path, *names):
    assert sorted(os.listdir(tmp_path)) == sorted(names), "partial or temporary file left"


@pytest.mark.parametrize("bad,kwargs", [
    ("scale", dict(rotation=np.diag([2.0, 2.0, 2.0, 1.0]))),
    ("reflection", dict(rotation=np.diag([1.0, 1.0, -1.0, 1.0]))),
    ("perspective", dict(rotation=np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0],
                                            [0, 0, 0.1, 1]], float))),
    ("zero quaternion", dict(rotation=[0, 0, 0, 0])),
    ("shape", dict(rotation=[1, 0, 0])),
    ("batch as_quat", dict(rotation=DuckRotation(np.tile(Q, (2, 1))))),
    ("center word", dict(rotation=Q, center="middle")),
    ("deskew and rotation", dict(rotation=Q, deskew=(Q, Q, "time"))),
    ("no time property", dict(deskew=(Q, Q, "nope"))),
    ("format", dict(rotation=Q, format="las")),
])
def test_bad_jobs_are_rejected_before_output(tmp_path, engine, bad, kwargs):
    src = tmp_path / "in.ply"
    make_ply(src, n=100)
    with pytest.raises(vkrot.InvalidArgumentError):
        vkrot.transform_file(src, tmp_path / "out.ply", engine=engine, **kwargs)
    only(tmp_path, "in.ply")


def corrupt_files(tmp_path):
    """(file, a fragment of the message naming where): truncated binary, bad ascii, bad XYZ."""
    trunc = tmp_path / "trunc.ply"
    make_ply(trunc, n=200)
    trunc.write_bytes(trunc.read_bytes()[:-37])
    asc = tmp_path / "bad_ascii.ply"
    make_ply(asc, n=50, fmt="ascii")
    lines = asc.read_text().splitlines(True)
    header_lines = next(i for i, l in enumerate(lines) if l.startswith("end_header")) + 1
    lines[header_lines + 20] = "1.0 2.0 zwei 0 0 1 7 0.5\n"
    asc.write_text("".join(lines))
    xyz = tmp_path / "bad.xyz"
    xyz.write_text("1 2 3\n4 5 6\n7 8\n")
    return [(trunc, "byte offset"), (asc, f"line {header_lines + 21}"), (xyz, "line 3")]


def test_corrupt_inputs_raise_input_error_and_leave_no_output(tmp_path, engine):
    for path, where in corrupt_files(tmp_path):
        dst = tmp_path / "out" / ("new" + path.suffix)
        dst.parent.mkdir(exist_ok=True)
        with pytest.raises(vkrot.InputError) as e:
            vkrot.transform_file(path, dst, rotation=Q, engine=engine)
        assert str(path) in str(e.value) and where in str(e.value), str(e.value)
        assert isinstance(e.value, ValueError)
        only(dst.parent)
        # A pre-existing output is untouched.
        old = dst.parent / ("old" + path.suffix)
        old.write_bytes(b"previous contents")
        with pytest.raises(vkrot.InputError):
            vkrot.transform_file(path, old, rotation=Q, engine=engine)
        assert old.read_bytes() == b"previous contents"
        only(dst.parent, old.name)
        old.unlink()


def test_missing_input_is_an_io_error(tmp_path, engine):
    with pytest.raises(vkrot.IoError):
        vkrot.transform_file(tmp_path / "none.ply", tmp_path / "o.ply", rotation=Q, engine=engine)
    only(tmp_path)


def test_progress_callback_and_tqdm(tmp_path, engine):
    src = tmp_path / "in.ply"
    make_ply(src, n=5000, seed=7)
    calls = []
    vkrot.transform_file(src, tmp_path / "a.ply", rotation=Q, engine=engine,
                         progress=lambda points, total: calls.append((points, total)))
    assert calls and calls[-1] == (5000, 5000)
    assert all(a[0] <= b[0] for a, b in zip(calls, calls[1:]))
    bar = tqdm.tqdm(file=io.StringIO(), unit="pt")
    vkrot.transform_file(src, tmp_path / "b.ply", rotation=Q, engine=engine, progress=bar)
    assert bar.n == 5000 and bar.total == 5000
    bar.close()
    # XYZ: no total known.
    xyz = tmp_path / "in.xyz"
    make_xyz(xyz, n=300)
    calls.clear()
    vkrot.transform_file(xyz, tmp_path / "c.xyz", rotation=Q, engine=engine,
                         progress=lambda p, t: calls.append((p, t)))
    assert calls[-1] == (300, None)


class Stop(Exception):
    pass


def test_an_exception_in_the_callback_aborts_cleanly(tmp_path, engine):
    src = tmp_path / "in.ply"
    make_ply(src, n=3000, seed=8)

    def boom(points, total):
        raise Stop(f"stopped at {points}")
    with pytest.raises(Stop, match="stopped at"):
        vkrot.transform_file(src, tmp_path / "new.ply", rotation=Q, engine=engine, progress=boom)
    only(tmp_path, "in.ply")
    old = tmp_path / "old.ply"
    old.write_bytes(b"keep me")
    bar = tqdm.tqdm(file=io.StringIO())
    bar.update = boom_update = lambda n: (_ for _ in ()).throw(Stop("from update"))  # noqa: E731
    assert boom_update
    with pytest.raises(Stop, match="from update"):
        vkrot.transform_file(src, old, rotation=Q, engine=engine, progress=bar)
    assert old.read_bytes() == b"keep me"
    only(tmp_path, "in.ply", "old.ply")
    # The engine is still usable afterwards.
    vkrot.transform_file(src, tmp_path / "ok.ply", rotation=Q, engine=engine)


def test_the_gil_is_released_while_the_job_runs(tmp_path, engine):
    src = tmp_path / "big.xyz"
    make_xyz(src, n=300_000, seed=9)
    done = {}

    def job():
        t = time.perf_counter()
        vkrot.transform_file(src, tmp_path / "o.xyz", rotation=Q, engine=engine)
        done["seconds"] = time.perf_counter() - t
    th = threading.Thread(target=job)
    gaps, last = [], time.perf_counter()
    th.start()
    while th.is_alive():
        sum(range(2000))                      # Python bytecode: needs the GIL
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
    th.join(60)
    assert done["seconds"] > 0.05
    # Held for the whole job, the main thread would stall for about its duration.
    assert max(gaps) < max(0.5 * done["seconds"], 0.02), (max(gaps), done["seconds"])
    assert len(gaps) > 10


def test_the_cli_is_a_stdin_stdout_filter_for_rdd_pipe(cli):
    """`vkrot rotate` on XYZ text from standard input to standard output, as Spark's RDD.pipe
    runs it (the README's command): other columns and comment lines kept, an empty partition
    gives empty output."""
    flags = ["rotate", "--quat-wxyz=0.7071068,0,0,0.7071068", "--translate=10,0,0"]
    out = cli(*flags, stdin=b"1 0 0\n0 2 0 7 label\n# a comment\n0,0,3.5\n").decode()
    lines = out.splitlines()
    assert len(lines) == 4 and lines[2] == "# a comment"
    assert lines[1].endswith(" 7 label")
    rows = np.array([[float(v) for v in line.replace(",", " ").split()[:3]]
                     for line in (lines[0], lines[1], lines[3])])
    assert np.allclose(rows, [[10, 1, 0], [8, 0, 0], [10, 0, 3.5]], atol=1e-6)
    assert cli(*flags, stdin=b"") == b""
