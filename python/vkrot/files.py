"""Point-cloud files: the CLI's streaming job (`vkrot rotate`) and whole-file reads and writes.

    import tqdm, vkrot
    stats = vkrot.transform_file("scan.ply", "out.ply", rotation=[0, 0, 0.7071068, 0.7071068],
                                 translation=[10, 0, 0], progress=tqdm.tqdm(unit="pt"))
    points, props = vkrot.read_points("out.ply")        # (N, 3) array, dict of arrays
    vkrot.write_points("copy.ply", points, props, format="binary")

transform_file streams (memory bounded by a few chunks whatever the file size) and runs without
the GIL; read_points / write_points hold the whole file in memory. Every output is all or
nothing: it is written to a temporary file and renamed into place when complete, so a failed or
interrupted call leaves no output and a pre-existing file untouched.

Poses (rotation=, deskew poses, vkrot.dask jobs) may be: a (4,) quaternion x, y, z, w (SciPy's
order; any non-zero length), a (4, 4) rigid matrix (row-major, as `--matrix`; a scale, shear,
reflection or perspective row is rejected) or (3, 3) rotation matrix, any object with as_quat()
(vkrot.Rotation, scipy's Rotation: one rotation), or a pair (rotation, translation).
"""

import os
import threading

import numpy as np

from .errors import InvalidArgumentError

__all__ = ["transform_file", "read_points", "write_points", "default_engine"]

_lock = threading.Lock()
_engines = {}          # backend -> Engine: one per process and backend
_engines_created = 0   # in this process (vkrot.dask.worker_engines reports it per worker)


def _after_fork_in_child():
    # A device is not shared across processes: a forked child creates its own.
    global _lock, _engines, _engines_created
    _lock = threading.Lock()
    _engines = {}
    _engines_created = 0


os.register_at_fork(after_in_child=_after_fork_in_child)


def default_engine(backend="auto"):
    """The process's shared vkrot.Engine for `backend`, created on first use.

    transform_file uses it when no engine is given, and so does every task vkrot.dask runs on a
    worker: a device is created once per process, not once per file (an Engine is thread-safe,
    so threads share it). After a fork the child creates its own."""
    global _engines_created
    with _lock:
        engine = _engines.get(backend)
        if engine is None:
            from . import _core
            engine = _core.Engine(backend=backend)
            _engines[backend] = engine
            _engines_created += 1
        return engine


def engines_created():
    """How many Engines default_engine() has created in this process (normally 0 or 1)."""
    return _engines_created


def _vector(value, n, what):
    a = np.asarray(value, dtype=np.float64)
    if a.shape != (n,):
        raise InvalidArgumentError(f"{what} must have shape ({n},), got {a.shape}")
    return [float(v) for v in a]


def pose_arg(pose, what="pose", translation=None):
    """A pose (see the module's docstring) as the extension takes it: (kind, values, t)."""
    t = [0.0, 0.0, 0.0] if translation is None else _vector(translation, 3, f"{what} translation")
    if isinstance(pose, tuple) and len(pose) == 2:
        rotation, extra = pose
        kind, values, t0 = pose_arg(rotation, what)
        t1 = _vector(extra, 3, f"{what} translation")
        return kind, values, [a + b + c for a, b, c in zip(t0, t1, t)]
    if hasattr(pose, "as_quat"):
        q = np.asarray(pose.as_quat(), dtype=np.float64)
        if q.shape != (4,):
            raise InvalidArgumentError(
                f"{what}: one rotation is needed, got as_quat() of shape {q.shape}")
        return "quat", [float(v) for v in q], t
    a = np.asarray(pose, dtype=np.float64)
    if a.shape == (4,):
        return "quat", [float(v) for v in a], t
    if a.shape in ((4, 4), (3, 3)):
        return "matrix", [float(v) for v in a.ravel()], t
    raise InvalidArgumentError(
        f"{what}: expected a (4,) quaternion (x, y, z, w), a (4, 4) or (3, 3) matrix, an object "
        f"with as_quat() or a (rotation, translation) pair; got an array of shape {a.shape}")


