"""Many point-cloud files on a Dask cluster: one vkrot.transform_file task per file.

    from distributed import Client
    import numpy as np, vkrot.dask

    client = Client("tcp://scheduler:8786")          # or LocalCluster(...), or None (below)
    pose = np.array([[0, -1, 0, 10], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], float)
    rows = vkrot.dask.transform_files([("in/a.ply", "out/a.ply", pose),
                                       ("in/b.ply", "out/b.ply", pose)], client)
    rows = vkrot.dask.transform_files(["in/a.ply", "in/b.ply"], client, output="out/", pose=pose)

Every worker needs vkrot importable (the same build installed on each machine) and the paths
must mean the same files there (a shared file system). Each worker process creates one Engine
on first use and keeps it (vkrot.files.default_engine): a device is created once per worker,
not per file; worker_engines(client) shows it. Each output is all or nothing (written to a
temporary file, renamed into place when complete), so a task that Dask reruns after a worker
died, or that fails, never leaves a partial file. No scheduler of vkrot's own: Dask's does the
placement, retries and recovery.
"""

import os
import uuid
import warnings

import numpy as np

from . import files
from .errors import InvalidArgumentError

__all__ = ["transform_files", "worker_engines"]

_RESERVED = ("rotation", "progress", "engine", "src", "dst")


def _canonical_pose(pose, what):
    """A picklable pose that transform_file takes, checked here (on the client) first."""
    if pose is None:
        raise InvalidArgumentError(f"{what}: no pose (give pose=, or (src, dst, pose) jobs)")
    if isinstance(pose, tuple) and len(pose) == 2:
        rotation, translation = pose
        files.pose_arg((rotation, translation), what)
        return (_canonical_pose(rotation, what), np.asarray(translation, np.float64))
    if hasattr(pose, "as_quat"):
        q = np.asarray(pose.as_quat(), dtype=np.float64)
        files.pose_arg(q, what)
        return q
    a = np.asarray(pose, dtype=np.float64)
    files.pose_arg(a, what)
    return a


def _jobs(jobs, output, pose):
    """[(src, dst, pose)] from either form of `jobs`."""
    jobs = list(jobs)
    out = []
    for i, job in enumerate(jobs):
        if isinstance(job, (str, os.PathLike)):
            if output is None:
                raise InvalidArgumentError("jobs given as paths need output= (a directory, or a "
                                           "callable src -> dst)")
            src = os.fspath(job)
            if callable(output):
                dst = os.fspath(output(src))
            else:
                dst = os.path.join(os.fspath(output), os.path.basename(src))
            out.append((src, dst, _canonical_pose(pose, f"jobs[{i}]")))
        else:
            try:
                src, dst, job_pose = job
            except (TypeError, ValueError):
                raise InvalidArgumentError(f"jobs[{i}]: expected a path or a (src, dst, pose) "
                                           f"tuple, got {job!r}") from None
            if pose is not None:
                raise InvalidArgumentError("pose= is for jobs given as paths; (src, dst, pose) "
                                           "jobs carry their own")
            out.append((os.fspath(src), os.fspath(dst), _canonical_pose(job_pose, f"jobs[{i}]")))
    dsts = [d for _, d, _ in out]
    if len(set(map(os.path.abspath, dsts))) != len(dsts):
        raise InvalidArgumentError("two jobs write the same output file")
    return out


_malloc_tuned = False


def _tune_malloc():
    """Undoes, in this worker process, what Dask's nanny's MALLOC_TRIM_THRESHOLD_=65536 does to
    the file job: an explicit trim threshold turns off glibc's dynamic mmap threshold, so every
    chunk buffer of the job (megabytes) is mmapped and page-faulted anew — jobs measured 5-10x
    slower. mallopt raises the mmap threshold to 64 MiB and the trim threshold to 256 MiB (what
    the job frees is reused by its next chunk). glibc only; once per process."""
    global _malloc_tuned
    if _malloc_tuned:
        return
    _malloc_tuned = True
    try:
        trim = int(os.environ.get("MALLOC_TRIM_THRESHOLD_", ""))
    except ValueError:
        return
    if trim >= 64 << 20:
        return
    try:
        import ctypes
        libc = ctypes.CDLL(None)
        m_trim_threshold, m_mmap_threshold = -1, -3  # glibc's malloc.h
        libc.mallopt(m_mmap_threshold, 64 << 20)
        libc.mallopt(m_trim_threshold, 256 << 20)
    except (OSError, AttributeError):
        pass


def _transform_one(src, dst, rotation, options, backend, tune_malloc=True):
    """One task: runs on a worker, with the worker process's Engine."""
    if tune_malloc:
        _tune_malloc()
    stats = files.transform_file(src, dst, rotation=rotation,
                                 engine=files.default_engine(backend), **options)
    return {"src": src, "dst": dst, "points": stats["points"], "seconds": stats["seconds"],
            "bytes": stats["bytes_written"], "worker_pid": os.getpid(), "error": None}


def _captured(src, dst, rotation, options, backend, tune_malloc):
    # The local threaded path: an exception becomes a value, so one file's failure does not
    # cancel the others.
    try:
        return _transform_one(src, dst, rotation, options, backend, tune_malloc)
    except Exception as e:  # noqa: BLE001 - reported per file
        return e


