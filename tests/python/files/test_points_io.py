"""vkrot.read_points / vkrot.write_points: round trips through PLY binary (both byte orders),
PLY ascii and XYZ with properties kept; stored dtypes; bad input named by line or byte offset;
all-or-nothing output."""

import os

import numpy as np
import pytest

import vkrot
from plyfiles import VERTEX, make_ply, make_xyz

FORMATS = ["binary", "binary_big_endian", "ascii", "xyz"]


def sample(n, dtype, seed=0):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-1e3, 1e3, (n, 3)).astype(dtype)
    props = {
        "intensity": rng.uniform(0, 1, n).astype(np.float32),
        "time": rng.uniform(0, 1e5, n),
        "red": rng.integers(0, 256, n).astype(np.uint8),
        "ring": rng.integers(-128, 128, n).astype(np.int8),
        "label": rng.integers(-2**31, 2**31, n).astype(np.int32),
        "id": rng.integers(0, 2**32, n).astype(np.uint32),
        "u16": rng.integers(0, 2**16, n).astype(np.uint16),
        "i16": rng.integers(-2**15, 2**15, n).astype(np.int16),
    }
    return points, props


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_round_trip(tmp_path, fmt, dtype):
    points, props = sample(777, dtype, seed=1)
    path = tmp_path / ("p.xyz" if fmt == "xyz" else "p.ply")
    vkrot.write_points(path, points, props, format=fmt)
    got, got_props = vkrot.read_points(path)
    assert list(got_props) == list(props)
    if fmt == "xyz":
        # Text: float32 printed as the shortest text of the float, read back as float64.
        assert got.dtype == np.float64
        assert np.array_equal(got.astype(dtype), points)
        for k, v in props.items():
            assert got_props[k].dtype == np.float64
            assert np.array_equal(got_props[k].astype(v.dtype), v), k
    else:
        assert got.dtype == dtype and np.array_equal(got, points)
        for k, v in props.items():
            assert got_props[k].dtype == v.dtype and np.array_equal(got_props[k], v), k
    os.remove(path)
    assert os.listdir(tmp_path) == []


def test_no_properties_and_empty(tmp_path):
    pts = np.arange(12, dtype=np.float64).reshape(4, 3)
    vkrot.write_points(tmp_path / "a.xyz", pts, format="xyz")
    assert (tmp_path / "a.xyz").read_text() == "0 1 2\n3 4 5\n6 7 8\n9 10 11\n"
    got, props = vkrot.read_points(tmp_path / "a.xyz")
    assert np.array_equal(got, pts) and props == {}
    vkrot.write_points(tmp_path / "e.ply", np.zeros((0, 3), np.float32))
    got, props = vkrot.read_points(tmp_path / "e.ply")
    assert got.shape == (0, 3) and got.dtype == np.float32 and props == {}
    # Lists and other dtypes are converted: ints to float64 points, bool to uint8, small int64.
    vkrot.write_points(tmp_path / "c.ply", [[1, 2, 3]], {"flag": [True], "n": np.array([5])})
    got, props = vkrot.read_points(tmp_path / "c.ply")
    assert got.dtype == np.float64 and props["flag"].dtype == np.uint8
    assert props["n"].dtype == np.int32 and props["n"][0] == 5


def test_reads_a_foreign_ply_with_normals_and_faces(tmp_path):
    for fmt in ("binary_little_endian", "ascii"):
        path = tmp_path / f"{fmt}.ply"
        v = make_ply(path, n=321, seed=3, fmt=fmt, faces=4)
        points, props = vkrot.read_points(path)
        assert points.dtype == np.float32
        assert np.array_equal(points, np.stack([v["x"], v["y"], v["z"]], axis=1))
        assert list(props) == [n for n in VERTEX.names if n not in "xyz"]
        for name in props:
            assert props[name].dtype == VERTEX[name]
            assert np.array_equal(props[name], v[name]), name


def test_reads_xyz_text(tmp_path):
    p = make_xyz(tmp_path / "a.xyz", n=200, seed=4)
    got, props = vkrot.read_points(tmp_path / "a.xyz")
    assert np.array_equal(got, p) and props == {}
    (tmp_path / "h.csv").write_text("x,y,z,intensity\n1,2,3,0.5\n4,5,6,0.25\n")
    got, props = vkrot.read_points(tmp_path / "h.csv")
    assert np.array_equal(props["intensity"], [0.5, 0.25])


def test_written_files_are_what_the_cli_reads(tmp_path, cli):
    points, props = sample(100, np.float32, seed=5)
    vkrot.write_points(tmp_path / "w.ply", points, props)
    cli("rotate", "--quat-xyzw=0,0,0,1", tmp_path / "w.ply", "-o", tmp_path / "same.ply")
    # The identity through the streaming job: every byte kept.
    assert (tmp_path / "same.ply").read_bytes() == (tmp_path / "w.ply").read_bytes()


@pytest.mark.parametrize("content,where", [
    (b"ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\n"
     b"property float y\nproperty float z\nend_header\n" + bytes(50), "byte offset"),
    (b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
     b"property float z\nend_header\n1 2 3\n4 five 6\n", "line 9"),
    (b"ply\nformat ascii 1.0\nelement vertex 2\nproperty flot x\nend_header\n", "line 4"),
    (b"1 2 3\n4 5 6\n7 8 nine\n", "line 3"),
    (b"", "empty"),
])
def test_bad_input_names_where(tmp_path, content, where):
    path = tmp_path / "bad.ply"
    path.write_bytes(content)
    with pytest.raises(vkrot.InputError) as e:
        vkrot.read_points(path)
    assert str(path) in str(e.value) and where in str(e.value), str(e.value)


def test_missing_file(tmp_path):
    with pytest.raises(vkrot.IoError):
        vkrot.read_points(tmp_path / "nope.ply")


@pytest.mark.parametrize("points,props,exc", [
    (np.array([[0, 0, np.nan]]), None, vkrot.InvalidArgumentError),
    (np.zeros((3, 2)), None, vkrot.InvalidArgumentError),
    (np.zeros((3, 3)), {"a": np.zeros(2)}, vkrot.InvalidArgumentError),
    (np.zeros((3, 3)), {"x": np.zeros(3)}, vkrot.InvalidArgumentError),
    (np.zeros((3, 3)), {"bad name": np.zeros(3)}, vkrot.InvalidArgumentError),
    (np.zeros((3, 3)), {"c": np.zeros(3, np.complex64)}, vkrot.InvalidArgumentError),
    (np.zeros((3, 3)), {"big": np.array([0, 1, 2**40])}, vkrot.InvalidArgumentError),
])
def test_bad_arrays_write_nothing(tmp_path, points, props, exc):
    old = tmp_path / "old.ply"
    old.write_bytes(b"previous")
    for target in (tmp_path / "new.ply", old):
        with pytest.raises(exc):
            vkrot.write_points(target, points, props)
    assert old.read_bytes() == b"previous"
    assert os.listdir(tmp_path) == ["old.ply"]
    with pytest.raises(vkrot.InvalidArgumentError, match="format"):
        vkrot.write_points(tmp_path / "f.ply", np.zeros((1, 3)), format="las")
    assert os.listdir(tmp_path) == ["old.ply"]