def _progress_callable(progress):
    """progress -> f(points, total_points): a callable as is, a tqdm-like object's update()."""
    if progress is None:
        return None
    update = getattr(progress, "update", None)
    if update is None:
        if not callable(progress):
            raise InvalidArgumentError("progress must be a callable (points, total_points) or "
                                       "an object with update(n), such as tqdm.tqdm()")
        return progress
    state = {"last": 0}

    def call(points, total):
        if total is not None and getattr(progress, "total", 0) is None:
            progress.total = total
            if hasattr(progress, "refresh"):
                progress.refresh()
        if points > state["last"]:
            update(points - state["last"])
            state["last"] = points
    return call


def _deskew_arg(deskew):
    if isinstance(deskew, dict):
        unknown = set(deskew) - {"start_pose", "end_pose", "time_property", "time_range"}
        if unknown:
            raise InvalidArgumentError(f"deskew: unknown keys {sorted(unknown)}")
        try:
            start, end, prop = deskew["start_pose"], deskew["end_pose"], deskew["time_property"]
        except KeyError as e:
            raise InvalidArgumentError(f"deskew needs start_pose, end_pose and time_property "
                                       f"(missing {e})") from None
        time_range = deskew.get("time_range")
    else:
        items = tuple(deskew)
        if len(items) not in (3, 4):
            raise InvalidArgumentError("deskew is (start_pose, end_pose, time_property"
                                       "[, time_range])")
        start, end, prop = items[:3]
        time_range = items[3] if len(items) == 4 else None
    if time_range is not None:
        time_range = _vector(time_range, 2, "deskew time_range")
    return (pose_arg(start, "deskew start_pose"), pose_arg(end, "deskew end_pose"), str(prop),
            time_range)


def transform_file(src, dst, *, rotation=None, translation=None, center=None, deskew=None,
                   check=False, progress=None, format="same", engine=None):
    """Transforms the point-cloud file `src` into `dst`, streaming, as `vkrot rotate` does.

    PLY (ascii, binary either endianness) or XYZ / CSV text in; `format` "same" (the input's),
    "ascii", "binary" (= "binary_little_endian"), "binary_big_endian" or "xyz" out. Positions
    x, y, z become R (p - c) + c + t (computed in double on the host around float32 kernels:
    see the CLI's documentation); normals nx, ny, nz are rotated; every other property, element,
    comment and face passes through unchanged (byte for byte when the encoding is kept).

    rotation:    a pose (module docstring): (4,) quaternion xyzw, (4, 4) rigid matrix, an object
                 with as_quat(), or (rotation, translation). None: the identity.
    translation: (3,) added after the rotation (and after a matrix's own translation).
    center:      (3,) point to rotate about, or "centroid" (a first pass over the file).
    deskew:      per-point interpolation between two poses by a time property (LiDAR
                 de-skew): a dict or tuple (start_pose, end_pose, time_property,
                 time_range=None); time_range None: the property's min and max (a first pass).
                 Not combined with rotation / translation / center.
    check:       compare every output point with the exact result and raise vkrot.Error if one
                 is beyond its documented bound (nothing is written then).
    progress:    a callable progress(points, total_points) (total None for XYZ), or an object
                 with update(n) such as tqdm.tqdm() (its total is set from the PLY vertex
                 count). Called about five times a second and once at the end, with the GIL;
                 an exception it raises (or Ctrl-C) stops the job and leaves no output.
    engine:      a vkrot.Engine; None: default_engine() (one per process).

    Returns the job's statistics as a dict: points, bytes_read, bytes_written, seconds,
    input_format, output_format, has_normals, pose_quat_xyzw, pose_translation, centroid,
    time_range, the per-stage seconds and, with check, check_max_abs / check_max_rel /
    check_max_bound_use / check_worst. Raises vkrot.InputError for bad data (the file and its
    line or byte offset are named), vkrot.InvalidArgumentError for a bad job, vkrot.IoError for
    OS errors; on any error no output file remains and an existing dst is untouched.
    The GIL is released while the job runs.
    """
    from . import _core
    rigid = None
    centroid = False
    center_arg = None
    if deskew is not None:
        if rotation is not None or translation is not None or center is not None:
            raise InvalidArgumentError("deskew is its own transform: do not combine it with "
                                       "rotation, translation or center")
        deskew_arg = _deskew_arg(deskew)
    else:
        deskew_arg = None
        if rotation is not None or translation is not None:
            rigid = pose_arg([0.0, 0.0, 0.0, 1.0] if rotation is None else rotation,
                             "rotation", translation)
        if isinstance(center, str):
            if center != "centroid":
                raise InvalidArgumentError(f"center must be (3,) or \"centroid\", not {center!r}")
            centroid = True
        elif center is not None:
            center_arg = _vector(center, 3, "center")
    if engine is None:
        engine = default_engine()
    return _core._transform_file(engine, os.fspath(src), os.fspath(dst), rigid, center_arg,
                                 centroid, deskew_arg, bool(check), _progress_callable(progress),
                                 str(format))


