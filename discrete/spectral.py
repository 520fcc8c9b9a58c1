"""Random starts with a prescribed spectrum: Fourier amplitudes falling as ``|k|^-s``.

A white-noise start (``s = 0``) puts most of its energy in the shortest waves,
which the centroid step damps at once; a red start (``s`` of 1 to 3) is smooth
and relaxes slowly. Each coordinate of the displacement is an independent
field: its discrete Fourier coefficients have modulus ``|k|^-s`` (``k = 0``
removed, so the mean displacement is 0) and phases drawn from the seed, made
Hermitian so that the field is real.
"""

from __future__ import annotations

import math
from functools import reduce

import numpy as np

from ._errors import ModelError

__all__ = ["spectral_field", "wavenumbers"]


def wavenumbers(shape: tuple[int, ...], spacing: float = 1.0) -> np.ndarray:
    """``|k|`` on the FFT grid of ``shape`` (cycles per unit length), ``shape`` float64."""
    ks = [np.fft.fftfreq(int(n), d=spacing) for n in shape]
    return np.sqrt(reduce(np.add.outer, [k * k for k in ks]))


def _mirror(a: np.ndarray) -> np.ndarray:
    """``a[-k mod n]`` on every axis: the value at the opposite wavevector."""
    for ax in range(a.ndim):
        a = np.roll(np.flip(a, axis=ax), 1, axis=ax)
    return a


def spectral_field(
    shape: tuple[int, ...],
    exponent: float,
    amplitude: float,
    seed: int = 0,
    spacing: float = 1.0,
) -> np.ndarray:
    """Random displacement field with Fourier amplitudes ``|k|^-exponent``.

    Parameters
    ----------
    shape : tuple of int
        Lattice shape ``(n,)`` or ``(nx, ny)`` (also 3D).
    exponent : float
        ``s``: modulus of the coefficient at wavevector ``k`` is ``|k|^-s`` (before
        scaling); ``0`` is white noise.
    amplitude : float
        Largest displacement length ``max_k |u_k|`` after scaling (length units).
    seed : int
        Seed of ``numpy.random.default_rng`` for the phases.
    spacing : float
        Lattice step ``a`` (sets the unit of ``k``; the shape of the spectrum
        does not depend on it).

    Returns
    -------
    (*shape, d) float64
        Displacements ``u = x - X``, one independent field per coordinate.
    """
    shape = tuple(int(n) for n in shape)
    d = len(shape)
    kk = wavenumbers(shape, spacing)
    nz = kk > 0
    if not nz.any():
        raise ModelError(
            f"a spectral start needs at least 2 elements along some axis (shape {list(shape)})",
            key="initial.kind",
        )
    if not math.isfinite(exponent):
        raise ModelError(f"exponent must be finite (got {exponent!r})", key="initial.exponent")
    modulus = np.zeros(shape)
    modulus[nz] = kk[nz] ** (-float(exponent))
    rng = np.random.default_rng(seed)
    u = np.empty((*shape, d))
    for c in range(d):
        psi = rng.uniform(0.0, 2.0 * np.pi, shape)
        phase = psi - _mirror(psi)  # odd in k: the field is real; self-conjugate k get phase 0
        u[..., c] = np.fft.ifftn(modulus * np.exp(1j * phase)).real
    size = np.sqrt((u * u).sum(axis=-1)).max()
    return u * (float(amplitude) / size)
