"""vkrot.Client: the rotation service (`vkrot serve`) from Python, over numpy arrays.

Points are float32 (N, 3) or (N, 4) (w copied through) or float64 (N, 3) (converted around an
offset on the server, so map coordinates keep their precision); results come back with the same
dtype and shape. Quaternions are always given with their component order named, order="xyzw"
or order="wxyz", and come back in that order. Conventions are the engine's: right-handed,
counter-clockwise positive angles in radians, row-major matrices, p' = q p q^-1.

Calls whose payload is larger than `chunk_bytes` are split: Rotate, Transform and Deskew go
through their streaming RPCs in chunks of about that size, Slerp and Compose as several calls,
so an array of any size works whatever the server's --max-message-bytes (as long as it admits
one chunk). Arrays made on a Client.shared_region() travel by reference instead and are
transformed in place.

Errors from the server are vkrot.ServiceError(code, message); a wrong shape or dtype is a
ValueError or TypeError raised before anything is sent.
"""

import os

import grpc
import numpy as np

from . import _encode as enc
from ._shared import SharedRegion
from .v1 import rotation_pb2 as pb
from .v1 import rotation_pb2_grpc as pb_grpc

DEFAULT_CHUNK_BYTES = 4 << 20


class ServiceError(Exception):
    """A call the service refused or could not finish: `code` is the grpc.StatusCode, `message`
    the server's sentence (naming the field and why), `method` the RPC ("Rotate", ...)."""

    def __init__(self, code, message, method=None):
        super().__init__(f"{method + ': ' if method else ''}{code.name}: {message}")
        self.code = code
        self.message = message
        self.method = method

    def __reduce__(self):
        return type(self), (self.code, self.message, self.method)


class Pose:
    """A rigid transform p' = R p + t for Client.transform and Client.deskew.

    The rotation is one of quaternion= (with order=), axis= with angle= (radians), matrix= (3x3,
    or 4x4 whose last column is the translation), or euler= (a sequence such as "zyx") with
    angles= and intrinsic=; none is the identity. translation= is three numbers (default zero).
    """

    def __init__(self, *, quaternion=None, order=None, axis=None, angle=None, matrix=None,
                 euler=None, angles=None, intrinsic=True, translation=None):
        if all(v is None for v in (quaternion, axis, matrix, euler, angle, angles, order)):
            quaternion, order = (0.0, 0.0, 0.0, 1.0), "xyzw"
        field, message = enc.rotation(quaternion, order, axis, angle, matrix, euler, angles, intrinsic)
        self._field = field
        self._rotation = message
        self.translation = None if translation is None else enc.vector(translation, 3, "translation")
        if self.translation is not None and field == "matrix" and len(message.row_major) == 16:
            raise ValueError("a 4x4 matrix carries the translation: give translation= only with a 3x3")

    def to_proto(self):
        """This pose as a vkrot.v1.Pose message."""
        pose = pb.Pose(translation=self.translation or [])
        getattr(pose, self._field).CopyFrom(self._rotation)
        return pose


def _read_pem(value):
    if value is None or isinstance(value, bytes):
        return value
    with open(os.fspath(value), "rb") as f:
        return f.read()


