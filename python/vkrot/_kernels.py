"""The only place where vkrot.Rotation and vkrot.Slerp call the engine (vkrot._core.Engine):
apply to float32 vectors (Engine.rotate), composition (Engine.compose) and slerp
(Engine.slerp).

Engine selection (vkrot.rotation.set_engine / get_engine):
  * by default one module-level Engine(backend="auto") is created on first use (a hardware GPU
    if there is one, else the CPU fast path);
  * set_engine(engine) makes every later call use that Engine;
  * set_engine("numpy") runs everything in numpy float64 instead (SciPy's precision, no
    extension needed); set_engine(None) goes back to the default.
When the extension vkrot._core is missing the default falls back to numpy.
"""

import sys
import threading

import numpy as np

from . import _rotation_math as rm

_lock = threading.Lock()
_engine = None          # an Engine, "numpy", or None (not created yet)
_chosen = None          # what set_engine was given (None: the default)


def set_engine(engine):
    """Use `engine` (a vkrot.Engine) for every kernel-backed Rotation/Slerp call; "numpy" for
    float64 numpy everywhere; None for the default (a lazily created Engine("auto"))."""
    global _engine, _chosen
    if engine is not None and not (isinstance(engine, str) and engine == "numpy"):
        for method in ("rotate", "compose", "slerp"):
            if not callable(getattr(engine, method, None)):
                raise TypeError(f"set_engine expects a vkrot.Engine, \"numpy\" or None, got "
                                f"{type(engine).__name__} (no {method}())")
    with _lock:
        _chosen = engine
        _engine = engine


def get_engine():
    """The Engine in use ("numpy" when the calls run in numpy)."""
    global _engine
    with _lock:
        if _engine is None:
            try:
                from ._core import Engine
            except ImportError:
                _engine = "numpy"
            else:
                _engine = Engine(backend="auto")
        return _engine


# Output buffers kept for reuse (set_output_cache): large float32 results of apply are views of
# a cached flat buffer; a buffer is free again once nothing but this list refers to it (every
# view of a numpy array keeps its owner alive, so a result still in use, or anything made from
# it, is never handed out twice). Off by default: a free buffer stays resident.
_cache_lock = threading.Lock()
_cache_max_bytes = 0
_cache = []            # flat float32 arrays, most recently used last
_CACHE_MIN_BYTES = 16 << 20   # smaller results come from malloc's heap, already touched


def set_output_cache(max_bytes):
    """Keep up to `max_bytes` (0: none, the default) of large float32 result buffers of
    Rotation.apply for reuse. Fresh memory costs its page faults on first touch (at 32 M
    vectors, more than the rotation: BENCHMARKS.md); a loop that applies rotations to many
    large arrays and drops each result before the next call then reuses one buffer. A buffer is
    reused only when no result (or view of one) refers to it any more; free buffers stay
    resident until set_output_cache(0). Returns the previous setting."""
    global _cache_max_bytes
    max_bytes = int(max_bytes)
    if max_bytes < 0:
        raise ValueError(f"max_bytes must be >= 0, got {max_bytes}")
    with _cache_lock:
        previous, _cache_max_bytes = _cache_max_bytes, max_bytes
        _trim(0)
    return previous


def _trim(extra):
    """Drops free buffers, least recently used first, until the total plus `extra` fits."""
    total = sum(b.nbytes for b in _cache)
    i = 0
    while i < len(_cache) and total + extra > _cache_max_bytes:
        if _free(i):
            total -= _cache.pop(i).nbytes
        else:
            i += 1
    return total


def _free(i):
    """Whether nothing but _cache refers to _cache[i] (getrefcount counts its own argument)."""
    return sys.getrefcount(_cache[i]) <= 2


def _new_float32(shape):
    """An uninitialised float32 array of `shape`: from the output cache when it is on and the
    result is large, else np.empty."""
    count = shape[0] * shape[1]
    nbytes = 4 * count
    if _cache_max_bytes == 0 or nbytes < _CACHE_MIN_BYTES:
        return np.empty(shape, dtype=np.float32)
    with _cache_lock:
        for i in range(len(_cache)):
            if count <= _cache[i].size <= 2 * count and _free(i):
                _cache.append(_cache.pop(i))
                return _cache[-1][:count].reshape(shape)
        if _trim(nbytes) + nbytes > _cache_max_bytes:
            return np.empty(shape, dtype=np.float32)
        b = np.empty(count, dtype=np.float32)
        _cache.append(b)
        return b.reshape(shape)