def read_points(path):
    """Reads a whole PLY or XYZ file: returns (points, properties).

    points: (N, 3) float32 when the file stores x, y, z as float32, else float64. properties:
    a dict name -> (N,) array of every other scalar vertex property (PLY: in its stored dtype,
    normals included; XYZ: the columns a header line names, from the fourth on, float64).
    Faces and other elements are not returned. vkrot.InputError names the line or byte offset of
    malformed data. For files that fit in memory (transform_file streams any size)."""
    from . import _core
    return _core.read_points(os.fspath(path))


_INT_DTYPES = (np.int8, np.uint8, np.int16, np.uint16, np.int32, np.uint32)


def _property_array(name, values, n):
    a = np.asarray(values)
    if a.dtype == np.bool_:
        a = a.astype(np.uint8)
    elif a.dtype == np.float16:
        a = a.astype(np.float32)
    elif a.dtype.kind in "iu" and a.dtype.itemsize == 8:
        for t in (np.int32, np.uint32) if a.dtype.kind == "i" else (np.uint32,):
            info = np.iinfo(t)
            if a.size == 0 or (a.min() >= info.min and a.max() <= info.max):
                a = a.astype(t)
                break
        else:
            raise InvalidArgumentError(f"property '{name}': 64-bit integers beyond the 32-bit "
                                       f"range have no PLY type")
    if a.ndim != 1 or a.shape[0] != n:
        raise InvalidArgumentError(f"property '{name}' must be a 1-D array of {n} values (one "
                                   f"per point), got shape {a.shape}")
    return np.ascontiguousarray(a)


def write_points(path, points, properties=None, format="binary"):
    """Writes points (and per-point properties) to a new PLY or XYZ file, all or nothing.

    points: (N, 3); float32 and float64 are stored as such, anything else as float64; every
    coordinate must be finite. properties: a dict name -> (N,) array (int8/16/32, uint8/16/32,
    float32, float64; bool as uint8; int64 when its values fit 32 bits), written after x, y, z
    in the dict's order. format: "binary" (= "binary_little_endian"), "binary_big_endian",
    "ascii" (PLY, the shortest text that reads back to each value) or "xyz" (one "x y z ..."
    line per point, with a header line naming the columns when there are properties).
    read_points reads every one of them back (XYZ: properties as float64)."""
    from . import _core
    p = np.asarray(points)
    if p.dtype not in (np.float32, np.float64):
        p = p.astype(np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InvalidArgumentError(f"points must be an (N, 3) array, got shape {p.shape}")
    p = np.ascontiguousarray(p)
    props = [(str(k), _property_array(k, v, p.shape[0])) for k, v in (properties or {}).items()]
    _core._write_points(os.fspath(path), p, props, str(format))
