"""Crack geometry and crack measures of fracture runs (the paper's Fig 14-18).

Everything here works on the bond lists a fracture run returns
(``Result.broken``, ``Result.broken_step``) and never runs the model; the
studies that do (the critical threshold, the plateau study, the growth law)
are in :mod:`discrete.crack_study`.

* :func:`notch` -- the bonds a straight cut from a free edge severs (the paper's
  6-bond defect at the middle of the bottom side is ``notch(lattice)`` for FNI);
* :func:`crack_history` -- broken count, crack length, tip and number of
  components of the intact-bond graph at every step, and the split step;
* :func:`plateau` -- the almost-steady state before the abrupt opening
  (paper, Fig 18).

Definitions (where the paper is silent, this module decides):

Crack length
    Reference (Lagrangian) midpoints ``(k + q) / 2`` of the broken bonds,
    measured along the inward normal of the edge of origin from the free
    boundary (half a step outside the edge row, where the fictitious frame puts
    it); the length is the largest such distance, in units of ``a``. A cut
    through the two bottom rows (:func:`notch` with ``depth=2``) has length 2.
Tip
    The reference position ``a (k + q) / 2`` of the deepest broken bond (the
    mean of the deepest ones if several tie), NaN while nothing is broken.
Split step
    The first step after which the graph of intact bonds has more than one
    component (0 if the defects alone split the body).
Plateau
    After the leaders stop at ``t_stop``, the break steps ``s_1 < s_2 < ...``
    (up to the split step, if the body splits: later breaks only tidy up the
    pieces) with ``s_0 = t_stop``; the *opening* is the break step that ends the
    longest break-free interval ``s_i - s_{i-1}``; the plateau duration is
    ``t_open - t_stop`` (the time the body looks at rest before the abrupt
    opening).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np

from .lattice import SIDES, Lattice
from .model import Model

__all__ = [
    "CrackError",
    "notch",
    "bond_pairs",
    "CrackHistory",
    "crack_history",
    "component_history",
    "split_step",
    "crack_length",
    "origin_side",
    "Plateau",
    "plateau",
    "leaders_stop",
]

logger = logging.getLogger(__name__)

Bond = tuple[tuple[int, ...], tuple[int, ...]]


class CrackError(ValueError):
    """A crack analysis was asked something the data does not support."""


# ------------------------------------------------------------------ the notch
def _side_frame(lattice: Lattice, side: str) -> tuple[int, int, int]:
    """``(normal axis, along axis, end)`` of a side of a 2D lattice."""
    if lattice.dim != 2:
        raise CrackError(f"a notch needs a 2D lattice (got {lattice.dim}D)")
    if side not in SIDES:
        raise CrackError(f"unknown side {side!r}; pick one of {list(SIDES)}")
    axis, end = SIDES[side]
    return axis, 1 - axis, end


def _inward(lattice: Lattice, coord: np.ndarray, axis: int, end: int) -> np.ndarray:
    """Index distance of a coordinate along ``axis`` from the edge row of a side."""
    return coord if end == 0 else (lattice.shape[axis] - 1) - coord


def bond_pairs(lattice: Lattice) -> np.ndarray:
    """Every true-true bond of the interaction range once, ``(m, 2, d)`` int64.

    The first element of each pair precedes the second lexicographically (the
    bond order of :attr:`Lattice.bond_slots`).
    """
    k, s = lattice.bond_slots
    a = lattice.true_indices[k]
    return np.stack([a, a + lattice.offsets[s]], axis=1)


def notch(
    lattice: Lattice,
    side: str = "bottom",
    at: float | None = None,
    depth: float = 2.0,
    width: float = 0.0,
) -> tuple[Bond, ...]:
    """Bonds severed by a straight cut entering the body from a free edge.

    The cut is the segment (``width = 0``) or the open slot (``width > 0``) along
    the inward normal of ``side``, centred at index coordinate ``at`` along the
    edge, from the free boundary (half a step outside the edge row) to ``depth``
    steps inside the edge row. A bond of the interaction range (any pair of true
    elements within Chebyshev distance ``r``) is severed when its reference
    segment crosses the cut strictly before the tip (the tip bond stays intact:
    it is where the crack goes on). For FNI with ``at`` between two columns,
    ``depth=2`` severs 6 bonds -- the paper's defect of Fig 16: the two bottom
    horizontal bonds and the four diagonals of the two bottom cells -- and
    ``depth=k`` severs ``3k`` bonds.

    Parameters
    ----------
    lattice : Lattice
        A 2D lattice.
    side : {"bottom", "top", "left", "right"}
        The edge the cut enters from.
    at : float or None
        Index coordinate along the edge (``i`` for bottom/top, ``j`` for
        left/right) of the cut's centre line. ``None``: the middle,
        ``(n - 1) / 2``, moved half a step down when ``n`` is odd so the cut
        passes between two columns of elements.
    depth : float
        How far past the edge row the cut reaches, in units of ``a`` (> 0).
    width : float
        Width of the slot in units of ``a`` (0 = a line). The slot must not
        contain an element (it would be cut loose): ``width < 1`` when ``at``
        is half-integer.

    Returns
    -------
    tuple of ((i, j), (i', j'))
        The severed bonds, each pair in lattice bond order, sorted; ready for
        ``Fracture(defects=...)``.
    """
    axis, along, end = _side_frame(lattice, side)
    n_along = lattice.shape[along]
    if not (np.isfinite(depth) and depth > 0):
        raise CrackError(f"notch depth must be a positive number of steps (got {depth!r})")
    if not (np.isfinite(width) and width >= 0):
        raise CrackError(f"notch width must be >= 0 (got {width!r})")
    if at is None:
        at = (n_along - 1) / 2
        if float(at).is_integer():
            at -= 0.5
    at = float(at)
    if not (0 <= at <= n_along - 1):
        raise CrackError(f"notch position at={at} is outside the edge (0 .. {n_along - 1})")
    half = width / 2
    lo, hi = at - half, at + half
    nodes = np.arange(n_along)
    if width == 0 and float(at).is_integer():
        raise CrackError(
            f"a line notch at={at} runs through a column of elements; put it between "
            f"two columns (e.g. at={at + 0.5})"
        )
    inside = (nodes > lo) & (nodes < hi)
    if inside.any():
        raise CrackError(
            f"the notch slot ({lo}, {hi}) contains element column(s) {nodes[inside].tolist()}, "
            "which would be cut loose; narrow the slot or move it between columns"
        )
    pairs = bond_pairs(lattice)
    p0 = pairs[:, 0].astype(float)
    p1 = pairs[:, 1].astype(float)
    # coordinates in the cut's frame: u along the edge, s inward from the edge row
    u0, u1 = p0[:, along], p1[:, along]
    s0 = _inward(lattice, p0[:, axis], axis, end)
    s1 = _inward(lattice, p1[:, axis], axis, end)
    s_lo, s_hi = -0.5, float(depth)
    if width == 0:
        du = u1 - u0
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = (at - u0) / du
        crosses = (du != 0) & (lam > 0) & (lam < 1)
        s_cross = s0 + lam * (s1 - s0)
        cut = crosses & (s_cross > s_lo) & (s_cross < s_hi)
    else:
        cut = _segments_meet_open_box(u0, s0, u1, s1, (lo, hi), (s_lo, s_hi))
    chosen = pairs[cut]
    bonds = [(tuple(int(c) for c in b[0]), tuple(int(c) for c in b[1])) for b in chosen]
    return tuple(sorted(bonds))


def _segments_meet_open_box(u0, s0, u1, s1, box_u, box_s) -> np.ndarray:
    """Whether each segment has a piece of positive length inside an open box (Liang-Barsky)."""
    t0 = np.zeros_like(u0)
    t1 = np.ones_like(u0)
    for p, q_lo, q_hi in (
        (u1 - u0, box_u[0] - u0, box_u[1] - u0),
        (s1 - s0, box_s[0] - s0, box_s[1] - s0),
    ):
        with np.errstate(divide="ignore", invalid="ignore"):
            a = q_lo / p
            b = q_hi / p
        enter = np.where(p > 0, a, np.where(p < 0, b, -np.inf))
        leave = np.where(p > 0, b, np.where(p < 0, a, np.inf))
        flat_out = (p == 0) & ~((q_lo < 0) & (q_hi > 0))
        t0 = np.maximum(t0, enter)
        t1 = np.minimum(t1, leave)
        t1 = np.where(flat_out, -np.inf, t1)
    return t1 > t0


# ------------------------------------------------------------ crack measures
def _ranks(lattice: Lattice, idx: np.ndarray) -> np.ndarray:
    return np.ravel_multi_index(tuple(np.asarray(idx, dtype=np.int64).T), lattice.shape)


def _broken_arrays(result: Any) -> tuple[np.ndarray, np.ndarray]:
    broken = np.asarray(result.broken, dtype=np.int64)
    steps = np.asarray(result.broken_step, dtype=np.int64)
    if broken.ndim != 3 or broken.shape[1] != 2 or steps.shape != broken.shape[:1]:
        raise CrackError(
            f"broken must be (m, 2, d) with broken_step (m,) (got {broken.shape}, {steps.shape})"
        )
    return broken, steps


class _UnionFind:
    """Union-find with path halving; ``count`` is the number of components."""

    def __init__(self, n: int) -> None:
        self.parent = list(range(n))
        self.count = n

    def find(self, a: int) -> int:
        p = self.parent
        while p[a] != a:
            p[a] = p[p[a]]
            a = p[a]
        return a

    def union(self, a: int, b: int) -> None:
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[ra] = rb
            self.count -= 1


def component_history(
    lattice: Lattice, broken: np.ndarray, broken_step: np.ndarray, t_final: int
) -> np.ndarray:
    """Number of components of the intact-bond graph after every step.

    Bonds only break, so the graph at step ``t`` is the final graph plus every
    bond that broke after ``t``; replaying the breaks backwards with a
    union-find gives all counts in ``O(m)``.

    Parameters
    ----------
    lattice : Lattice
    broken : (m, 2, d) int
        Index pairs of the broken bonds (defects included).
    broken_step : (m,) int
        Step each bond broke (0 for defects).
    t_final : int
        Last step of the run.

    Returns
    -------
    (t_final + 1,) int64
        ``counts[t]`` = components after step ``t`` (``t = 0`` includes the defects).
    """
    broken = np.asarray(broken, dtype=np.int64).reshape(-1, 2, lattice.dim)
    broken_step = np.asarray(broken_step, dtype=np.int64).reshape(-1)
    if broken_step.size and broken_step.max() > t_final:
        raise CrackError(f"a bond broke at step {broken_step.max()} > the final step {t_final}")
    pairs = bond_pairs(lattice)
    ra = _ranks(lattice, pairs[:, 0])
    rb = _ranks(lattice, pairs[:, 1])
    n = lattice.n_true
    key_all = np.minimum(ra, rb) * n + np.maximum(ra, rb)
    ba = _ranks(lattice, broken[:, 0]) if len(broken) else np.zeros(0, np.int64)
    bb = _ranks(lattice, broken[:, 1]) if len(broken) else np.zeros(0, np.int64)
    key_broken = np.minimum(ba, bb) * n + np.maximum(ba, bb)
    uniq, seen = np.unique(key_broken, return_counts=True)
    if np.any(seen > 1):
        twice = uniq[seen > 1][0]
        raise CrackError(
            f"bond {np.unravel_index(twice // n, lattice.shape)}-"
            f"{np.unravel_index(twice % n, lattice.shape)} is listed as broken twice"
        )
    if not np.all(np.isin(key_broken, key_all)):
        raise CrackError("a broken pair is not a bond of the interaction range")
    intact = ~np.isin(key_all, key_broken)
    uf = _UnionFind(n)
    for a, b in zip(ra[intact].tolist(), rb[intact].tolist(), strict=True):
        uf.union(a, b)
    counts = np.empty(t_final + 1, dtype=np.int64)
    order = np.argsort(-broken_step, kind="stable")
    j = 0
    for t in range(t_final, -1, -1):
        # the graph after step t: bonds broken at steps > t are still intact
        counts[t] = uf.count
        while j < len(order) and broken_step[order[j]] == t:
            uf.union(int(ba[order[j]]), int(bb[order[j]]))
            j += 1
    return counts


def split_step(lattice: Lattice, broken: np.ndarray, broken_step: np.ndarray) -> int | None:
    """First step after which the intact-bond graph has > 1 component, or ``None``."""
    broken_step = np.asarray(broken_step, dtype=np.int64).reshape(-1)
    t_final = int(broken_step.max()) if broken_step.size else 0
    counts = component_history(lattice, broken, broken_step, t_final)
    hit = np.flatnonzero(counts > 1)
    return int(hit[0]) if hit.size else None


def origin_side(lattice: Lattice, broken: np.ndarray, broken_step: np.ndarray) -> str:
    """The side closest to the earliest broken bonds (where the crack starts)."""
    broken = np.asarray(broken, dtype=np.int64).reshape(-1, 2, lattice.dim)
    if not len(broken):
        raise CrackError("no broken bond: the crack has no side of origin")
    first = broken[np.asarray(broken_step) == np.min(broken_step)]
    mid = first.mean(axis=1)
    best, dist = "bottom", np.inf
    for side, (axis, end) in SIDES.items():
        if axis >= lattice.dim:
            continue
        d = _inward(lattice, mid[:, axis], axis, end).min()
        if d < dist - 1e-12:
            best, dist = side, d
    return best


def crack_length(lattice: Lattice, broken: np.ndarray, side: str) -> tuple[float, np.ndarray]:
    """Crack length (units of ``a``) and tip (reference position) of a set of broken bonds.

    Parameters
    ----------
    lattice : Lattice
    broken : (m, 2, d) int
    side : str
        Edge of origin.

    Returns
    -------
    length : float
        ``max((k + q) / 2 . n_in) + 1/2`` over the broken bonds, 0 if none.
    tip : (d,) float64
        ``a`` times the mean midpoint of the deepest bonds (NaN if none).
    """
    broken = np.asarray(broken, dtype=np.int64).reshape(-1, 2, lattice.dim)
    axis, end = SIDES[side]
    if not len(broken):
        return 0.0, np.full(lattice.dim, np.nan)
    mid = broken.mean(axis=1)
    depth = _inward(lattice, mid[:, axis], axis, end) + 0.5
    deepest = depth >= depth.max() - 1e-12
    return float(depth.max()), lattice.spacing * mid[deepest].mean(axis=0)


@dataclass(frozen=True)
class CrackHistory:
    """Crack measures after every step ``0..t`` of a fracture run.

    Attributes
    ----------
    steps : (t + 1,) int64
    broken_count : (t + 1,) int64
        Broken bonds after each step, defects included.
    load_broken_count : (t + 1,) int64
        Bonds broken by the load (defects excluded).
    length : (t + 1,) float64
        Crack length from ``side``, units of ``a`` (module docstring).
    tip : (t + 1, d) float64
        Reference position of the crack tip (length units), NaN before any break.
    components : (t + 1,) int64
        Components of the intact-bond graph.
    split_step : int or None
        First step with more than one component.
    side : str
        Edge of origin of the crack.
    """

    steps: np.ndarray
    broken_count: np.ndarray
    load_broken_count: np.ndarray
    length: np.ndarray
    tip: np.ndarray
    components: np.ndarray
    split_step: int | None
    side: str

    @property
    def final_length(self) -> float:
        return float(self.length[-1])

    def growth_stopped(self) -> int | None:
        """Last step at which a bond broke (``None`` if only defects)."""
        inc = np.flatnonzero(np.diff(self.broken_count) > 0)
        return int(inc[-1] + 1) if inc.size else None


def crack_history(
    lattice: Lattice,
    result: Any,
    *,
    side: str | None = None,
    t_final: int | None = None,
) -> CrackHistory:
    """Crack measures over time from a fracture run.

    Parameters
    ----------
    lattice : Lattice
    result : Result-like
        Anything with ``broken`` ``(m, 2, d)``, ``broken_step`` ``(m,)`` and ``t``.
    side : str or None
        Edge of origin; ``None`` = the side closest to the earliest breaks
        (``"bottom"``, in 1D ``"left"``, when nothing broke).
    t_final : int or None
        Last step; default ``result.t``.

    Returns
    -------
    CrackHistory
    """
    broken, bstep = _broken_arrays(result)
    t = int(result.t if t_final is None else t_final)
    if side is None:
        fallback = "bottom" if lattice.dim >= 2 else "left"
        side = origin_side(lattice, broken, bstep) if len(broken) else fallback
    if side not in SIDES or SIDES[side][0] >= lattice.dim:
        raise CrackError(f"unknown side {side!r} for a {lattice.dim}D lattice")
    steps = np.arange(t + 1)
    count = np.searchsorted(np.sort(bstep), steps, side="right")
    is_defect = bstep == 0
    n_def = int(is_defect.sum())
    axis, end = SIDES[side]
    length = np.zeros(t + 1)
    tip = np.full((t + 1, lattice.dim), np.nan)
    if len(broken):
        mid = broken.mean(axis=1)
        depth = _inward(lattice, mid[:, axis], axis, end) + 0.5
        order = np.argsort(bstep, kind="stable")
        # running maximum of the depth over the breaks in time order
        cur, cur_tip = 0.0, np.full(lattice.dim, np.nan)
        j = 0
        for s in range(t + 1):
            changed = False
            while j < len(order) and bstep[order[j]] == s:
                changed = True
                j += 1
            if changed:
                sel = order[:j]
                dmax = depth[sel].max()
                deepest = sel[depth[sel] >= dmax - 1e-12]
                cur = float(dmax)
                cur_tip = lattice.spacing * mid[deepest].mean(axis=0)
            length[s] = cur
            tip[s] = cur_tip
    comps = component_history(lattice, broken, bstep, t)
    hit = np.flatnonzero(comps > 1)
    return CrackHistory(
        steps=steps,
        broken_count=count.astype(np.int64),
        load_broken_count=(count - n_def).astype(np.int64),
        length=length,
        tip=tip,
        components=comps,
        split_step=int(hit[0]) if hit.size else None,
        side=side,
    )


# --------------------------------------------------------------- the plateau
def leaders_stop(model: Model) -> int:
    """Time the last prescribed leader motion ends (0 with no moving leader)."""
    ends = [g.motion.end_time for g in model.leaders]
    finite = [e for e in ends if np.isfinite(e)]
    if len(finite) != len(ends):
        raise CrackError("a leader moves forever: the leaders never stop")
    return int(np.ceil(max(finite, default=0.0)))


@dataclass(frozen=True)
class Plateau:
    """The almost-steady interval before the abrupt opening (module docstring).

    Attributes
    ----------
    t_stop : int
        When the leaders stop.
    t_open : int or None
        Break step ending the longest break-free interval after ``t_stop``
        (``None`` if nothing breaks after ``t_stop``).
    duration : float
        ``t_open - t_stop`` (``inf`` if ``t_open`` is ``None``).
    quiet : float
        Length of that break-free interval.
    """

    t_stop: int
    t_open: int | None
    duration: float
    quiet: float


def plateau(broken_step: np.ndarray, t_stop: int, split_step: int | None = None) -> Plateau:
    """Locate the plateau and the abrupt opening in a break history.

    Parameters
    ----------
    broken_step : (m,) int
        Step at which each bond broke.
    t_stop : int
        When the leaders stop.
    split_step : int or None
        First step with more than one component; breaks after it are ignored.
    """
    s = np.unique(np.asarray(broken_step, dtype=np.int64))
    s = s[s > t_stop]
    if split_step is not None:
        s = s[s <= split_step]
    if not s.size:
        return Plateau(t_stop, None, np.inf, np.inf)
    gaps = np.diff(np.concatenate([[t_stop], s]))
    i = int(np.argmax(gaps))
    t_open = int(s[i])
    return Plateau(t_stop, t_open, float(t_open - t_stop), float(gaps[i]))
