"""Shape difference of two configurations once the best rigid motion is removed.

Two configurations of the same elements have the same shape when one is a
rotation plus a translation of the other. :func:`rigid_residual` fits that
motion by least squares (the Kabsch solution: the rotation from the singular
value decomposition of the cross-covariance of the centred point sets, a
reflection excluded) and returns the distance of every element from its
rigidly moved counterpart.
"""

from __future__ import annotations

import numpy as np

from ._metrics import MetricError

__all__ = ["rigid_fit", "rigid_residual"]


def rigid_fit(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation ``R`` and translation ``c`` minimising ``sum_k |R x_k + c - y_k|^2``.

    Parameters
    ----------
    x, y : (..., d) float64
        The same elements in two configurations (any leading shape, flattened).

    Returns
    -------
    R : (d, d) float64
        A proper rotation (``det R = +1``).
    c : (d,) float64
    """
    p, q = _points(x, y)
    pc, qc = p.mean(axis=0), q.mean(axis=0)
    u, _, vt = np.linalg.svd((p - pc).T @ (q - qc))
    fix = np.ones(p.shape[1])
    fix[-1] = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    R = vt.T @ np.diag(fix) @ u.T
    return R, qc - R @ pc


def rigid_residual(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``|R x_k + c - y_k|`` per element after the best rigid motion of :func:`rigid_fit`.

    Zero (to round-off) exactly when ``y`` is a rotated and translated ``x``.
    Returns a flat ``(n,)`` array in the elements' order.
    """
    p, q = _points(x, y)
    R, c = rigid_fit(p, q)
    return np.linalg.norm(p @ R.T + c - q, axis=1)


def _points(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a, b = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if a.shape != b.shape or a.ndim < 2 or a.shape[-1] < 2:
        raise MetricError(
            f"need two point sets of the same shape (..., d >= 2) (got {a.shape} and {b.shape})"
        )
    a, b = a.reshape(-1, a.shape[-1]), b.reshape(-1, b.shape[-1])
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise MetricError("point sets must be finite for a rigid fit")
    return a, b
