"""Neighbourhood stencils of the weighted centroid: slots, moments, continuum limit, stability.

A neighbourhood of range ``r`` in ``d`` dimensions is a set of *slots*, offsets
``q`` with Chebyshev length ``m = max_a |q_a|`` in ``1 .. r``, each with the
weight ``w_m`` of its ring:

- ``"ball"``: every ring ``1 .. r``, weights ``w_1 .. w_r`` (all 1 by default,
  the plain mean over the ``(2r+1)^d - 1`` neighbours); a ring of weight 0 has
  no slots;
- ``"ring"``: only ring ``r``, weight 1 (the paper's ``N_r`` alone).

The centroid is ``sum_q w_q y_q / sum_q w_q``. Per coordinate, the fixed-point
equation is the weighted graph Laplacian ``sum_q w_q (u_(k+q) - u_k) = 0``; on a
plane wave ``u_k = exp(i theta . k)`` it multiplies by ``-sigma(theta)`` with the
*symbol*

    sigma(theta) = sum_q w_q (1 - cos(theta . q)).

The lattice is stable (the centroid map contracts every wave) when
``sum w > 0``, ``S2 > 0`` and ``sigma > 0`` on ``[-pi, pi]^d`` minus 0. For small
``theta`` (moments unnormalised, ``S2 = sum w q_x^2``, ``S4 = sum w q_x^4``,
``S22 = sum w q_x^2 q_y^2``)

    sigma(theta) = S2/2 |theta|^2
                   - (S4 sum_a theta_a^4 + 6 S22 sum_(a<b) theta_a^2 theta_b^2) / 24 + O(theta^6)

which is, divided by ``S2/2``, the symbol of the continuum limit per component
``-Lap u + c1 a^2 Lap^2 u + c2 a^2 (d_x^4 + d_y^4) u = 0`` with
``c1 = -S22 / (4 S2)`` and ``c2 = -(S4 - 3 S22) / (12 S2)``. Positive weights
give ``S22 > 0``, hence ``c1 < 0``: a softening correction at short
wavelengths, not the stiffening of a strain-gradient medium; only a negative
outer ring can change that sign.

A ball is a sum of full boxes: with ``c_m = w_m - w_(m+1)`` (``w_(r+1) = 0``) the
weighted neighbour sum is ``sum_m c_m`` times the box sum of radius ``m`` (centre
excluded), see :func:`box_coefficients`. The symbol follows the same way from
the Dirichlet kernel ``D_m(t) = sum_(|j|<=m) cos(j t)``:
``sigma = sum_m c_m ((2m+1)^d - prod_a D_m(theta_a))``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property, lru_cache, reduce

import numpy as np

from ._errors import ModelError

__all__ = [
    "NEIGHBOURHOODS",
    "Stencil",
    "stencil_of",
    "ring_weights",
    "slots",
    "box_coefficients",
    "symbol",
    "symbol_minimum",
    "outer_weight_bound",
    "check_neighbourhood",
]

NEIGHBOURHOODS = ("ball", "ring")

# grid points per axis on [0, pi] for the symbol minimum, by dimension
_GRID = {1: 20001, 2: 401, 3: 81}


def _validate(
    d: int, r: int, neighbourhood: str, weights, *, split_ok: bool = False
) -> tuple[float, ...] | None:
    """Weights as a tuple of ``r`` floats (``None``: unweighted); refuse what does not fit."""
    if neighbourhood not in NEIGHBOURHOODS:
        raise ModelError(
            f"neighbourhood {neighbourhood!r} unknown; pick one of {list(NEIGHBOURHOODS)}",
            key="lattice.neighbourhood",
        )
    if neighbourhood == "ring":
        if weights is not None:
            raise ModelError(
                "weights apply to neighbourhood = 'ball' only (a ring has one ring of slots); "
                "drop weights or use neighbourhood = 'ball'",
                key="lattice.weights",
            )
        if d == 1 and r >= 2 and not split_ok:
            raise ModelError(
                f"a 1D ring of order {r} splits the chain into {r} sublattices that never "
                "interact (its symbol vanishes at theta = 2 pi / r); use 'ball', or order = 1",
                key="lattice.neighbourhood",
            )
        return None
    if weights is None:
        return None
    try:
        w = tuple(float(x) for x in weights)
    except (TypeError, ValueError):
        raise ModelError(
            f"weights must be a list of {r} numbers w_1 .. w_{r} (got {weights!r})",
            key="lattice.weights",
        ) from None
    if len(w) != r:
        raise ModelError(
            f"weights must have one entry per ring 1 .. {r} (order = {r}), got {len(w)}: {list(w)}",
            key="lattice.weights",
        )
    if not all(math.isfinite(x) for x in w):
        raise ModelError(f"weights must be finite (got {list(w)})", key="lattice.weights")
    return w


def ring_weights(r: int, neighbourhood: str = "ball", weights=None) -> tuple[float, ...]:
    """Weight ``w_m`` of each Chebyshev ring ``m = 1 .. r``."""
    if neighbourhood == "ring":
        return (0.0,) * (r - 1) + (1.0,)
    return (1.0,) * r if weights is None else tuple(float(x) for x in weights)


def slots(d: int, r: int, neighbourhood: str = "ball", weights=None):
    """Slot offsets and weights of a neighbourhood.

    Returns
    -------
    offsets : (n_slots, d) int64
        Every ``q != 0`` with ``max |q_a| <= r`` whose ring has a non-zero
        weight, in lexicographic order (antisymmetric: ``offsets[-1 - s] == -offsets[s]``).
    weights : (n_slots,) float64
    """
    w = ring_weights(r, neighbourhood, weights)
    rng = range(-r, r + 1)
    offs, ws = [], []
    for o in itertools.product(rng, repeat=d):
        m = max(abs(c) for c in o)
        if m and w[m - 1] != 0.0:
            offs.append(o)
            ws.append(w[m - 1])
    return np.array(offs, dtype=np.int64).reshape(-1, d), np.array(ws, dtype=np.float64)


def box_coefficients(weights: Sequence[float] | str, r: int) -> np.ndarray:
    """Coefficients ``c_1 .. c_r`` of the neighbourhood as a sum of centred boxes.

    ``sum_q w_q x_(k+q) = sum_m c_m (box sum of radius m around k, minus x_k)``
    with ``c_m = w_m - w_(m+1)`` and ``w_(r+1) = 0``.

    Parameters
    ----------
    weights : sequence of r floats, or ``"ball"`` / ``"ring"``
        Per-ring weights ``w_1 .. w_r``; ``"ball"`` = all 1 (``c_r = 1``, others 0),
        ``"ring"`` = ring ``r`` only (``c_r = 1``, ``c_(r-1) = -1``).
    r : int
    """
    if isinstance(weights, str):
        w = ring_weights(r, weights, None)
    else:
        w = tuple(float(x) for x in weights)
        if len(w) != r:
            raise ModelError(f"need {r} weights (got {len(w)})", key="lattice.weights")
    wa = np.array(w + (0.0,))
    return wa[:-1] - wa[1:]


def _deficit(t: np.ndarray, r: int) -> np.ndarray:
    """``(2m+1) - D_m(t) = 4 sum_(j<=m) sin^2(j t / 2)`` for ``m = 1 .. r``, ``(*t.shape, r)``.

    Written with sines so that long waves keep their digits (``1 - cos`` would
    cancel them away).
    """
    t = np.asarray(t, dtype=float)
    j = np.arange(1, r + 1)
    return 4.0 * np.cumsum(np.sin(0.5 * t[..., None] * j) ** 2, axis=-1)


def _box_symbol(deficits: Sequence[np.ndarray], n: float) -> np.ndarray:
    """``n^d - prod_a (n - E_a)`` without cancellation, by ``F_(k+1) = n F_k + P_k E_k``."""
    f = np.zeros_like(deficits[0])
    p = np.ones_like(deficits[0])
    for e in deficits:
        f = n * f + p * e
        p = p * (n - e)
    return f


def _symbol_axes(axes: Sequence[np.ndarray], c: np.ndarray) -> np.ndarray:
    """Symbol on the tensor grid of the 1D ``axes`` (one array per dimension)."""
    d = len(axes)
    r = c.size
    ek = [_deficit(t, r) for t in axes]
    out = np.zeros(tuple(t.size for t in axes))
    for m in range(r):
        if c[m] == 0.0:
            continue
        grids = [ek[a][:, m].reshape((1,) * a + (-1,) + (1,) * (d - a - 1)) for a in range(d)]
        grids = np.broadcast_arrays(*grids)
        out += c[m] * _box_symbol(grids, 2.0 * m + 3.0)
    return out


def symbol(theta, r: int, neighbourhood: str = "ball", weights=None) -> np.ndarray:
    """``sigma(theta) = sum_q w_q (1 - cos(theta . q))`` at points ``theta`` ``(..., d)``."""
    th = np.asarray(theta, dtype=float)
    c = box_coefficients(ring_weights(r, neighbourhood, weights), r)
    ek = _deficit(th, r)  # (..., d, r)
    d = th.shape[-1]
    out = np.zeros(th.shape[:-1])
    for m in range(r):
        out += c[m] * _box_symbol([ek[..., a, m] for a in range(d)], 2.0 * m + 3.0)
    return out


def _moments(offsets: np.ndarray, w: np.ndarray) -> tuple[float, float, float, float]:
    q = offsets.astype(float)
    total = float(w.sum())
    s2 = float((w * q[:, 0] ** 2).sum()) if q.size else 0.0
    s4 = float((w * q[:, 0] ** 4).sum()) if q.size else 0.0
    s22 = float((w * q[:, 0] ** 2 * q[:, 1] ** 2).sum()) if q.shape[1] >= 2 else 0.0
    return total, s2, s4, s22


def _ratio_grid(axes: list[np.ndarray], c: np.ndarray, s2: float) -> np.ndarray:
    """``sigma / |theta|^2`` on a tensor grid, with its limit ``S2 / 2`` at ``theta = 0``."""
    sig = _symbol_axes(axes, c)
    n2 = reduce(np.add.outer, [t * t for t in axes])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(n2 > 0, sig / np.where(n2 > 0, n2, 1.0), 0.5 * s2)


def _grid_min(axes: list[np.ndarray], ratio: np.ndarray) -> tuple[float, np.ndarray]:
    i = np.unravel_index(int(np.argmin(ratio)), ratio.shape)
    return float(ratio[i]), np.array([axes[a][i[a]] for a in range(len(axes))])


def _coarse_axes(d: int) -> list[np.ndarray]:
    # sigma is even in each theta_a: [0, pi]^d covers the whole zone
    return [np.linspace(0.0, math.pi, _GRID.get(d, 41))] * d


def _refine(c: np.ndarray, s2: float, best: float, at: np.ndarray, h: float):
    """Local refinement: ever finer tensor grids around the best point, down to ~1e-10."""
    d = at.size
    n = 41 if d <= 2 else 13
    while h > 1e-10:
        axes = [np.clip(np.linspace(x - h, x + h, n), 0.0, math.pi) for x in at]
        val, where = _grid_min(axes, _ratio_grid(axes, c, s2))
        if val < best:
            best, at = val, where
        h *= 2.0 / (n - 1)
    return best, at


def _symbol_min_weights(d: int, w: tuple[float, ...], coarse: np.ndarray | None = None):
    """Minimum of ``sigma / |theta|^2`` for per-ring weights ``w`` (``coarse``: its grid values)."""
    c = box_coefficients(w, len(w))
    s2 = _moments(*slots(d, len(w), "ball", w))[1]
    axes = _coarse_axes(d)
    if coarse is None:
        coarse = _ratio_grid(axes, c, s2)
    best, at = _refine(c, s2, *_grid_min(axes, coarse), axes[0][1] - axes[0][0])
    return best, tuple(float(x) for x in at)


@lru_cache(maxsize=512)
def _symbol_min_cached(d: int, w: tuple[float, ...]):
    return _symbol_min_weights(d, w)


def symbol_minimum(
    d: int, r: int, neighbourhood: str = "ball", weights=None
) -> tuple[float, tuple[float, ...]]:
    """Minimum over ``theta != 0`` of ``sigma(theta) / |theta|^2`` and where it is attained.

    The ratio tends to ``S2 / 2`` at ``theta -> 0`` (counted as the value at 0),
    so the lattice's symbol is positive away from 0 exactly when this minimum is
    positive. Found on a tensor grid of ``[0, pi]^d`` (the symbol is even in every
    component) refined locally around the best grid point.

    Returns
    -------
    value : float
    theta : tuple of d floats in ``[0, pi]``
    """
    return _symbol_min_cached(int(d), ring_weights(r, neighbourhood, weights))


def _problem(d: int, w: tuple[float, ...], coarse: np.ndarray | None = None) -> str | None:
    """Why per-ring weights ``w`` make an unstable lattice, or ``None`` if stable.

    ``coarse``: the ratio ``sigma / |theta|^2`` on the coarse grid, if known.
    """
    offs, sw = slots(d, len(w), "ball", w)
    total, s2, _, _ = _moments(offs, sw)
    scale = float(np.abs(sw).sum()) if sw.size else 0.0
    if not total > 1e-12 * max(scale, 1.0):
        return f"the slot weights sum to {total:.6g} (must be > 0)"
    if not s2 > 1e-12 * scale:
        return f"S2 = sum w q_x^2 = {s2:.6g} (must be > 0: long waves would not relax)"
    if coarse is None:
        value, at = symbol_minimum(d, len(w), "ball", w)
    else:
        value, at = _symbol_min_weights(d, w, coarse)
    if not value > 1e-12 * scale:
        where = ", ".join(f"{x:.4g}" for x in at)
        return (
            f"the symbol sigma(theta) = sum w (1 - cos(theta . q)) is not positive at "
            f"theta = ({where}) (sigma / |theta|^2 = {value:.4g}): that wave grows or never decays"
        )
    return None


def outer_weight_bound(d: int, inner: Sequence[float]) -> float | None:
    """Most negative stable weight of the outer ring, the inner rings held at ``inner``.

    Bisection on the stability test (sum, ``S2`` and the symbol minimum on the
    grid, refined locally) for ``w_r`` in ``(lo, 0]``: the lattice is stable
    exactly for ``w_r`` above the returned value. The symbol is linear in
    ``w_r``, so its grid values are computed once for the inner rings and once
    for the outer ring. ``None`` when ``w_r = 0`` is itself unstable (no
    negative outer weight helps) or there are no inner rings (``r = 1``).
    """
    return _outer_bound(int(d), tuple(float(x) for x in inner))


@lru_cache(maxsize=256)
def _outer_bound(d: int, inner: tuple[float, ...]) -> float | None:
    r = len(inner) + 1
    if r == 1 or _problem(d, inner + (0.0,)) is not None:
        return None
    axes = _coarse_axes(d)
    parts = []
    for w in (inner + (0.0,), (0.0,) * (r - 1) + (1.0,)):
        s2 = _moments(*slots(d, r, "ball", w))[1]
        parts.append(_ratio_grid(axes, box_coefficients(w, r), s2))

    def unstable(x: float) -> bool:
        return _problem(d, inner + (x,), parts[0] + x * parts[1]) is not None

    lo = -1.0
    while not unstable(lo):
        lo *= 2.0
        if lo < -1e12:  # pragma: no cover - the sum of weights turns negative long before
            return None
    hi = 0.0
    while True:
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            return hi
        if unstable(mid):
            lo = mid
        else:
            hi = mid


def _bound_message(d: int, r: int, w: tuple[float, ...]) -> str:
    if r == 1:
        return "with order = 1 the only ring must have a positive weight"
    inner = w[:-1]
    b = outer_weight_bound(d, inner)
    if b is None:  # the inner rings themselves are unstable: quote the unit-weight bound
        inner = (1.0,) * (r - 1)
        b = outer_weight_bound(d, inner)
    names = "w_1" if r == 2 else f"[w_1 .. w_{r - 1}]"
    given = f"{inner[0]:g}" if r == 2 else "[" + ", ".join(f"{x:g}" for x in inner) + "]"
    return (
        f"with {names} = {given} the lattice is stable exactly for w_{r} > {b:.6g} "
        f"(the most negative stable outer-ring weight for order {r} in {d}D)"
    )


def check_neighbourhood(d: int, r: int, neighbourhood: str = "ball", weights=None):
    """Validate a neighbourhood; return the weights as a tuple of floats (or ``None``).

    Raises
    ------
    ModelError
        With ``key = "lattice.neighbourhood"`` or ``"lattice.weights"``: unknown
        neighbourhood, weights with a ring, a 1D ring of order >= 2, weights of
        the wrong length or not finite, or an unstable lattice (the message
        states the most negative stable outer-ring weight for this order).
    """
    w = _validate(int(d), int(r), neighbourhood, weights)
    if w is None:
        return None
    why = _problem(int(d), w)
    if why is not None:
        raise ModelError(
            f"weights {list(w)} give an unstable lattice: {why}; {_bound_message(d, r, w)}",
            key="lattice.weights",
        )
    return w


@dataclass(frozen=True)
class Stencil:
    """Everything the weights of a neighbourhood imply (see the module docstring).

    Attributes
    ----------
    dim, order : int
    neighbourhood : str
    weights : tuple of float
        ``w_1 .. w_r`` per Chebyshev ring.
    offsets : (n_slots, d) int64
    slot_weights : (n_slots,) float64
    total : float
        ``sum_q w_q``.
    s2, s4, s22 : float
        Unnormalised moments ``sum w q_x^2``, ``sum w q_x^4``, ``sum w q_x^2 q_y^2`` (0 in 1D).
    c1, c2 : float
        Continuum-limit coefficients per component.
    diffusivity : float
        ``D = S2 / (2 sum w)``, in ``a^2`` per step.
    symbol_min : float
        Minimum of ``sigma(theta) / |theta|^2`` over ``theta != 0``.
    symbol_argmin : tuple of float
        Where it is attained (in ``[0, pi]^d``; all 0 means the longest waves).
    problem : str or None
        Why the lattice is unstable, ``None`` if it is stable.
    outer_bound : float or None
        Most negative stable outer-ring weight with the inner rings as given.
    """

    dim: int
    order: int
    neighbourhood: str
    weights: tuple[float, ...]
    offsets: np.ndarray = field(repr=False, compare=False)
    slot_weights: np.ndarray = field(repr=False, compare=False)
    total: float
    s2: float
    s4: float
    s22: float
    c1: float
    c2: float
    diffusivity: float

    # the symbol scans cost a grid search each: computed when first asked for
    @cached_property
    def _minimum(self) -> tuple[float, tuple[float, ...]]:
        return symbol_minimum(self.dim, self.order, "ball", self.weights)

    @property
    def symbol_min(self) -> float:
        return self._minimum[0]

    @property
    def symbol_argmin(self) -> tuple[float, ...]:
        return self._minimum[1]

    @cached_property
    def problem(self) -> str | None:
        return _problem(self.dim, self.weights)

    @cached_property
    def outer_bound(self) -> float | None:
        return outer_weight_bound(self.dim, self.weights[:-1]) if self.order >= 2 else None

    @property
    def stable(self) -> bool:
        return self.problem is None

    def describe(self) -> list[str]:
        """Human-readable summary, one line per item."""
        w = ", ".join(f"{x:g}" for x in self.weights)
        lines = [
            f"neighbourhood {self.neighbourhood!r}, d = {self.dim}, r = {self.order}, "
            f"ring weights w_1..w_{self.order} = [{w}]",
            f"slots: {self.offsets.shape[0]}, sum w = {self.total:g}",
            f"moments: S2 = {self.s2:g}, S4 = {self.s4:g}, S22 = {self.s22:g}",
            "continuum limit per component: -Lap u + c1 a^2 Lap^2 u + c2 a^2 (d_x^4 + d_y^4) u = 0 "
            f"with c1 = {self.c1:.6g}, c2 = {self.c2:.6g}",
        ]
        if self.dim >= 2:
            sign = (
                "softening at short wavelengths (as every positive-weight ball)"
                if self.c1 < 0
                else "stiffening at short wavelengths (strain-gradient-like)"
            )
            lines.append(f"  c1 {'<' if self.c1 < 0 else '>='} 0: {sign}")
        lines.append(
            f"per-step propagation diffusivity D = S2 / (2 sum w) = {self.diffusivity:.6g} a^2"
        )
        at = ", ".join(f"{x:.4g}" for x in self.symbol_argmin)
        lines.append(
            f"symbol: min of sigma(theta)/|theta|^2 = {self.symbol_min:.6g} at theta = ({at})"
        )
        lines.append("stable" if self.stable else f"UNSTABLE: {self.problem}")
        if self.outer_bound is not None:
            lines.append(
                f"most negative stable outer-ring weight (inner rings as given): "
                f"w_{self.order} > {self.outer_bound:.6g}"
            )
        return lines


@lru_cache(maxsize=256)
def _stencil_cached(d: int, r: int, neighbourhood: str, weights) -> Stencil:
    w = ring_weights(r, neighbourhood, weights)
    offs, sw = slots(d, r, neighbourhood, weights)
    offs.setflags(write=False)
    sw.setflags(write=False)
    total, s2, s4, s22 = _moments(offs, sw)
    c1 = -s22 / (4.0 * s2) if s2 != 0 else math.nan
    c2 = -(s4 - 3.0 * s22) / (12.0 * s2) if s2 != 0 else math.nan
    diff = s2 / (2.0 * total) if total != 0 else math.nan
    return Stencil(
        dim=d,
        order=r,
        neighbourhood=neighbourhood,
        weights=w,
        offsets=offs,
        slot_weights=sw,
        total=total,
        s2=s2,
        s4=s4,
        s22=s22,
        c1=c1,
        c2=c2,
        diffusivity=diff,
    )


def stencil_of(d: int, r: int, neighbourhood: str = "ball", weights=None) -> Stencil:
    """The :class:`Stencil` of a neighbourhood; unstable weights are described, not refused.

    Parameters
    ----------
    d : int
        Dimension (1, 2 or 3).
    r : int
        Interaction range (order).
    neighbourhood : ``"ball"`` or ``"ring"``
    weights : sequence of r floats, optional
        Per-ring weights (ball only).

    Raises
    ------
    ModelError
        An unknown neighbourhood, weights with a ring, or weights of the wrong length.
    """
    d, r = int(d), int(r)
    if d < 1 or r < 1:
        raise ModelError(f"stencil needs d >= 1 and r >= 1 (got d = {d}, r = {r})")
    w = _validate(d, r, neighbourhood, weights, split_ok=True)  # described, not refused
    return _stencil_cached(d, r, neighbourhood, w)
