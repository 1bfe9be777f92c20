# Type stubs of the extension vkrot._core (python/src/): the Engine's array API, Future,
# devices() and the file jobs. Quaternions are x, y, z, w unless order="wxyz"; see
# help(vkrot.Engine.rotate).
from typing import Any, Callable, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Order = Literal["xyzw", "wxyz"]
Backend = Literal["auto", "vulkan", "cpu-fast", "cpu"]
# A (4, 4) row-major rigid matrix, a pair (R (3, 3) matrix | (4,) quaternion, t (3,)), or an
# object with as_quat() (vkrot.Rotation).
PoseLike = Union[ArrayLike, Tuple[ArrayLike, ArrayLike], Any]

class Future:
    """The outcome of an asynchronous Engine call; holds its arrays until it has finished."""
    def done(self) -> bool: ...
    def wait(self, timeout: Optional[float] = None) -> bool: ...
    def result(self, timeout: Optional[float] = None) -> np.ndarray: ...

class Engine:
    """A compute device (or the CPU fast path, or the scalar reference) running vkrot's kernels."""
    def __init__(self, backend: Backend = "auto", device: Optional[str] = None,
                 threads: int = 0) -> None: ...
    @property
    def backend(self) -> str: ...
    def describe(self) -> str: ...
    def stats(self) -> dict[str, Union[int, float]]: ...

    def rotate(self, points: np.ndarray, quat: ArrayLike, *, order: Order = "xyzw",
               out: Optional[np.ndarray] = None, copy: bool = False) -> np.ndarray: ...
    def rotate_async(self, points: np.ndarray, quat: ArrayLike, *, order: Order = "xyzw",
                     out: Optional[np.ndarray] = None, copy: bool = False) -> Future: ...
    def rotate_axis_angle(self, points: np.ndarray, axis: ArrayLike,
                          angle: Optional[ArrayLike] = None, *, out: Optional[np.ndarray] = None,
                          copy: bool = False) -> np.ndarray: ...
    def rotate_axis_angle_async(self, points: np.ndarray, axis: ArrayLike,
                                angle: Optional[ArrayLike] = None, *,
                                out: Optional[np.ndarray] = None, copy: bool = False) -> Future: ...
    def rotate_rotvec(self, points: np.ndarray, rotvec: ArrayLike, *,
                      out: Optional[np.ndarray] = None, copy: bool = False) -> np.ndarray: ...
    def rotate_rotvec_async(self, points: np.ndarray, rotvec: ArrayLike, *,
                            out: Optional[np.ndarray] = None, copy: bool = False) -> Future: ...
    def slerp(self, q0: ArrayLike, q1: ArrayLike, t: ArrayLike, *, order: Order = "xyzw",
              out: Optional[np.ndarray] = None,
              path: Literal["shortest", "direct"] = "shortest") -> np.ndarray: ...
    def slerp_async(self, q0: ArrayLike, q1: ArrayLike, t: ArrayLike, *, order: Order = "xyzw",
                    out: Optional[np.ndarray] = None,
                    path: Literal["shortest", "direct"] = "shortest") -> Future: ...
    def compose(self, a: ArrayLike, b: ArrayLike, *, order: Order = "xyzw",
                out: Optional[np.ndarray] = None) -> np.ndarray: ...
    def compose_async(self, a: ArrayLike, b: ArrayLike, *, order: Order = "xyzw",
                      out: Optional[np.ndarray] = None) -> Future: ...
    def transform(self, points: np.ndarray, pose: PoseLike, *, center: Optional[ArrayLike] = None,
                  order: Order = "xyzw", out: Optional[np.ndarray] = None,
                  copy: bool = False) -> np.ndarray: ...
    def transform_async(self, points: np.ndarray, pose: PoseLike, *,
                        center: Optional[ArrayLike] = None, order: Order = "xyzw",
                        out: Optional[np.ndarray] = None, copy: bool = False) -> Future: ...
    def deskew(self, points: np.ndarray, times: ArrayLike, start_pose: PoseLike,
               end_pose: PoseLike, *, time_range: Optional[Sequence[float]] = None,
               rotate_only: bool = False, order: Order = "xyzw",
               out: Optional[np.ndarray] = None, copy: bool = False) -> np.ndarray: ...
    def deskew_async(self, points: np.ndarray, times: ArrayLike, start_pose: PoseLike,
                     end_pose: PoseLike, *, time_range: Optional[Sequence[float]] = None,
                     rotate_only: bool = False, order: Order = "xyzw",
                     out: Optional[np.ndarray] = None, copy: bool = False) -> Future: ...

def devices(selector: Optional[str] = None) -> list[dict[str, Any]]: ...
def _time_rotate_cpp(engine: Engine, n: int, reps: int,
                     points: Optional[np.ndarray] = None) -> float: ...

# The file jobs (python/src/file_bindings.cpp, points_file_bindings.cpp). vkrot.transform_file
# and vkrot.write_points (vkrot/files.py) convert their arguments into these plain forms.

# A pose as files.py passes it: ("quat", [x, y, z, w], [tx, ty, tz]) or
# ("matrix", 9 or 16 row-major values, [tx, ty, tz]) -- the translation added to the matrix's.
FilePose = Tuple[Literal["quat", "matrix"], Sequence[float], Sequence[float]]
# (start_pose, end_pose, time property name, (T0, T1) or None: the property's min and max).
FileDeskew = Tuple[FilePose, FilePose, str, Optional[Tuple[float, float]]]
FileFormat = Literal["same", "ascii", "binary", "binary_little_endian", "binary_big_endian", "xyz"]

def _transform_file(engine: Engine, src: str, dst: str, rigid: Optional[FilePose],
                    center: Optional[Sequence[float]], centroid: bool,
                    deskew: Optional[FileDeskew], check: bool,
                    progress: Optional[Callable[[int, Optional[int]], Any]],
                    format: FileFormat) -> dict[str, Any]:
    """The CLI's streaming job on src -> dst (all or nothing), the GIL released; the job's
    statistics (points, bytes_read, bytes_written, seconds, ...). progress(points, total) is
    called with the GIL about five times a second; its exception or Ctrl-C aborts the job."""
    ...

def read_points(path: str) -> Tuple[np.ndarray, dict[str, np.ndarray]]:
    """(points (N, 3) float32 or float64, {property name: (N,) array}) of a PLY / XYZ file."""
    ...

def _write_points(path: str, points: np.ndarray,
                  properties: Sequence[Tuple[str, np.ndarray]],
                  format: Literal["binary", "binary_little_endian", "binary_big_endian", "ascii",
                                  "xyz"]) -> None:
    """points: (N, 3) C-contiguous float32 | float64; properties: (name, (N,) array) pairs."""
    ...
