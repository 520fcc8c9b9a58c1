"""Lattice geometry: indices, neighbourhoods and the fictitious frame (docs/model.md, "Lattice").

Positions live in a *padded* array: the true grid of ``shape`` surrounded by ``r``
layers of fictitious elements on every side. An element index ``k`` (a tuple with
one entry per axis, fictitious entries allowed in ``[-r, n + r - 1]``) maps to the
padded coordinate ``k + r`` and to a flat index in C order. Everything the
compiled kernel needs is precomputed here as flat integer arrays, so the kernel
itself is dimension-generic.

Axis 0 is ``x`` (index ``i``), axis 1 is ``y`` (index ``j``): ``X_k = a * k``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .stencil import Stencil, check_neighbourhood, ring_weights, slots, stencil_of

__all__ = ["Lattice", "LatticeError", "SIDES"]

#: Sides of the lattice by name: (axis, which end: 0 = low, 1 = high).
SIDES: dict[str, tuple[int, int]] = {
    "left": (0, 0),
    "right": (0, 1),
    "bottom": (1, 0),
    "top": (1, 1),
}


class LatticeError(ValueError):
    """An index, side or parameter does not fit the lattice."""


@dataclass(frozen=True)
class Lattice:
    """A regular lattice of true elements with its fictitious frame.

    Parameters
    ----------
    shape : tuple of int
        Number of true elements per axis, ``(n,)`` in 1D or ``(nx, ny)`` in 2D.
    order : int
        Interaction range ``r`` (1 = FNI, 2 = SNI, ...).
    spacing : float
        Reference lattice step ``a``: ``X_k = a k``.
    boundary_distance : float or None
        ``a_b``, the distance at which fictitious elements follow their owner
        and hence the equilibrium lattice step. ``None`` means ``a_b = a``.
    neighbourhood : ``"ball"`` or ``"ring"``
        Which slots the centroid reads: every element within Chebyshev
        distance ``r`` (ball), or only those at distance exactly ``r`` (ring).
    weights : sequence of r floats or None
        Ball only: weight ``w_m`` of every slot at Chebyshev distance ``m``; the
        centroid is the weighted mean ``sum w_q y_q / sum w_q``. A ring of weight
        0 has no slots and no bonds. ``None`` = all 1.

    Raises
    ------
    LatticeError
        A shape, order, spacing or boundary distance out of range.
    ModelError
        A neighbourhood that does not fit or makes an unstable lattice
        (see :func:`discrete.stencil.check_neighbourhood`); its ``key`` is
        ``"lattice.neighbourhood"`` or ``"lattice.weights"``.
    """

    shape: tuple[int, ...]
    order: int = 1
    spacing: float = 1.0
    boundary_distance: float | None = None
    neighbourhood: str = "ball"
    weights: tuple[float, ...] | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        shape = tuple(int(n) for n in self.shape)
        object.__setattr__(self, "shape", shape)
        if len(shape) not in (1, 2, 3):
            raise LatticeError(f"shape must have 1 or 2 entries (got {len(shape)}): e.g. [12, 12]")
        if any(n < 1 for n in shape):
            raise LatticeError(f"shape entries must be >= 1 (got {list(shape)})")
        if int(self.order) != self.order or self.order < 1:
            raise LatticeError(f"order must be an integer >= 1 (got {self.order!r})")
        object.__setattr__(self, "order", int(self.order))
        if not np.isfinite(self.spacing) or self.spacing <= 0:
            raise LatticeError(f"spacing must be a positive finite number (got {self.spacing!r})")
        object.__setattr__(self, "spacing", float(self.spacing))
        ab = self.spacing if self.boundary_distance is None else self.boundary_distance
        if not np.isfinite(ab) or ab <= 0:
            raise LatticeError(
                "boundary_distance must be a positive finite number "
                f"(got {self.boundary_distance!r})"
            )
        object.__setattr__(self, "boundary_distance", float(ab))
        w = check_neighbourhood(len(shape), self.order, self.neighbourhood, self.weights)
        object.__setattr__(self, "weights", w)

    # ------------------------------------------------------------------ sizes
    @property
    def dim(self) -> int:
        return len(self.shape)

    @property
    def a(self) -> float:
        return self.spacing

    @property
    def a_b(self) -> float:
        return float(self.boundary_distance)

    @property
    def r(self) -> int:
        return self.order

    @property
    def n_true(self) -> int:
        return int(np.prod(self.shape))

    @property
    def padded_shape(self) -> tuple[int, ...]:
        return tuple(n + 2 * self.r for n in self.shape)

    @property
    def n_padded(self) -> int:
        return int(np.prod(self.padded_shape))

    # ---------------------------------------------------------- neighbourhood
    @cached_property
    def offsets(self) -> np.ndarray:
        """Neighbour slot offsets ``q - k``, ``(nslot, d)`` int64, lexicographic.

        Every offset of Chebyshev length ``1 .. r`` whose ring has a non-zero
        weight (for a ring: length ``r`` only). The order is antisymmetric:
        ``offsets[nslot - 1 - s] == -offsets[s]``, so the slot of the reverse
        bond is :meth:`opposite`.
        """
        return slots(self.dim, self.r, self.neighbourhood, self.weights)[0]

    @cached_property
    def slot_weights(self) -> np.ndarray:
        """Weight ``w_q`` of each slot, ``(nslot,)`` float64 (all 1 by default)."""
        return slots(self.dim, self.r, self.neighbourhood, self.weights)[1]

    def slots(self) -> tuple[np.ndarray, np.ndarray]:
        """``(offsets, slot_weights)``: the centroid is ``sum w_q y_q / sum w_q`` over them."""
        return self.offsets, self.slot_weights

    @property
    def ring_weights(self) -> tuple[float, ...]:
        """Weight ``w_m`` of each Chebyshev ring ``m = 1 .. r`` (0 for a ring's inner rings)."""
        return ring_weights(self.r, self.neighbourhood, self.weights)

    @property
    def bond_distances(self) -> str:
        """The Chebyshev lengths of the slots in words: ``"1..3"``, ``"2"``, ``"1 or 3"``."""
        rings = [m + 1 for m, w in enumerate(self.ring_weights) if w != 0.0]
        if len(rings) > 1 and rings == list(range(rings[0], rings[-1] + 1)):
            return f"{rings[0]}..{rings[-1]}"
        return " or ".join(map(str, rings))

    @property
    def weight_sum(self) -> float:
        """``sum_q w_q`` over the slots."""
        return float(self.slot_weights.sum())

    @property
    def uniform_ball(self) -> bool:
        """Every slot of the ball, all of the same weight: the centroid is the plain mean
        of the ``(2r+1)^d - 1`` neighbours (the box sum minus the element itself)."""
        w = self.slot_weights
        return self.n_slots == (2 * self.r + 1) ** self.dim - 1 and bool(np.all(w == w[0]))

    @property
    def stencil(self) -> Stencil:
        """Moments, continuum-limit coefficients and stability of the neighbourhood."""
        return stencil_of(self.dim, self.r, self.neighbourhood, self.weights)

    @property
    def n_slots(self) -> int:
        return int(self.offsets.shape[0])

    def opposite(self, slot: int | np.ndarray) -> int | np.ndarray:
        return self.n_slots - 1 - slot

    @cached_property
    def strides(self) -> np.ndarray:
        """Flat strides of the padded array, ``(d,)`` int64."""
        p = self.padded_shape
        s = [int(np.prod(p[ax + 1 :])) for ax in range(self.dim)]
        return np.array(s, dtype=np.int64)

    @cached_property
    def flat_offsets(self) -> np.ndarray:
        """Flat padded index offset of each slot, ``(nslot,)`` int64."""
        return self.offsets @ self.strides

    @cached_property
    def slot_length(self) -> np.ndarray:
        """Euclidean index length ``|q - k|`` of each slot, ``(nslot,)`` float64."""
        return np.sqrt((self.offsets.astype(float) ** 2).sum(axis=1))

    @cached_property
    def slot_chebyshev(self) -> np.ndarray:
        """Chebyshev index length of each slot, ``(nslot,)`` int64."""
        return np.abs(self.offsets).max(axis=1)

    # ---------------------------------------------------------------- indices
    def contains(self, index, *, fictitious: bool = True) -> bool:
        """Whether ``index`` is a true element (or, if allowed, a fictitious one)."""
        k = np.asarray(index, dtype=np.int64).reshape(-1)
        if k.size != self.dim:
            return False
        lo = -self.r if fictitious else 0
        return bool(np.all(k >= lo) and np.all(k <= np.array(self.shape) - 1 - lo))

    def is_true(self, index) -> bool:
        return self.contains(index, fictitious=False)

    def flat(self, index) -> np.ndarray | int:
        """Flat padded index of element index(es) ``(..., d)``."""
        k = np.asarray(index, dtype=np.int64)
        if k.shape[-1:] != (self.dim,):
            raise LatticeError(f"index {index!r} must have {self.dim} entries")
        lo, hi = -self.r, np.array(self.shape) - 1 + self.r
        if np.any(k < lo) or np.any(k > hi):
            raise LatticeError(
                f"index {k.tolist()} is outside the lattice {list(self.shape)} and its "
                f"{self.r}-layer fictitious frame (allowed per axis: {lo} .. n-1+{self.r})"
            )
        out = (k + self.r) @ self.strides
        return int(out) if out.ndim == 0 else out

    def unflat(self, flat) -> np.ndarray:
        """Element index ``(..., d)`` of flat padded index(es)."""
        f = np.asarray(flat, dtype=np.int64)
        coords = np.stack(np.unravel_index(f, self.padded_shape), axis=-1)
        return coords - self.r

    @cached_property
    def true_indices(self) -> np.ndarray:
        """All true element indices in C order, ``(n_true, d)`` int64."""
        grids = np.meshgrid(*[np.arange(n) for n in self.shape], indexing="ij")
        return np.stack([g.ravel() for g in grids], axis=-1).astype(np.int64)

    @cached_property
    def true_flat(self) -> np.ndarray:
        """Flat padded index of every true element in C order, ``(n_true,)``."""
        return self.flat(self.true_indices)

    @cached_property
    def padded_is_true(self) -> np.ndarray:
        """``(n_padded,)`` bool: which padded cells are true elements."""
        m = np.zeros(self.n_padded, dtype=bool)
        m[self.true_flat] = True
        return m

    @cached_property
    def true_rank(self) -> np.ndarray:
        """``(n_padded,)`` int64: rank of a true element in C order, -1 if fictitious."""
        rank = np.full(self.n_padded, -1, dtype=np.int64)
        rank[self.true_flat] = np.arange(self.n_true)
        return rank

    # ------------------------------------------------------ fictitious frame
    @cached_property
    def fictitious_flat(self) -> np.ndarray:
        """Flat padded indices of all fictitious elements, ``(nf,)``."""
        return np.flatnonzero(~self.padded_is_true)

    @cached_property
    def fictitious_owner(self) -> np.ndarray:
        """Flat padded index of each fictitious element's owner ``clamp(f)``, ``(nf,)``."""
        f = self.unflat(self.fictitious_flat)
        o = np.clip(f, 0, np.array(self.shape) - 1)
        return self.flat(o)

    @cached_property
    def fictitious_shift(self) -> np.ndarray:
        """``a_b (f - o(f))`` of each fictitious element, ``(nf, d)`` float64."""
        f = self.unflat(self.fictitious_flat)
        o = np.clip(f, 0, np.array(self.shape) - 1)
        return self.a_b * (f - o).astype(float)

    # ------------------------------------------------------------- selectors
    def edge(self, side: str) -> np.ndarray:
        """True element indices on one side, ``(m, d)``; ``side`` in left/right/bottom/top."""
        axis, end = self._side(side)
        k = self.true_indices
        value = 0 if end == 0 else self.shape[axis] - 1
        return k[k[:, axis] == value]

    def frame(self, side: str) -> np.ndarray:
        """Fictitious element indices beyond one side: all ``r`` layers and corners, ``(m, d)``."""
        axis, end = self._side(side)
        k = self.unflat(self.fictitious_flat)
        mask = k[:, axis] < 0 if end == 0 else k[:, axis] > self.shape[axis] - 1
        return k[mask]

    def _side(self, side: str) -> tuple[int, int]:
        names = [s for s, (ax, _) in SIDES.items() if ax < self.dim]
        if side not in names:
            raise LatticeError(
                f"unknown side {side!r} for a {self.dim}D lattice; pick one of {names}"
            )
        return SIDES[side]

    # ------------------------------------------------------------- positions
    def reference(self) -> np.ndarray:
        """Reference positions ``X_k = a k`` of the true elements, ``(*shape, d)``."""
        return (self.spacing * self.true_indices.astype(float)).reshape(*self.shape, self.dim)

    def pad(self, positions: np.ndarray) -> np.ndarray:
        """Padded flat state ``(n_padded, d)`` from true positions ``(*shape, d)``.

        Every fictitious element is placed at ``x_o(f) + a_b (f - o(f))``.
        """
        x = np.asarray(positions, dtype=float)
        if x.shape != (*self.shape, self.dim):
            raise LatticeError(
                f"positions must have shape {(*self.shape, self.dim)} (got {x.shape})"
            )
        state = np.empty((self.n_padded, self.dim))
        state[self.true_flat] = x.reshape(-1, self.dim)
        state[self.fictitious_flat] = state[self.fictitious_owner] + self.fictitious_shift
        return state

    def unpad(self, state: np.ndarray) -> np.ndarray:
        """True positions ``(*shape, d)`` from a padded flat state ``(n_padded, d)``."""
        return np.asarray(state)[self.true_flat].reshape(*self.shape, self.dim)

    # ------------------------------------------------------------------ bonds
    @cached_property
    def bond_slots(self) -> tuple[np.ndarray, np.ndarray]:
        """Every true-true bond once: ``(rank_k, slot)`` with ``slot >= nslot // 2``.

        A bond is a pair of true elements whose offset is a slot (a ring of
        weight 0, or the inside of a ring neighbourhood, carries no bonds).

        Returns
        -------
        k : (m,) int64
            C-order rank of the first element.
        s : (m,) int64
            Slot from ``k`` to ``q = k + offsets[s]`` (``q`` is true).
        """
        half = self.n_slots // 2
        ks, ss = [], []
        for s in range(half, self.n_slots):  # positive lexicographic half
            q = self.true_indices + self.offsets[s]
            ok = np.all((q >= 0) & (q < np.array(self.shape)), axis=1)
            ks.append(np.flatnonzero(ok))
            ss.append(np.full(ok.sum(), s, dtype=np.int64))
        return np.concatenate(ks), np.concatenate(ss)
