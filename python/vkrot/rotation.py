"""vkrot.Rotation and vkrot.Slerp: the API of scipy.spatial.transform.Rotation / Slerp (SciPy
1.10), with apply, composition and slerp run on vkrot's kernels.

    from vkrot import Rotation, Slerp          # instead of scipy.spatial.transform
    r = Rotation.from_euler("zyx", [90, 45, 30], degrees=True)
    r.apply(points)                            # float32 points: the float32 kernel, float32 out
                                               # (float64 points: numpy float64, as SciPy)

Precision, per method, and every difference from SciPy: python/ROTATION.md. The engine in use:
set_engine(engine) / get_engine() (default: one Engine(backend="auto") made on first use;
set_engine("numpy") runs everything in numpy float64).
"""

import numpy as np

from . import _euler
from . import _kernels
from . import _rotation_math as rm
from ._kernels import get_engine, set_engine, set_output_cache

__all__ = ["Rotation", "Slerp", "set_engine", "get_engine", "set_output_cache"]


def _rows(values, width, name):
    """(N, width) float64 rows of `values` and whether it was a single (width,) vector."""
    a = np.asarray(values, dtype=float)
    if a.ndim not in (1, 2) or a.shape[-1] != width:
        raise ValueError(f"Expected `{name}` to have shape ({width},) or (N, {width}), "
                         f"got {a.shape}")
    if a.ndim == 1:
        return a[None, :], True
    return a, False


