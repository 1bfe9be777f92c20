"""Shared-memory regions for vkrot.Client: a memfd (or a file under /dev/shm) mapped here and
registered once with the server, which maps it too. Arrays made on a region are sent by region,
offset and count, and the server writes the results back in place: no point bytes on the socket.
The server allows this over its Unix socket only, to a peer with its own uid.
"""

import mmap
import os
import secrets

import numpy as np

from .v1 import rotation_pb2 as pb


class SharedRegion:
    """A region of `size` bytes shared with the server (made by Client.shared_region).

    `array(shape, dtype, offset)` gives a numpy array on the mapping; pass it as the points of
    Client.rotate / transform / deskew and it is transformed in place. `close()` (or leaving a
    `with` block) unregisters the region and unmaps it once no array on it is left.
    """

    def __init__(self, client, size, kind="memfd"):
        size = int(size)
        if size <= 0:
            raise ValueError(f"a shared region needs a positive size, not {size}")
        if kind not in ("memfd", "shm"):
            raise ValueError(f"kind must be 'memfd' or 'shm', not {kind!r}")
        self.size = size
        self.kind = kind
        self.id = 0
        self._client = client
        self._path = None
        self._mmap = None
        self._base = None
        if kind == "memfd":
            self._fd = os.memfd_create("vkrot-region", os.MFD_CLOEXEC)
        else:
            self._path = f"/dev/shm/vkrot-{os.getpid()}-{secrets.token_hex(8)}"
            self._fd = os.open(self._path, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o600)
        try:
            os.ftruncate(self._fd, size)
            self._mmap = mmap.mmap(self._fd, size, mmap.MAP_SHARED, mmap.PROT_READ | mmap.PROT_WRITE)
            self._base = np.frombuffer(self._mmap, dtype=np.uint8)
            if kind == "memfd":
                request = pb.RegisterRegionRequest(memfd=self._fd, size=size)
            else:
                request = pb.RegisterRegionRequest(shm_path=self._path, size=size)
            self.id = client._call("RegisterRegion", request).region_id
        except BaseException:
            self._release()
            raise
        # The server has mapped the file: its name is no longer needed, and a crash leaves none.
        self._unlink()

    @property
    def address(self):
        """The mapping's address in this process."""
        return self._base.__array_interface__["data"][0]

    def array(self, shape, dtype=np.float32, offset=0):
        """A C-contiguous numpy array of `shape` and `dtype` on the region, `offset` bytes in."""
        if self._base is None:
            raise ValueError("the shared region is closed")
        dtype = np.dtype(dtype)
        shape = (shape,) if isinstance(shape, int) else tuple(shape)
        count = int(np.prod(shape, dtype=np.int64))
        offset = int(offset)
        if offset < 0 or offset % dtype.itemsize:
            raise ValueError(f"offset {offset} must be a non-negative multiple of {dtype.itemsize}")
        if offset + count * dtype.itemsize > self.size:
            raise ValueError(f"{count * dtype.itemsize} bytes at offset {offset} do not fit the "
                             f"region's {self.size} bytes")
        return self._base[offset:offset + count * dtype.itemsize].view(dtype).reshape(shape)

    def offset_of(self, array):
        """The byte offset of `array` in the region, or None if it is not a C-contiguous array
        lying wholly inside it."""
        if self._base is None or not isinstance(array, np.ndarray) or not array.flags.c_contiguous:
            return None
        start = array.__array_interface__["data"][0] - self.address
        if start < 0 or start + array.nbytes > self.size:
            return None
        return start

    def close(self):
        """Unregisters the region (if the client is still open) and unmaps it here."""
        if self.id and self._client is not None and not self._client.closed:
            region_id, self.id = self.id, 0
            try:
                self._client._call("UnregisterRegion", pb.UnregisterRegionRequest(region_id=region_id))
            finally:
                self._release()
        else:
            self.id = 0
            self._release()
        if self._client is not None:
            self._client._forget_region(self)
            self._client = None

    def _unlink(self):
        if self._path is not None:
            try:
                os.unlink(self._path)
            except FileNotFoundError:
                pass
            self._path = None

    def _release(self):
        self._base = None
        if self._mmap is not None:
            try:
                self._mmap.close()
            except BufferError:
                pass  # arrays on it are still alive: the mapping goes when they do
            self._mmap = None
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1
        self._unlink()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self._release()
        except Exception:
            pass
