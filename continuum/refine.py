"""Refinement to a tolerance and refinement studies: every FE number carries
its discretisation-error estimate.

The estimate is the difference to the next uniform refinement at the points
that matter (the lattice nodes of a comparison): ``max_i |u_L(X_i) -
u_{L+1}(X_i)| / U``.  For a method converging like ``h^p`` this is about
``(2^p - 1)`` times the error of the finer solution, so it bounds the error of
the returned (finer) solution from above once the asymptotic range is reached.

:func:`refine_pair` is the one refinement loop: given a solve per level it
returns the accepted finer solution, the coarser one, the level and the
estimate, either at a fixed level or by raising the level until a tolerance is
met, with a level cap and a memory guard checked before anything is solved.
:func:`solve_to_tolerance` is its short form for :class:`Solution` objects.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

from .budget import Estimate, check_budget
from .problem import ContinuumError
from .solution import Solution

__all__ = [
    "Refined",
    "refine_pair",
    "solve_to_tolerance",
    "refinement_study",
    "probe_difference",
    "check_tolerance",
    "TOLERANCE_FLOOR",
]

log = logging.getLogger(__name__)

#: smallest relative tolerance accepted: the probe values of two levels carry
#: round-off of a few ulps times the condition of the solve, so differences
#: below this are noise and a loop chasing them would refine until memory runs out
TOLERANCE_FLOOR = 1e-12

T = TypeVar("T")


def _distance(a: np.ndarray, b: np.ndarray, scale: float) -> float:
    """``max_i |a_i - b_i| / scale`` for ``(n, 2)`` arrays."""
    return float(np.max(np.linalg.norm(b - a, axis=1))) / scale


def probe_difference(a: Solution, b: Solution, probes: np.ndarray, scale: float) -> float:
    """``max_i |u_a(X_i) - u_b(X_i)| / scale`` over probe points ``(n, 2)``."""
    return _distance(a.evaluate(probes), b.evaluate(probes), scale)


@dataclass(frozen=True)
class Refined(Generic[T]):
    """Outcome of :func:`refine_pair`.

    Attributes
    ----------
    fine, coarse
        What the solve returned at ``level`` and ``level - 1``.
    level : int
        Level of ``fine``.
    error_estimate : float
        ``max |u_fine - u_coarse| / scale`` at the probes.
    converged : bool or None
        Whether the tolerance was met (``None`` at a fixed level).
    tolerance : float or None
        The tolerance asked for (``None`` at a fixed level).
    refine : int or None
        The fixed level asked for (the coarse one), or ``None``.
    history : tuple of (level, estimate)
        Every pair compared, finest level of each.
    """

    fine: T
    coarse: T
    level: int
    error_estimate: float
    converged: bool | None
    tolerance: float | None
    refine: int | None
    history: tuple[tuple[int, float], ...]


def check_tolerance(tolerance: float) -> float:
    """A relative FE tolerance, checked: refused below :data:`TOLERANCE_FLOOR`.

    Raises ``ContinuumError`` with key ``continuum.tolerance``.
    """
    tol = float(tolerance)
    if not (math.isfinite(tol) and tol > 0):
        raise ContinuumError(
            f"tolerance must be > 0 (got {tolerance!r})", key="continuum.tolerance"
        )
    if tol < TOLERANCE_FLOOR:
        raise ContinuumError(
            f"tolerance {tol:g} is below what double precision can resolve between two "
            f"refinement levels ({TOLERANCE_FLOOR:g} of U); ask for {TOLERANCE_FLOOR:g} or more",
            key="continuum.tolerance",
        )
    return tol


def refine_pair(
    solve: Callable[[int], T],
    *,
    scale: float,
    values: Callable[[T], np.ndarray],
    tolerance: float | None = None,
    level: int | None = None,
    min_level: int = 0,
    max_level: int = 7,
    size: Callable[[int], Estimate] | None = None,
    available: float | None = None,
    label: str = "FE",
) -> Refined[T]:
    """Solve on two nested levels: a fixed pair, or the first pair that meets a tolerance.

    Parameters
    ----------
    solve : callable
        ``solve(level) -> T`` on nested meshes (each level halves ``h``); ``T``
        is a :class:`Solution` or anything that carries its probe values.
    scale : float
        ``U``, the displacement scale (> 0).
    values : callable
        ``values(result) -> (n, 2)`` displacement at the probe points; called
        once per solved level.
    tolerance : float, optional
        Target of ``max |u_L - u_{L+1}| / scale``; at least :data:`TOLERANCE_FLOOR`.
    level : int, optional
        Fixed coarse level instead of a tolerance: ``level`` and ``level + 1``
        are solved.  Give exactly one of ``tolerance`` and ``level``.
    min_level : int
        Coarsest level of the tolerance loop.
    max_level : int
        Finest level the tolerance loop may solve (the cap).
    size : callable, optional
        ``size(level) -> Estimate`` of one solve; every level to be solved is
        checked against the available memory before the first solve.  A fixed
        level beyond it is refused (key ``continuum.refine``); in the tolerance
        loop the cap is lowered to the finest level that fits.
    available : float, optional
        Bytes available (default: what the machine reports).
    label : str
        Name of the solve in messages.

    Returns
    -------
    Refined
        If the cap is reached before the tolerance, the finest pair, with
        ``converged=False`` and a warning.
    """
    if not (scale > 0 and math.isfinite(scale)):
        raise ContinuumError(f"scale must be > 0 (got {scale!r})")
    if (tolerance is None) == (level is None):
        raise ContinuumError("give either a tolerance or a fixed refinement level, not both")
    if level is not None:
        if int(level) != level or level < 0:
            raise ContinuumError(
                f"refine must be an integer >= 0 (got {level!r})", key="continuum.refine"
            )
        lvl = int(level)
        if size is not None:
            check_budget(
                size(lvl + 1),
                what=f"{label} at mesh level {lvl + 1} (refine = {lvl} solves {lvl} and {lvl + 1})",
                key="continuum.refine",
                available=available,
            )
        coarse, fine = solve(lvl), solve(lvl + 1)
        est = _distance(values(coarse), values(fine), scale)
        return Refined(fine, coarse, lvl + 1, est, None, None, lvl, ((lvl + 1, est),))

    tol = check_tolerance(tolerance)
    if max_level <= min_level:
        raise ContinuumError(f"max_level ({max_level}) must exceed min_level ({min_level})")
    cap = int(max_level)
    if size is not None:
        cap = _affordable(size, min_level, cap, available, label)
    lvl = int(min_level)
    coarse = solve(lvl)
    coarse_v = values(coarse)
    history = []
    while True:
        fine = solve(lvl + 1)
        fine_v = values(fine)
        est = _distance(coarse_v, fine_v, scale)
        history.append((lvl + 1, est))
        log.info("%s level %d: estimate %.3e", label, lvl + 1, est)
        if est <= tol or lvl + 1 >= cap:
            break
        lvl += 1
        coarse, coarse_v = fine, fine_v
    converged = est <= tol
    if not converged:
        why = "max level" if cap == max_level else "finest level the memory allows"
        warnings.warn(
            f"{label}: FE error estimate {est:.3g} U at level {lvl + 1} is above the "
            f"tolerance {tol:g}: not reached by level {cap} ({why} {cap} reached)",
            UserWarning,
            stacklevel=3,
        )
    return Refined(fine, coarse, lvl + 1, est, converged, tol, None, tuple(history))


def _affordable(
    size: Callable[[int], Estimate], min_level: int, cap: int, available: float | None, label: str
) -> int:
    """The finest level up to ``cap`` whose solve fits in memory (at least ``min_level + 1``)."""
    top = min_level + 1
    check_budget(
        size(top),
        what=f"{label} at mesh level {top}, the coarsest pair the tolerance loop solves",
        key="continuum.tolerance",
        available=available,
    )
    for lvl in range(top + 1, cap + 1):
        try:
            check_budget(size(lvl), what=label, available=available)
        except ContinuumError:
            log.info("%s: level %d would not fit in memory; capping at %d", label, lvl, lvl - 1)
            return lvl - 1
    return cap


def solve_to_tolerance(
    solve: Callable[[int], Solution],
    probes: np.ndarray,
    *,
    tolerance: float,
    scale: float,
    max_level: int = 7,
    min_level: int = 0,
    size: Callable[[int], Estimate] | None = None,
) -> Solution:
    """Refine until two consecutive levels agree at the probes.

    Parameters
    ----------
    solve : callable
        ``solve(level) -> Solution`` on nested meshes (each level halves ``h``).
    probes : (n, 2) float64
        Points where the displacement is wanted.
    tolerance : float
        Target of ``max |u_L - u_{L+1}| / scale`` at the probes.
    scale : float
        ``U``, the displacement scale (> 0).
    max_level : int
        Finest level tried.
    min_level : int
        Coarsest level.
    size : callable, optional
        ``size(level) -> Estimate``, the memory guard of :func:`refine_pair`.

    Returns
    -------
    Solution
        The finer solution of the first pair that meets the tolerance, with
        ``error_estimate`` = their difference (relative to ``scale``) and
        ``info["refinement"]`` the history ``[(level, ndofs, estimate), ...]``
        and ``level`` the level it was solved at.
        If ``max_level`` is reached first, the finest solution with its
        estimate, and a warning.
    """
    probes = np.asarray(probes, dtype=float)
    ndofs: dict[int, int] = {}

    def counted(level: int) -> Solution:
        sol = solve(level)
        ndofs[level] = sol.ndofs
        return sol

    out = refine_pair(
        counted,
        scale=scale,
        values=lambda sol: sol.evaluate(probes),
        tolerance=tolerance,
        min_level=min_level,
        max_level=max_level,
        size=size,
    )
    info = dict(out.fine.info)
    info["refinement"] = [(lv, ndofs[lv], est) for lv, est in out.history]
    return dataclasses.replace(
        out.fine, error_estimate=out.error_estimate, info=info, level=out.level
    )


def refinement_study(
    solve: Callable[[int], Solution],
    probes: np.ndarray,
    levels: Sequence[int],
    *,
    scale: float,
    repeat: int = 1,
) -> dict:
    """Errors, observed rates and timings over a refinement sequence.

    Parameters
    ----------
    solve : callable
        ``solve(level) -> Solution``.
    probes : (n, 2) float64
    levels : sequence of int
        Increasing levels (each halves ``h``), at least 3 for Richardson.
    scale : float
        ``U``.
    repeat : int
        Solves per level; the timings are medians.

    Returns
    -------
    dict
        ``levels``, ``ndofs``, ``energy``, ``seconds`` (median total),
        ``timings`` (median per phase), ``error_finest`` (max probe error vs the
        finest level, / scale; last entry 0), ``error_richardson`` (vs the
        Richardson extrapolation of the three finest levels), ``rate``
        (observed order from the estimated ratio of the three finest levels),
        ``rates_finest`` / ``rates_richardson`` (log2 of consecutive error
        ratios), ``estimate`` (difference to the next level), ``solver``.
    """
    levels = list(levels)
    if len(levels) < 2 or any(b <= a for a, b in zip(levels[:-1], levels[1:], strict=True)):
        raise ContinuumError(f"levels must increase and hold at least two entries ({levels})")
    probes = np.asarray(probes, dtype=float)
    sols, values, times, phases = [], [], [], []
    for level in levels:
        runs = []
        for _ in range(max(1, repeat)):
            t0 = time.perf_counter()
            sol = solve(level)
            runs.append((time.perf_counter() - t0, sol))
        k = int(np.argsort([r[0] for r in runs])[len(runs) // 2])
        times.append(runs[k][0])
        sol = runs[k][1]
        phases.append(
            {
                key: float(np.median([r[1].timings.get(key, 0.0) for r in runs]))
                for key in ("mesh", "basis", "assembly", "solve")
            }
        )
        sols.append(sol)
        values.append(sol.evaluate(probes))

    def err(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.max(np.hypot(*(a - b).T))) / scale

    finest = values[-1]
    error_finest = [err(v, finest) for v in values]
    estimate = [err(values[i], values[i + 1]) for i in range(len(values) - 1)] + [None]
    rate = None
    error_rich = None
    if len(values) >= 3:
        d1 = err(values[-2], values[-3])
        d2 = err(values[-1], values[-2])
        if d2 > 0 and d1 > d2:
            rate = math.log2(d1 / d2)
            extrapolated = values[-1] + (values[-1] - values[-2]) / (2**rate - 1)
            error_rich = [err(v, extrapolated) for v in values]

    def rates(e: list[float] | None) -> list[float | None] | None:
        if e is None:
            return None
        out: list[float | None] = []
        for a, b in zip(e[:-1], e[1:], strict=True):
            out.append(math.log2(a / b) if a > 0 and b > 0 else None)
        return out

    return {
        "levels": levels,
        "ndofs": [s.ndofs for s in sols],
        "energy": [s.energy for s in sols],
        "seconds": times,
        "timings": phases,
        "error_finest": error_finest,
        "error_richardson": error_rich,
        "rate": rate,
        "rates_finest": rates(error_finest[:-1]),
        "rates_richardson": rates(error_rich),
        "estimate": estimate,
        "solver": [s.info.get("solver") for s in sols],
    }