class Client:
    """A connection to `vkrot serve` at `address`: "unix:PATH" or "host:port" ("[::1]:port").

    timeout: seconds per call (None: no deadline). chunk_bytes: the largest payload sent in one
    message (see the module's notes). tls_ca (PEM bytes or a file) turns on TLS, verifying the
    server against it; tls_cert and tls_key add a client certificate (mutual TLS); tls_server_name
    overrides the name checked in the server's certificate. Use as a context manager, or close().
    """

    def __init__(self, address, *, timeout=None, chunk_bytes=DEFAULT_CHUNK_BYTES, tls_ca=None,
                 tls_cert=None, tls_key=None, tls_server_name=None):
        if int(chunk_bytes) < 64:
            raise ValueError(f"chunk_bytes must be at least 64, not {chunk_bytes}")
        self.address = address
        self.timeout = timeout
        self.chunk_bytes = int(chunk_bytes)
        # The server enforces its own --max-message-bytes; gRPC's 4 MiB client default would
        # refuse a realistic frame's response.
        options = [("grpc.max_send_message_length", -1), ("grpc.max_receive_message_length", -1)]
        if tls_ca is not None or tls_cert is not None:
            if tls_server_name is not None:
                options.append(("grpc.ssl_target_name_override", tls_server_name))
            credentials = grpc.ssl_channel_credentials(_read_pem(tls_ca), _read_pem(tls_key),
                                                       _read_pem(tls_cert))
            self._channel = grpc.secure_channel(address, credentials, options)
        else:
            self._channel = grpc.insecure_channel(address, options)
        self._stub = pb_grpc.RotationServiceStub(self._channel)
        self._regions = []
        self.closed = False

    # -- lifetime ---------------------------------------------------------------------------

    def close(self):
        """Closes the shared regions and the channel."""
        for region in list(self._regions):
            region.close()
        self.closed = True
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def wait_ready(self, timeout=10.0):
        """Waits until the channel is connected; ServiceError UNAVAILABLE after `timeout` s."""
        try:
            grpc.channel_ready_future(self._channel).result(timeout=timeout)
        except grpc.FutureTimeoutError:
            raise ServiceError(grpc.StatusCode.UNAVAILABLE,
                               f"no connection to {self.address} within {timeout} s") from None

    # -- information ------------------------------------------------------------------------

    def info(self):
        """What the server runs on and accepts, as a dict: version, backend, description,
        devices (list of dicts: name, type, driver, chosen), limits (max_message_bytes,
        max_queue_bytes, max_batch_delay_us, max_regions) and shared_memory (whether this
        connection may use shared regions)."""
        r = self._call("Info", pb.InfoRequest())
        return {
            "version": r.version,
            "backend": r.backend,
            "description": r.description,
            "devices": [{"name": d.name, "type": d.type, "driver": d.driver, "chosen": d.chosen}
                        for d in r.devices],
            "limits": {"max_message_bytes": r.limits.max_message_bytes,
                       "max_queue_bytes": r.limits.max_queue_bytes,
                       "max_batch_delay_us": r.limits.max_batch_delay_us,
                       "max_regions": r.limits.max_regions},
            "shared_memory": r.shared_memory,
        }

    def ping(self):
        """The Empty RPC: one round trip that does nothing."""
        self._call("Empty", pb.EmptyRequest())

    # -- points -----------------------------------------------------------------------------

    def rotate(self, points, *, quaternion=None, order=None, axis=None, angle=None, matrix=None,
               euler=None, angles=None, intrinsic=True):
        """Points rotated by one rotation, or point i by rotation i.

        Exactly one of: quaternion= (4,) with order=; axis= (3,) with angle=; matrix= (3, 3) or
        (4, 4) with zero translation; euler="zyx" (any of the 12 sequences) with angles= (3,)
        and intrinsic= (about the moving axes; False: the fixed ones). Per point: quaternion=
        (N, 4) with order=, or axis= (N, 3) with angle= (N,). Returns a new array like `points`,
        or `points` itself, rotated in place, when it lies on a shared region.
        """
        p = enc.PointArray(points)
        field, rot = enc.rotation(quaternion, order, axis, angle, matrix, euler, angles, intrinsic,
                                  count=p.count, per_point=True)
        if isinstance(rot, enc.PerPoint):
            extra, make = rot.bytes_per_point, lambda inp, lo, hi: pb.RotateRequest(
                **inp, **{field: rot.message(lo, hi)})
        else:
            extra, make = 0, lambda inp, lo, hi: pb.RotateRequest(**inp, **{field: rot})
        return self._points("Rotate", "RotateStream", p, extra, make)

    def transform(self, points, pose, *, center=None):
        """p' = R p + t for a vkrot.Pose, or about a centre c: p' = R (p - c) + c + t."""
        p = enc.PointArray(points)
        message = self._pose(pose, "pose")
        c = [] if center is None else enc.vector(center, 3, "center")
        return self._points("Transform", "TransformStream", p, 0,
                            lambda inp, lo, hi: pb.TransformRequest(**inp, pose=message, center=c))

    def deskew(self, points, times, start, end, start_time, end_time, *, base_time=0.0,
               rotate_only=False):
        """Point i, captured at times[i], moved by the pose interpolated between `start` (a
        vkrot.Pose, at start_time seconds) and `end` (at end_time): rotation by slerp,
        translation linearly; outside [start_time, end_time] extrapolates. times: float32 or
        float64 seconds, or uint32 nanoseconds after base_time (seconds), shape (N,).
        rotate_only applies the rotation only (for normals). Times on a shared region (a
        little-endian array made with Client.shared_region().array) travel by reference, as
        points there do: no time bytes are sent."""
        p = enc.PointArray(points)
        t = np.asarray(times)
        if t.shape != (p.count,):
            raise ValueError(f"times must have shape ({p.count},) (one per point), not {t.shape}")
        if t.dtype.kind == "f" and t.dtype.itemsize in (4, 8):
            field = "times_f32" if t.dtype.itemsize == 4 else "times_f64"
            encoding = pb.TIME_F32_SECONDS if t.dtype.itemsize == 4 else pb.TIME_F64_SECONDS
        elif t.dtype.kind == "u" and t.dtype.itemsize == 4:
            field, encoding = "times_u32_ns", pb.TIME_U32_NANOSECONDS
        else:
            raise TypeError(f"times must be float32 or float64 seconds, or uint32 nanoseconds, "
                            f"not {t.dtype}")
        region, offset = self._shared_input(t) if t.dtype.byteorder != ">" else (None, None)
        if region is not None:
            itemsize, region_id = t.itemsize, region.id
            extra, times_of = 0, lambda lo, hi: {"shared_times": pb.SharedTimes(
                region_id=region_id, offset=offset + lo * itemsize, encoding=encoding)}
        else:
            t = np.ascontiguousarray(t, dtype=f"<{t.dtype.kind}{t.dtype.itemsize}")
            extra, times_of = t.itemsize, lambda lo, hi: {field: t[lo:hi].tobytes()}
        fixed = dict(start=self._pose(start, "start"), end=self._pose(end, "end"),
                     start_time=enc.scalar(start_time, "start_time"),
                     end_time=enc.scalar(end_time, "end_time"),
                     base_time=enc.scalar(base_time, "base_time"), rotate_only=bool(rotate_only))
        return self._points("Deskew", "DeskewStream", p, extra,
                            lambda inp, lo, hi: pb.DeskewRequest(**inp, **fixed, **times_of(lo, hi)))

    # -- quaternions ------------------------------------------------------------------------

    def slerp(self, q0, q1, t, *, order, path="shortest"):
        """Spherical interpolation, returning float32 (N, 4) unit quaternions in `order`.

        Element-wise: q0, q1 of shape (N, 4) and t of shape (N,) (or one number for all).
        One arc at many t: q0, q1 of shape (4,), t of shape (N,). path="shortest" negates q1
        where q0 . q1 < 0; "direct" never does. t outside [0, 1] extrapolates."""
        order_value, path_value = enc.quat_order(order), enc.slerp_path(path)
        a0, a1 = np.asarray(q0), np.asarray(q1)
        if a0.ndim == 1 and a1.ndim == 1:
            arc0, arc1 = enc.quaternion(a0, order, "q0"), enc.quaternion(a1, order, "q1")
            ts = enc.float32_rows(t, None, "t")
            make = lambda lo, hi: pb.SlerpRequest(order=order_value, path=path_value, arc=pb.SlerpRequest.Arc(
                q0=arc0, q1=arc1, t=ts[lo:hi].tobytes()))
            return self._quaternions("Slerp", len(ts), 4, order, make)
        w0 = enc.float32_rows(a0, 4, "q0")
        w1 = enc.float32_rows(a1, 4, "q1")
        if len(w1) != len(w0):
            raise ValueError(f"q1 has {len(w1)} rows but q0 has {len(w0)}")
        ta = np.asarray(t)
        ts = enc.float32_rows(np.broadcast_to(ta, (len(w0),)) if ta.ndim == 0 else ta, None, "t", len(w0))
        make = lambda lo, hi: pb.SlerpRequest(order=order_value, path=path_value,
                                              element_wise=pb.SlerpRequest.ElementWise(
                                                  q0=w0[lo:hi].tobytes(), q1=w1[lo:hi].tobytes(),
                                                  t=ts[lo:hi].tobytes()))
        return self._quaternions("Slerp", len(w0), 36, order, make)

    def compose(self, a, b, *, order):
        """out[i] = a[i] b[i] (b[i] applied first), or a[i] b for one b of shape (4,); not
        renormalised. a is (N, 4); returns float32 (N, 4) in `order`."""
        order_value = enc.quat_order(order)
        wa = enc.float32_rows(a, 4, "a")
        bb = np.asarray(b)
        if bb.ndim == 1:
            one = enc.quaternion(bb, order, "b")
            make = lambda lo, hi: pb.ComposeRequest(order=order_value, a=wa[lo:hi].tobytes(), b_one=one)
            return self._quaternions("Compose", len(wa), 16, order, make)
        wb = enc.float32_rows(bb, 4, "b")
        if len(wb) != len(wa):
            raise ValueError(f"b has {len(wb)} rows but a has {len(wa)}")
        make = lambda lo, hi: pb.ComposeRequest(order=order_value, a=wa[lo:hi].tobytes(),
                                                b=wb[lo:hi].tobytes())
        return self._quaternions("Compose", len(wa), 32, order, make)

    # -- files ------------------------------------------------------------------------------

    def transform_cloud(self, path, pose, *, center=None, output_format="", input_format=""):
        """The PLY or XYZ file at `path` transformed by `pose` (a vkrot.Pose) on the server, as
        `vkrot rotate` would: returns the output file's bytes. Sent in chunks of chunk_bytes;
        bad input is ServiceError INVALID_ARGUMENT naming `path` and the line or byte offset."""
        options = pb.CloudOptions(input_format=input_format, output_format=output_format,
                                  pose=self._pose(pose, "pose"), input_name=os.fspath(path),
                                  center=[] if center is None else enc.vector(center, 3, "center"))

        def chunks():
            yield pb.CloudChunk(options=options)
            with open(path, "rb") as f:
                while data := f.read(self.chunk_bytes):
                    yield pb.CloudChunk(data=data)

        try:
            return b"".join(out.data for out in self._stub.TransformCloud(chunks(), timeout=self.timeout))
        except grpc.RpcError as e:
            raise ServiceError(e.code(), e.details(), "TransformCloud") from None

    # -- shared memory ----------------------------------------------------------------------

    def shared_region(self, size, kind="memfd"):
        """A vkrot.SharedRegion of `size` bytes, registered with the server once: a memfd
        (kind="memfd") or a file under /dev/shm (kind="shm"). Unix socket only, same uid."""
        region = SharedRegion(self, size, kind)
        self._regions.append(region)
        return region

    # -- internals --------------------------------------------------------------------------

    def _call(self, method, request):
        try:
            return getattr(self._stub, method)(request, timeout=self.timeout)
        except grpc.RpcError as e:
            raise ServiceError(e.code(), e.details(), method) from None

    def _forget_region(self, region):
        if region in self._regions:
            self._regions.remove(region)

    @staticmethod
    def _pose(pose, name):
        if not isinstance(pose, Pose):
            raise TypeError(f"{name} must be a vkrot.Pose, not {type(pose).__name__}")
        return pose.to_proto()

    def _chunk(self, bytes_per_element):
        return max(1, self.chunk_bytes // max(1, bytes_per_element))

    def _shared_input(self, array):
        """The region `array` lies wholly on, and its offset there; (None, None) if none."""
        for region in self._regions:
            offset = region.offset_of(array)
            if offset is not None:
                return region, offset
        return None, None

    def _points(self, method, stream_method, p, extra_bytes, make):
        """One points call: unary when it fits a chunk, else streamed; in place when on a region.
        make(input_kwargs, lo, hi) builds the request for points [lo, hi)."""
        region, offset = self._shared_input(p.array)
        if region is not None:
            if p.array.dtype.byteorder == ">":
                raise TypeError("points on a shared region must be little-endian")
            def inp(lo, hi):
                return {"shared": pb.SharedPoints(region_id=region.id, offset=offset + lo * p.stride,
                                                  count=hi - lo, layout=p.layout)}
            # No point bytes travel: only per-point inputs (rotations, times) need chunks.
            per_chunk = self._chunk(extra_bytes) if extra_bytes else max(1, p.count)
            out = p.array
        else:
            def inp(lo, hi):
                return {"points": p.message(lo, hi)}
            per_chunk = self._chunk(p.stride + extra_bytes)
            out = np.empty(p.array.shape, p.array.dtype)
        ranges = [(lo, min(lo + per_chunk, p.count)) for lo in range(0, p.count, per_chunk)] or [(0, 0)]

        def check(response, lo, hi, name):
            if response.count != hi - lo:
                raise ServiceError(grpc.StatusCode.INTERNAL, f"the server answered {response.count} "
                                   f"points for a request of {hi - lo}", name)
            data = response.points.data
            if region is not None:
                ok = not data
            else:
                ok = p.decode(data, lo, hi, out)
            if not ok:
                raise ServiceError(grpc.StatusCode.INTERNAL, f"the server's response for points "
                                   f"[{lo}, {hi}) has {len(data)} bytes", name)

        if len(ranges) == 1:
            lo, hi = ranges[0]
            check(self._call(method, make(inp(lo, hi), lo, hi)), lo, hi, method)
            return out
        requests = (make(inp(lo, hi), lo, hi) for lo, hi in ranges)
        answered = 0
        call = getattr(self._stub, stream_method)(requests, timeout=self.timeout)
        try:
            for response in call:
                if answered == len(ranges):
                    raise ServiceError(grpc.StatusCode.INTERNAL,
                                       f"the server answered more than {len(ranges)} chunks", stream_method)
                check(response, *ranges[answered], stream_method)
                answered += 1
        except grpc.RpcError as e:
            raise ServiceError(e.code(), e.details(), stream_method) from None
        except BaseException:
            call.cancel()  # a bad response or an interrupt: the server stops too
            raise
        if answered != len(ranges):
            raise ServiceError(grpc.StatusCode.INTERNAL, f"the server answered {answered} of "
                               f"{len(ranges)} chunks", stream_method)
        return out

    def _quaternions(self, method, count, bytes_per_element, order, make):
        """A Slerp or Compose call of `count` outputs, as several calls if it is large."""
        per_chunk = self._chunk(max(bytes_per_element, 16))
        out = np.empty((count, 4), np.float32)
        for lo in range(0, max(count, 1), per_chunk):
            hi = min(lo + per_chunk, count)
            response = self._call(method, make(lo, hi))
            if response.count != hi - lo or len(response.data) != 16 * (hi - lo):
                raise ServiceError(grpc.StatusCode.INTERNAL, f"the server answered {response.count} "
                                   f"quaternions in {len(response.data)} bytes for {hi - lo}", method)
            q = np.frombuffer(response.data, dtype="<f4").reshape(hi - lo, 4)
            if response.order not in (pb.QUAT_ORDER_UNSPECIFIED, enc.quat_order(order)):
                q = np.roll(q, 1 if order == "wxyz" else -1, axis=1)  # the other order to ours
            out[lo:hi] = q
        return out