def _engine_info():
    return {"pid": os.getpid(), "engines_created": files.engines_created()}


def worker_engines(client):
    """{worker address: {"pid", "engines_created"}}: how many Engines each worker process has
    created (vkrot.files.default_engine) — 1 once it has run a task, however many files."""
    return client.run(_engine_info)


def _default_client():
    try:
        from distributed import default_client
    except ImportError:
        return None
    try:
        return default_client()
    except ValueError:  # no client in this process
        return None


def transform_files(jobs, client=None, *, output=None, pose=None, errors="raise", retries=0,
                    timeout=None, backend="auto", as_frame=False, tune_malloc=True, **options):
    """Transforms many point-cloud files, one Dask task per file; returns one row per file.

    jobs:    (src, dst, pose) tuples; or paths (str / os.PathLike) with output= (a directory:
             dst is output/<name of src>; or a callable src -> dst) and one pose=. A pose is a
             (4, 4) rigid matrix (row-major, as `vkrot rotate --matrix`), a (4,) quaternion
             x, y, z, w, an object with as_quat() (vkrot.Rotation), or (rotation,
             translation). Poses are checked here before any task starts.
    client:  a distributed.Client; None: the default client of this process if there is one
             (distributed.default_client(): the last Client created), else the files are done
             here, by Dask's local threaded scheduler (dask.compute(scheduler="threads")) with
             this process's Engine shared by the threads; "threads": that local scheduler
             even when a client exists.
    options: transform_file's other keywords (translation, center, check, format, deskew...).
    errors:  "raise" (default): once every task has ended, raise the first failure's exception
             (a vkrot.InputError naming the file and the line or byte offset, ...), with the
             whole table in its attribute .table; "report": return the table, failed rows with
             "error" set ("InputError: <vkrot's message>") and points/seconds/bytes None.
    retries: Dask retries of a task that raised (bad input fails again: 0 by default). A task
             whose worker died is rescheduled by Dask anyway (distributed's allowed-failures).
    timeout: seconds to wait for all tasks (None: no limit); on expiry the unfinished tasks are
             cancelled and distributed's TimeoutError is raised.
    backend: the Engine each worker process creates ("auto": a GPU when the worker has one).
    as_frame: return a pandas.DataFrame (pandas must be installed) instead of a list of dicts.
    tune_malloc: on a worker started with a MALLOC_TRIM_THRESHOLD_ below 64 MiB (Dask's nanny
             sets 65536), raise glibc's mmap and trim thresholds in that process (mallopt: 64 and
             256 MiB) before its first file: with Dask's setting every chunk buffer is mmapped
             and page-faulted anew and the jobs run 5-10x slower. False leaves malloc alone.

    Returns, in job order, dicts with src, dst, points, seconds (the job's own time on its
    worker), bytes (the output's size), worker_pid and error.
    """
    for key in _RESERVED:
        if key in options:
            raise InvalidArgumentError(f"transform_files: {key}= is not an option here (poses "
                                       f"come with the jobs; each worker keeps its Engine)")
    if errors not in ("raise", "report"):
        raise InvalidArgumentError("errors must be \"raise\" or \"report\"")
    if "deskew" in options and options["deskew"] is not None:
        raise InvalidArgumentError("transform_files applies a pose per file; de-skew files "
                                   "with transform_file")
    work = _jobs(jobs, output, pose)
    if client is None:
        client = _default_client()
    elif isinstance(client, str) and client != "threads":
        raise InvalidArgumentError("client must be a distributed.Client, None or \"threads\"")

    outcomes = []
    if client is None or isinstance(client, str):
        import dask
        tasks = [dask.delayed(_captured, pure=False)(src, dst, rot, options, backend, False)
                 for src, dst, rot in work]
        with warnings.catch_warnings():  # "threads" asked for while a client exists
            warnings.filterwarnings("ignore", "Running on a single-machine scheduler")
            outcomes = list(dask.compute(*tasks, scheduler="threads")) if tasks else []
    else:
        from distributed import wait
        token = uuid.uuid4().hex
        futures = [client.submit(_transform_one, src, dst, rot, options, backend, tune_malloc,
                                 pure=False, retries=retries, key=f"vkrot-transform-{i}-{token}")
                   for i, (src, dst, rot) in enumerate(work)]
        try:
            wait(futures, timeout=timeout)
        except BaseException:
            client.cancel(futures)
            raise
        for f in futures:
            if f.status == "finished":
                outcomes.append(f.result())
            elif f.status == "error":
                outcomes.append(f.exception())  # the task's own exception (vkrot's message)
            else:
                outcomes.append(RuntimeError(f"the task of {f.key} was {f.status}"))

    rows = []
    first_error = None
    for (src, dst, _), outcome in zip(work, outcomes):
        if isinstance(outcome, BaseException):
            first_error = first_error or outcome
            rows.append({"src": src, "dst": dst, "points": None, "seconds": None, "bytes": None,
                         "worker_pid": None, "error": f"{type(outcome).__name__}: {outcome}"})
        else:
            rows.append(outcome)
    if as_frame:
        import pandas
        rows = pandas.DataFrame(rows)
    if first_error is not None and errors == "raise":
        first_error.table = rows
        raise first_error
    return rows
