"""Rotation.create_group: the finite rotation groups of 3-D space as unit quaternions (x, y, z, w),
in numpy float64. Cn and Dn are listed in SciPy 1.10's order; T, O and I hold the same rotations
as SciPy's, possibly in another order (python/ROTATION.md)."""

import itertools
import re

import numpy as np

_AXES = {"x": 0, "y": 1, "z": 2}


def _cyclic(n, axis):
    """The n rotations by 2 pi k / n about basis axis `axis`, k = 0 .. n-1."""
    half = np.pi * np.arange(n) / n
    q = np.zeros((n, 4))
    q[:, axis] = np.sin(half)
    q[:, 3] = np.cos(half)
    return q


def _dihedral(n, axis):
    """Cn about `axis`, then the n half turns about the axes at pi k / n in the plane
    perpendicular to it (k = 0 from the next basis axis, x -> y -> z -> x)."""
    u = np.eye(3)[(axis + 1) % 3]
    v = np.eye(3)[(axis + 2) % 3]
    angle = np.pi * np.arange(n) / n
    flips = np.zeros((n, 4))
    flips[:, :3] = np.cos(angle)[:, None] * u + np.sin(angle)[:, None] * v
    return np.concatenate([_cyclic(n, axis), flips])


def _tetrahedral():
    """12: the identity, the half turns about x, y, z, and the 8 thirds of a turn about the
    cube's diagonals (all sign choices of (1/2, 1/2, 1/2) with w = 1/2)."""
    q = [np.eye(4)[3], np.eye(4)[0], np.eye(4)[1], np.eye(4)[2]]
    q += [np.array([sx, sy, sz, 1.0]) / 2 for sx, sy, sz in itertools.product((1, -1), repeat=3)]
    return np.array(q)


def _octahedral():
    """24: the tetrahedral group, the 6 quarter turns about x, y, z and the 6 half turns about
    the face diagonals."""
    s = np.sqrt(0.5)
    q = []
    for axis in range(3):
        for sign in (1, -1):
            r = np.zeros(4)
            r[axis] = sign * s
            r[3] = s
            q.append(r)
    for i, j in ((0, 1), (0, 2), (1, 2)):
        for sign in (1, -1):
            r = np.zeros(4)
            r[i] = s
            r[j] = sign * s
            q.append(r)
    return np.concatenate([_tetrahedral(), np.array(q)])


def _icosahedral():
    """60: the tetrahedral group and the 48 rotations (up to sign) whose quaternions are the
    even permutations of (phi, 1, 1/phi, 0) / 2 with every sign choice."""
    phi = (1 + np.sqrt(5)) / 2
    base = np.array([phi, 1.0, 1 / phi, 0.0]) / 2
    even = [p for p in itertools.permutations(range(4))
            if sum(p[i] > p[j] for i in range(4) for j in range(i + 1, 4)) % 2 == 0]
    found = []
    for perm in even:
        for signs in itertools.product((1, -1), repeat=3):
            r = np.empty(4)
            values = base * np.array(list(signs) + [1])
            r[list(perm)] = values
            # q and -q are one rotation: keep the representative whose first non-zero is > 0.
            lead = r[np.flatnonzero(r)[0]]
            found.append(tuple(np.round(r if lead > 0 else -r, 12)))
    extra = np.array(sorted(set(found)))
    return np.concatenate([_tetrahedral(), extra])


def create_group(group, axis):
    """(M, 4) quaternions of the group named `group` ("I", "O", "T", "Cn", "Dn")."""
    if not isinstance(group, str):
        raise ValueError("`group` argument must be a string")
    if not isinstance(axis, str) or axis.lower() not in _AXES:
        raise ValueError("`axis` must be one of x, y, z, X, Y, Z")
    match = re.fullmatch(r"([CD])(\d+)|([IOT])", group)
    if match is None:
        raise ValueError("`group` must be one of 'I', 'O', 'T', 'Dn', 'Cn'")
    if match.group(3):
        return {"I": _icosahedral, "O": _octahedral, "T": _tetrahedral}[match.group(3)]()
    n = int(match.group(2))
    if n <= 0:
        raise ValueError("Group order must be positive")
    a = _AXES[axis.lower()]
    return _cyclic(n, a) if match.group(1) == "C" else _dihedral(n, a)
