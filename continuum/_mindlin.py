"""Mindlin's form II strain-gradient constants and their energy matrix.

Form II of Mindlin's isotropic strain-gradient energy (Mindlin 1964,
"Micro-structure in linear elasticity", Arch. Ration. Mech. Anal. 16, 51-78),
written with the strain gradient ``k_ijk = d_i e_jk``::

    W_2 = a1 k_iik k_kjj + a2 k_ijj k_ikk + a3 k_iik k_jjk + a4 k_ijk k_ijk + a5 k_ijk k_kji

The one-length model ``1/2 l^2 (lam |grad tr e|^2 + 2 mu grad e : grad e)`` is
the special case :func:`one_length_constants`.
"""

from __future__ import annotations

import numpy as np

from .problem import ContinuumError

__all__ = ["one_length_constants", "mindlin_matrix", "check_mindlin", "kappa_index"]


def one_length_constants(lam: float, mu: float, length: float) -> tuple[float, ...]:
    """Form II constants ``(a1, ..., a5)`` equal to the one-length model.

    Parameters
    ----------
    lam, mu : float
        Lamé constants (stress units).
    length : float
        Internal length ``l`` (length units).

    Returns
    -------
    tuple of 5 floats
        ``(0, lam l^2 / 2, 0, mu l^2, 0)`` (stress x length^2).
    """
    return (0.0, 0.5 * lam * length**2, 0.0, mu * length**2, 0.0)


def kappa_index(i: int, j: int, k: int) -> int:
    return 4 * i + 2 * j + k


def mindlin_matrix(constants: tuple[float, ...]) -> np.ndarray:
    """Symmetric matrix ``D`` with ``W_2 = k . D k`` for Mindlin's form II in 2D.

    Parameters
    ----------
    constants : (a1, a2, a3, a4, a5)

    Returns
    -------
    (8, 8) float64
        Acting on ``k`` flattened as ``k[4 i + 2 j + k] = d_i e_jk``.
    """
    a1, a2, a3, a4, a5 = (float(a) for a in constants)
    D = np.zeros((8, 8))
    r2 = range(2)
    for i in r2:
        for j in r2:
            for k in r2:
                # a1 k_iik k_kjj, a3 k_iik k_jjk
                D[kappa_index(i, i, k), kappa_index(k, j, j)] += a1
                D[kappa_index(i, i, k), kappa_index(j, j, k)] += a3
                # a2 k_ijj k_ikk
                D[kappa_index(i, j, j), kappa_index(i, k, k)] += a2
                # a4 k_ijk k_ijk, a5 k_ijk k_kji
                D[kappa_index(i, j, k), kappa_index(i, j, k)] += a4
                D[kappa_index(i, j, k), kappa_index(k, j, i)] += a5
    return 0.5 * (D + D.T)


def check_mindlin(constants: tuple[float, ...]) -> None:
    """Reject form II constants whose energy is not positive semi-definite."""
    if len(constants) != 5 or not all(np.isfinite(constants)):
        raise ContinuumError(f"material.mindlin needs five finite constants (got {constants!r})")
    # restrict to strain gradients k_ijk symmetric in (j, k): basis of 6 such tensors
    basis = []
    for i in range(2):
        for j, k in ((0, 0), (1, 1), (0, 1)):
            v = np.zeros(8)
            v[kappa_index(i, j, k)] = v[kappa_index(i, k, j)] = 1.0
            basis.append(v)
    B = np.array(basis).T
    ev = np.linalg.eigvalsh(B.T @ mindlin_matrix(constants) @ B)
    if ev.min() < -1e-12 * max(1.0, np.abs(ev).max()):
        raise ContinuumError(
            f"material.mindlin = {tuple(constants)} gives a gradient energy that is not "
            f"positive (eigenvalue {ev.min():.3g}); pick constants of a stable material"
        )