class Rotation:
    """Rotations in 3 dimensions: one, or a stack of N, stored as unit quaternions (x, y, z, w).

    Build them with the from_* class methods (not the constructor), as in SciPy. A rotation
    built from one quaternion/matrix/vector is *single*: it has no len() and cannot be indexed,
    and its conversions return one value rather than a stack of one.
    """

    def __init__(self, quat, normalize=True, copy=True):
        q = np.asarray(quat, dtype=float)
        if q.ndim not in (1, 2) or q.shape[-1] != 4:
            raise ValueError(f"Expected `quat` to have shape (4,) or (N x 4), got {q.shape}.")
        self._single = q.ndim == 1
        if self._single:
            q = q[None, :]
        if normalize:
            q = rm.normalize_rows(q)
        elif copy:
            q = q.copy()
        self._quat = q

    @classmethod
    def _of(cls, quat, single):
        """A rotation holding the (N, 4) unit quaternions `quat` (no copy, no check)."""
        r = cls.__new__(cls)
        r._quat = quat
        r._single = single
        return r

    # --- single/stack semantics
    @property
    def single(self):
        """Whether this instance holds a single rotation (not a stack of one)."""
        return self._single

    def __len__(self):
        if self._single:
            raise TypeError("Single rotation has no len().")
        return len(self._quat)

    def __bool__(self):
        return True

    def __getitem__(self, indexer):
        if self._single:
            raise TypeError("Single rotation is not subscriptable.")
        q = self._quat[indexer]
        return self._of(q[None, :] if q.ndim == 1 else q, q.ndim == 1)

    def __setitem__(self, indexer, value):
        if self._single:
            raise TypeError("Single rotation is not subscriptable.")
        if not isinstance(value, Rotation):
            raise TypeError("value must be a Rotation object")
        quat = self._quat.copy()
        quat[indexer] = value.as_quat()
        self._quat = quat

    def __repr__(self):
        q = self.as_quat()
        return f"Rotation.from_quat({np.array2string(q, separator=', ')})"

    def __getstate__(self):
        return self._quat, self._single

    def __setstate__(self, state):
        self._quat, self._single = state

    def _out(self, rows):
        """rows[0] for a single rotation, rows otherwise."""
        return rows[0] if self._single else rows

    # --- construction
    @classmethod
    def from_quat(cls, quat):
        """From quaternions (4,) or (N, 4), scalar-last (x, y, z, w); each is normalised (a
        zero-norm one raises ValueError)."""
        return cls(quat, normalize=True)

    @classmethod
    def from_matrix(cls, matrix):
        """From rotation matrices (3, 3) or (N, 3, 3); a matrix that is not orthonormal gives
        the rotation of Markley's quaternion estimate (as SciPy)."""
        m = np.asarray(matrix, dtype=float)
        if m.ndim not in (2, 3) or m.shape[-2:] != (3, 3):
            raise ValueError(f"Expected `matrix` to have shape (3, 3) or (N, 3, 3), got "
                             f"{m.shape}")
        single = m.ndim == 2
        return cls._of(rm.from_matrix(m[None] if single else m), single)

    @classmethod
    def from_rotvec(cls, rotvec, degrees=False):
        """From rotation vectors (3,) or (N, 3): the axis times the angle (radians, or degrees
        with degrees=True)."""
        rows, single = _rows(rotvec, 3, "rot_vec")
        if degrees:
            rows = np.deg2rad(rows)
        return cls._of(rm.from_rotvec(rows), single)

    @classmethod
    def from_mrp(cls, mrp):
        """From modified Rodrigues parameters (3,) or (N, 3): the axis times tan(angle / 4)."""
        rows, single = _rows(mrp, 3, "mrp")
        return cls._of(rm.from_mrp(rows), single)

    @classmethod
    def from_euler(cls, seq, angles, degrees=False):
        """From Euler angles about 1 to 3 axes: `seq` upper case ("XYZ") for intrinsic (body)
        axes, lower case ("xyz") for extrinsic (fixed) ones; angles float, (N,), (M,) or
        (N, M) for M axes, radians or degrees."""
        quat, single = _euler.from_euler(seq, angles, degrees)
        return cls._of(quat, single)

    @classmethod
    def identity(cls, num=None):
        """The identity: single when num is None, else a stack of num."""
        q = np.zeros((1 if num is None else num, 4))
        q[:, 3] = 1
        return cls._of(q, num is None)

    @classmethod
    def random(cls, num=None, random_state=None):
        """Uniformly distributed rotations (normalised 4-D Gaussian samples; the same draws as
        SciPy for the same random_state: None, an int seed, a RandomState or Generator)."""
        source = rm.random_source(random_state)
        sample = source.normal(size=4 if num is None else (num, 4))
        return cls(sample)

    @classmethod
    def concatenate(cls, rotations):
        """One stack of every rotation in the sequence `rotations`."""
        rotations = list(rotations) if not isinstance(rotations, Rotation) else [rotations]
        if not all(isinstance(r, Rotation) for r in rotations):
            raise TypeError("input must contain Rotation objects only")
        if len(rotations) == 0:
            raise ValueError("need at least one array to concatenate")
        return cls._of(np.concatenate([r._quat for r in rotations]), False)

    @classmethod
    def create_group(cls, group, axis="Z"):
        """The rotations of a 3-D point group: "I" (60), "O" (24), "T" (12), "Dn" (2n) or "Cn"
        (n), n a positive integer; `axis` ("x", "y", "z", either case) is the principal axis
        of Cn and Dn."""
        from ._rotation_groups import create_group
        return cls._of(create_group(group, axis), False)

    # --- conversions
    def as_quat(self):
        """Unit quaternions (x, y, z, w): (4,) or (N, 4), with the sign they were built with."""
        return self._out(self._quat.copy())

    def as_matrix(self):
        """Rotation matrices (3, 3) or (N, 3, 3)."""
        return self._out(rm.to_matrix(self._quat))

    def as_rotvec(self, degrees=False):
        """Rotation vectors (3,) or (N, 3), angles in [0, pi] (or degrees)."""
        rv = rm.to_rotvec(self._quat)
        return self._out(np.rad2deg(rv) if degrees else rv)

    def as_mrp(self):
        """Modified Rodrigues parameters (3,) or (N, 3) of the angle <= pi representation."""
        return self._out(rm.to_mrp(self._quat))

    def as_euler(self, seq, degrees=False):
        """Euler angles (3,) or (N, 3) about the three axes of `seq` (see from_euler). The
        first and third angles lie in [-pi, pi]; the second in [-pi/2, pi/2], or [0, pi] when
        the first and third axes are the same. A gimbal lock warns and sets the third to 0."""
        return self._out(_euler.as_euler(self._quat, seq, degrees))

    def magnitude(self):
        """The rotation angle(s) in radians, [0, pi]: a float when single, else (N,)."""
        m = rm.magnitude(self._quat)
        return float(m[0]) if self._single else m

    # --- operations
    def apply(self, vectors, inverse=False, *, out=None):
        """Rotate vectors (3,) or (N, 3): one rotation to N vectors, N rotations to one vector,
        or N to N. A single rotation and a (3,) vector give (3,); otherwise (N, 3). float32
        vectors are rotated by vkrot's float32 kernel and stay float32; float64 (and other)
        vectors give float64, computed in numpy float64 as SciPy does. The input is never
        modified.

        vkrot extension: `out`, an (N, 3) C-contiguous array of the result's dtype, receives the
        result (and is returned) instead of a new array; out=vectors rotates them in place. For
        large float32 arrays this saves the allocation (fresh pages cost as much as the
        rotation); vkrot.rotation.set_output_cache (opt-in) reuses dropped result buffers."""
        v = np.asarray(vectors)
        if v.ndim > 2 or v.shape[-1] != 3:
            raise ValueError(f"Expected input of shape (3,) or (P, 3), got {v.shape}.")
        single_vector = v.ndim == 1
        if single_vector:
            v = v[None, :]
        n_rot, n_vec = len(self._quat), len(v)
        if n_vec != 1 and n_rot != 1 and n_vec != n_rot:
            raise ValueError("Expected equal numbers of rotations and vectors , or a single "
                             f"rotation, or a single vector, got {n_rot} rotations and "
                             f"{n_vec} vectors.")
        one_out = self._single and single_vector
        target = None
        if out is not None:
            if not isinstance(out, np.ndarray):
                raise TypeError(f"out must be a numpy array, got {type(out).__name__}")
            target = out[None, :] if one_out and out.ndim == 1 else out
        result = _kernels.apply(self._quat, v, inverse, out=target)
        if out is not None:
            return out
        return result[0] if one_out else result

    def __mul__(self, other):
        """The composition "other, then self" (self.as_matrix() @ other.as_matrix())."""
        if not isinstance(other, Rotation):
            return NotImplemented
        n, m = len(self._quat), len(other._quat)
        if not (n == 1 or m == 1 or n == m):
            raise ValueError("Expected equal number of rotations in both or a single rotation "
                             f"in either object, got {n} rotations in first and {m} rotations "
                             "in second object.")
        quat = rm.normalize_rows(_kernels.compose(self._quat, other._quat))
        single = self._single and other._single
        return self._of(quat, single)

    def inv(self):
        """The inverse rotation(s): w negated (as SciPy; the same rotation as x, y, z negated)."""
        return self._of(self._quat * np.array([1.0, 1.0, 1.0, -1.0]), self._single)

    def mean(self, weights=None):
        """The (weighted) chordal L2 mean: a single rotation."""
        n = len(self)
        if weights is None:
            weights = np.ones(n)
        else:
            weights = np.asarray(weights, dtype=float)
            if weights.ndim != 1:
                raise ValueError(f"Expected `weights` to be 1 dimensional, got shape "
                                 f"{weights.shape}.")
            if weights.shape[0] != n:
                raise ValueError("Expected `weights` to have number of values equal to number "
                                 f"of rotations, got {weights.shape[0]} values and {n} "
                                 "rotations.")
            if np.any(weights < 0):
                raise ValueError("`weights` must be non-negative.")
        return self.__class__(rm.chordal_mean(self._quat, weights), normalize=False)

    def reduce(self, left=None, right=None, return_indices=False):
        """q = l * self * r with l from `left` and r from `right` (each default: the identity)
        chosen for the smallest magnitude of q (largest |w|; the first such pair, left-major).
        Returns q, and with return_indices also the indices of l and r (None when both groups
        are omitted). In numpy float64."""
        if left is None and right is None:
            reduced = self._of(self._quat.copy(), False)
            return (reduced, None, None) if return_indices else reduced
        lq = np.array([[0.0, 0, 0, 1]]) if left is None else left._quat
        rq = np.array([[0.0, 0, 0, 1]]) if right is None else right._quat
        p = self._quat
        pr = rm.multiply_broadcast(p[:, None, :], rq[None, :, :])           # (N, R, 4)
        # |w| of l * (p r) for every pair: l_w x_w - l_v . x_v.
        w = np.abs(np.einsum("l,nr->nlr", lq[:, 3], pr[..., 3])
                   - np.einsum("lk,nrk->nlr", lq[:, :3], pr[..., :3]))
        li, ri = np.divmod(w.reshape(len(p), -1).argmax(axis=1), len(rq))
        quat = rm.normalize_rows(rm.multiply(lq[li], pr[np.arange(len(p)), ri]))
        reduced = self._of(quat, False)
        if self._single:
            reduced, li, ri = reduced[0], li[0], ri[0]
        return (reduced, li, ri) if return_indices else reduced

    @classmethod
    def align_vectors(cls, a, b, weights=None, return_sensitivity=False):
        """The rotation that best maps vectors b onto a (Kabsch / Wahba, by SVD), the root of
        the weighted sum of squared distances after alignment, and optionally the 3x3
        sensitivity matrix."""
        from ._align import align_vectors
        quat, rssd, sensitivity = align_vectors(a, b, weights, return_sensitivity)
        rotation = cls._of(quat, True)
        if return_sensitivity:
            return rotation, rssd, sensitivity
        return rotation, rssd


