"""Rotation.align_vectors: Wahba's problem solved by the SVD (Kabsch), in numpy float64."""

import warnings

import numpy as np

from . import _rotation_math as rm


def _observations(v, name, dot):
    a = np.asarray(v, dtype=float)
    if a.ndim != 2 or a.shape[-1] != 3:
        raise ValueError(f"Expected input `{name}` to have shape (N, 3), got {a.shape}{dot}")
    return a


def align_vectors(a, b, weights, return_sensitivity):
    """(unit quaternion (1, 4) of the rotation C minimising sum w |a - C b|^2, the root of that
    sum at C, the sensitivity matrix or None)."""
    a = _observations(a, "a", "")
    b = _observations(b, "b", ".")
    if a.shape != b.shape:
        raise ValueError(f"Expected inputs `a` and `b` to have same shapes, got {a.shape} and "
                         f"{b.shape} respectively.")
    if weights is None:
        weights = np.ones(len(b))
    else:
        weights = np.asarray(weights, dtype=float)
        if weights.ndim != 1:
            raise ValueError(f"Expected `weights` to be 1 dimensional, got shape "
                             f"{weights.shape}.")
        if weights.shape[0] != b.shape[0]:
            raise ValueError("Expected `weights` to have number of values equal to number of "
                             f"input vectors, got {weights.shape[0]} values and {b.shape[0]} "
                             "vectors.")
        if np.any(weights < 0):
            raise ValueError("`weights` may not contain negative values")

    # The attitude profile matrix B = sum w a b^T; C = U diag(1, 1, det) V^T maximises tr(C^T B).
    profile = (weights[:, None] * a).T @ b
    u, s, vt = np.linalg.svd(profile)
    if np.linalg.det(u @ vt) < 0:   # the best orthogonal C is a reflection: take the rotation
        s[-1] = -s[-1]
        u[:, -1] = -u[:, -1]
    c = u @ vt
    if s[1] + s[2] < 1e-16 * s[0]:
        warnings.warn("Optimal rotation is not uniquely or poorly defined for the given sets "
                      "of vectors.", UserWarning, stacklevel=3)
    loss2 = np.sum(weights * np.sum(a * a + b * b, axis=1)) - 2 * np.sum(s)
    rssd = np.sqrt(max(loss2, 0))
    sensitivity = None
    if return_sensitivity:
        zeta = (s[0] + s[1]) * (s[1] + s[2]) * (s[2] + s[0])
        kappa = s[0] * s[1] + s[1] * s[2] + s[2] * s[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            sensitivity = np.mean(weights) / zeta * (kappa * np.eye(3) + profile @ profile.T)
    return rm.from_matrix(c[None]), rssd, sensitivity
