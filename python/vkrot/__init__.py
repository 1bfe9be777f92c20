"""vkrot: rotations of points and quaternions on the GPU (Vulkan) or the CPU fast path.

Arrays, in place (the extension vkrot._core):

    import numpy as np, vkrot
    engine = vkrot.Engine()                       # a hardware GPU if there is one, else the CPU
    points = np.random.rand(1_000_000, 3).astype(np.float32)
    engine.rotate(points, [0, 0, 0.7071068, 0.7071068], order="xyzw")   # 90 degrees about z

The service client (vkrot/client.py) talks to `vkrot serve` over gRPC:

    with vkrot.Client("unix:/run/user/1000/vkrot.sock") as c:
        out = c.rotate(np.zeros((10, 3), np.float32), quaternion=[1, 0, 0, 0], order="wxyz")

SciPy's rotations (vkrot/rotation.py, python/ROTATION.md): vkrot.Rotation and vkrot.Slerp take
the place of scipy.spatial.transform's, with apply (float32), * and Slerp on vkrot's kernels.

Errors are vkrot.Error subclasses (vkrot/errors.py). Client, Pose, ServiceError and SharedRegion
are imported on first use, so that `import vkrot` works without grpc, and the array API is
imported on first use too, so that the client works where the extension was not built.
"""

from .errors import Error, InvalidArgumentError, InputError, IoError, NoDeviceError, VulkanError

__all__ = ["Engine", "Future", "devices", "Error", "InvalidArgumentError", "InputError", "IoError",
           "NoDeviceError", "VulkanError", "Client", "Pose", "ServiceError", "SharedRegion",
           "Rotation", "Slerp"]

_CORE_NAMES = ("Engine", "Future", "devices")

# Files (vkrot/files.py; vkrot.dask for many files on a cluster).
_FILE_NAMES = ("transform_file", "read_points", "write_points")
__all__ += list(_FILE_NAMES)


def __getattr__(name):
    if name in _CORE_NAMES:
        try:
            from . import _core
        except ImportError as e:
            raise ImportError(f"vkrot.{name} needs the extension vkrot._core, which this build "
                              f"does not have (configure with -DVKROT_PYTHON=ON): {e}") from e
        return getattr(_core, name)
    if name in _FILE_NAMES:
        from . import files
        return getattr(files, name)
    if name in ("Client", "Pose", "ServiceError"):
        from . import client
        return getattr(client, name)
    if name in ("Rotation", "Slerp"):   # SciPy's Rotation API (vkrot/rotation.py)
        from . import rotation
        return getattr(rotation, name)
    if name == "SharedRegion":
        from ._shared import SharedRegion
        return SharedRegion
    raise AttributeError(f"module 'vkrot' has no attribute {name!r}")
