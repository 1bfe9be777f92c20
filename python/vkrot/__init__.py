"""vkrot: GPU rotations of points and quaternions.

The service client (vkrot/client.py) talks to `vkrot serve` over gRPC:

    import numpy as np, vkrot
    with vkrot.Client("unix:/run/user/1000/vkrot.sock") as c:
        out = c.rotate(np.zeros((10, 3), np.float32), quaternion=[1, 0, 0, 0], order="wxyz")

Client, Pose, ServiceError and SharedRegion are imported on first use, so that `import vkrot`
works without grpc for the parts of the package that do not need it.
"""

__all__ = ["Client", "Pose", "ServiceError", "SharedRegion"]


def __getattr__(name):
    if name in ("Client", "Pose", "ServiceError"):
        from . import client
        return getattr(client, name)
    if name == "SharedRegion":
        from ._shared import SharedRegion
        return SharedRegion
    raise AttributeError(f"module 'vkrot' has no attribute {name!r}")