def _kernel_engine():
    engine = get_engine()
    return None if isinstance(engine, str) else engine


def _check_out(out, shape, dtype):
    if not isinstance(out, np.ndarray):
        raise TypeError(f"out must be a numpy array, got {type(out).__name__}")
    if out.shape != shape or out.dtype != dtype:
        raise ValueError(f"out must have shape {shape} and dtype {np.dtype(dtype).name} (the "
                         f"result's), got {out.shape} {out.dtype.name}")
    if not out.flags.c_contiguous or not out.flags.writeable:
        raise ValueError("out must be C-contiguous and writeable")


def apply(quat, vectors, inverse, out=None):
    """R(quat[i]) vectors[i] (R^T with `inverse`), broadcast one-to-many either way.

    quat: (M, 4) float64 unit quaternions; vectors: (N, 3) array, M == N or M == 1 or N == 1.
    float32 vectors give float32: the float32 kernel reads them and writes a new array. float64
    (and other dtypes, converted to float64) give float64 computed in numpy float64, SciPy's
    precision: the engine's float64 path measured 15x slower than SciPy here (it is built for
    far-from-origin clouds, not speed), and the float32 kernel would round map coordinates
    (|v| ~ 4e6 m: ~4 m). The input is never written, unless `out` is the input itself (in
    place); `out` (the result's shape and dtype, C-contiguous) receives the result instead."""
    vectors = np.asarray(vectors)
    engine = None
    if vectors.dtype != np.float32:
        vectors = vectors.astype(np.float64, copy=False)
    else:
        engine = _kernel_engine()
    n = rm.broadcast_length(len(quat), len(vectors))
    if out is not None:
        _check_out(out, (n, 3), vectors.dtype)
    if engine is None:
        result = rm.apply(quat, vectors, inverse).astype(vectors.dtype, copy=False)
        if out is None:
            return result
        out[...] = result
        return out
    q = quat * np.array([-1.0, -1.0, -1.0, 1.0]) if inverse else quat
    if len(vectors) == n:
        # The kernel reads the caller's array and writes a new one (or `out`): no copy of the
        # input (a strided or non-native array is made contiguous first).
        source = np.ascontiguousarray(vectors)
        if out is None:
            out = _new_float32(source.shape)
    else:   # one vector, many rotations: rotated in place in the output buffer
        if out is None:
            out = _new_float32((n, 3))
        out[...] = vectors
        source = out
    if n == 0:
        return out
    quats = q[0] if len(q) == 1 else np.ascontiguousarray(q)
    engine.rotate(source, quats, order="xyzw", out=out)
    return out


def compose(p, q):
    """p[i] * q[i] (q applied first), float64 (M, 4) inputs, one side may have one row; the
    result is not renormalised."""
    engine = _kernel_engine()
    if engine is None or rm.broadcast_length(len(p), len(q)) == 0:
        return rm.multiply(p, q)
    if len(p) == 1 and len(q) > 1:
        # compose(a, b) takes a single quaternion only on the right: p q = conj(conj(q) conj(p))
        conj = np.array([-1.0, -1.0, -1.0, 1.0], dtype=np.float32)
        out = engine.compose(np.ascontiguousarray(q * conj, dtype=np.float32),
                             (p[0] * conj).astype(np.float32), order="xyzw")
        return np.asarray(out, dtype=np.float64) * conj
    b = q[0] if len(q) == 1 else q
    out = engine.compose(np.ascontiguousarray(p, dtype=np.float32),
                         np.ascontiguousarray(b, dtype=np.float32), order="xyzw")
    return np.asarray(out, dtype=np.float64)


def slerp(q0, q1, t):
    """Shortest-arc slerp row by row: (N, 4) float64 unit quaternions, (N,) float64 t."""
    engine = _kernel_engine()
    if engine is None or len(q0) == 0:
        return rm.slerp(q0, q1, t)
    # The end of each arc is chosen here, in double (SciPy's rule, ties included), and the
    # kernel goes there directly: its own shortest-path test would see the float32 roundings.
    out = engine.slerp(np.ascontiguousarray(q0, dtype=np.float32),
                       np.ascontiguousarray(rm.slerp_target(q0, q1), dtype=np.float32),
                       np.ascontiguousarray(t, dtype=np.float32), order="xyzw", path="direct")
    return np.asarray(out, dtype=np.float64)