class Slerp:
    """Spherical linear interpolation of rotations: between consecutive keys the rotation turns
    about a fixed axis at constant rate, on the shorter arc. Evaluated on vkrot's slerp kernel.

    Slerp(times, rotations)(t) -> Rotation; times (N,) strictly increasing, N >= 2 rotations.
    """

    def __init__(self, times, rotations):
        if rotations.single:
            raise ValueError("`rotations` must be a sequence of rotations.")
        if len(rotations) == 1:
            raise ValueError("`rotations` must contain at least 2 rotations.")
        times = np.asarray(times)
        if times.ndim != 1:
            raise ValueError("Expected times to be specified in a 1 dimensional array, got "
                             f"{times.ndim} dimensions.")
        if times.shape[0] != len(rotations):
            raise ValueError("Expected number of rotations to be equal to number of timestamps "
                             f"given, got {len(rotations)} rotations and {times.shape[0]} "
                             "timestamps.")
        self.times = times
        self.timedelta = np.diff(times)
        if np.any(self.timedelta <= 0):
            raise ValueError("Times must be in strictly increasing order.")
        self.rotations = rotations[:-1]
        self._ends = rotations[1:]._quat

    def __call__(self, times):
        """The interpolated rotation(s): single for a scalar time, else one per time."""
        t = np.asarray(times)
        if t.ndim > 1:
            raise ValueError("`times` must be at most 1-dimensional.")
        single = t.ndim == 0
        t = np.atleast_1d(t)
        index = np.searchsorted(self.times, t) - 1
        index[t == self.times[0]] = 0
        if np.any((index < 0) | (index > len(self.rotations) - 1)):
            raise ValueError("Interpolation times must be within the range "
                             f"[{self.times[0]}, {self.times[-1]}], both inclusive.")
        alpha = (t - self.times[index]) / self.timedelta[index]
        quat = _kernels.slerp(self.rotations._quat[index], self._ends[index],
                              alpha.astype(np.float64))
        result = Rotation._of(rm.normalize_rows(quat), False)
        return result[0] if single else result
