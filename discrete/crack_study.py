"""Crack studies that run the model: the critical threshold, the plateau study, the growth law.

* :func:`critical_threshold` -- bisection on ``s_f`` between a stable and a
  splitting outcome;
* :func:`plateau_study` / :func:`fit_growth` -- how the almost-steady state
  before the abrupt opening (paper, Fig 18) grows as ``s_f`` approaches its
  critical value.

The crack measures they use (:func:`discrete.crack.crack_history`,
:func:`discrete.crack.plateau`, ...) are in :mod:`discrete.crack`.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .crack import CrackError, leaders_stop, plateau, split_step
from .model import Model

__all__ = [
    "CriticalSearch",
    "critical_threshold",
    "GrowthFit",
    "fit_growth",
    "PlateauStudy",
    "plateau_study",
]

logger = logging.getLogger(__name__)


# ------------------------------------------------------ critical threshold
def _with_threshold(model: Model, threshold: float) -> Model:
    if model.fracture is None:
        raise CrackError("the model has no [fracture]: there is no threshold to search")
    return dataclasses.replace(
        model, fracture=dataclasses.replace(model.fracture, threshold=float(threshold))
    )


def _run_fixed(model: Model, steps: int) -> Any:
    from . import simulate  # the package exports it; imported late to stay cycle-free

    return simulate(model, steps=int(steps), record=("final",))


@dataclass(frozen=True)
class CriticalSearch:
    """Result of :func:`critical_threshold`.

    Attributes
    ----------
    threshold : float
        Midpoint of the final bracket, the critical ``s_c``.
    stable, splitting : float
        Final bracket: ``s_f`` values whose runs stay whole / split within ``steps``.
    steps : int
        Length of every run (the outcome is "split within this many steps").
    evaluations : tuple of (s_f, split, split_step)
        Every run in the order made.
    """

    threshold: float
    stable: float
    splitting: float
    steps: int
    evaluations: tuple[tuple[float, bool, int | None], ...]

    @property
    def width(self) -> float:
        return abs(self.stable - self.splitting)


def critical_threshold(
    model: Model,
    *,
    stable: float,
    splitting: float,
    steps: int,
    tol: float = 1e-4,
    max_evaluations: int = 60,
) -> CriticalSearch:
    """Bisection on ``s_f`` between a stable and a splitting outcome.

    Each evaluation is one run of exactly ``steps`` steps of ``model`` with the
    threshold replaced; the outcome is whether the intact-bond graph has more
    than one component at the end (``Result.split``). Both end points are
    checked first.

    Parameters
    ----------
    model : Model
        A model with a ``fracture``; its threshold is replaced.
    stable, splitting : float
        Thresholds believed to give a body that stays whole / splits.
    steps : int
        Steps per run.
    tol : float
        Stop when the bracket is at most this wide.
    max_evaluations : int

    Returns
    -------
    CriticalSearch
    """
    if not (tol > 0):
        raise CrackError(f"tol must be > 0 (got {tol!r})")
    evals: list[tuple[float, bool, int | None]] = []

    def outcome(s: float) -> bool:
        m = _with_threshold(model, s)
        r = _run_fixed(m, steps)
        split = bool(r.split)
        first = split_step(m.lattice, r.broken, r.broken_step) if split else None
        evals.append((float(s), split, first))
        logger.debug("s_f = %.10g: split=%s (step %s)", s, split, first)
        return split

    if outcome(stable):
        raise CrackError(f"s_f = {stable} was given as stable but the body splits in {steps} steps")
    if not outcome(splitting):
        raise CrackError(
            f"s_f = {splitting} was given as splitting but the body stays whole in {steps} steps"
        )
    a, b = float(stable), float(splitting)
    while abs(a - b) > tol:
        if len(evals) >= max_evaluations:
            raise CrackError(
                f"no convergence to {tol} in {max_evaluations} runs (bracket {a}, {b})"
            )
        mid = 0.5 * (a + b)
        if mid in (a, b):
            break
        if outcome(mid):
            b = mid
        else:
            a = mid
    return CriticalSearch(0.5 * (a + b), a, b, int(steps), tuple(evals))


# ------------------------------------------------------------ growth laws
@dataclass(frozen=True)
class GrowthFit:
    """Fits of the plateau duration ``P`` against the distance ``delta = |s_c - s_f|``.

    ``power``: ``P = A delta^(-g)``, parameters ``(A, g)``; ``logarithmic``:
    ``P = c + b log(1/delta)``, parameters ``(c, b)``. ``rms`` is the root mean
    square of the relative residual ``(P_fit - P) / P`` of each law; ``best`` is
    the law with the smaller one.
    """

    power: tuple[float, float]
    logarithmic: tuple[float, float]
    rms_power: float
    rms_logarithmic: float

    @property
    def best(self) -> str:
        return "power" if self.rms_power < self.rms_logarithmic else "logarithmic"

    def predict(self, delta: np.ndarray, law: str | None = None) -> np.ndarray:
        d = np.asarray(delta, dtype=float)
        law = law or self.best
        if law == "power":
            A, g = self.power
            return A * d ** (-g)
        c, b = self.logarithmic
        return c + b * np.log(1 / d)


def fit_growth(delta: Sequence[float], duration: Sequence[float]) -> GrowthFit:
    """Fit a power law and a logarithmic law to plateau durations.

    Parameters
    ----------
    delta : (n,) float
        Distances ``|s_c - s_f|`` (> 0), at least 3.
    duration : (n,) float
        Plateau durations (steps, > 0, finite).
    """
    d = np.asarray(delta, dtype=float)
    p = np.asarray(duration, dtype=float)
    ok = np.isfinite(p) & (p > 0) & (d > 0)
    d, p = d[ok], p[ok]
    if d.size < 3:
        raise CrackError(f"need at least 3 finite plateau durations to fit (got {d.size})")
    x = np.log(1 / d)
    g, logA = np.polyfit(x, np.log(p), 1)
    b, c = np.polyfit(x, p, 1)
    pw = np.exp(logA) * d ** (-g)
    lg = c + b * x
    return GrowthFit(
        power=(float(np.exp(logA)), float(g)),
        logarithmic=(float(c), float(b)),
        rms_power=float(np.sqrt(np.mean(((pw - p) / p) ** 2))),
        rms_logarithmic=float(np.sqrt(np.mean(((lg - p) / p) ** 2))),
    )


@dataclass(frozen=True)
class PlateauStudy:
    """Plateau duration as ``s_f`` approaches the critical value (paper, Fig 18).

    Attributes
    ----------
    critical : float
        ``s_c`` the distances are measured from.
    delta : (n,) float64
        ``|s_c - s_f|`` of each run.
    thresholds : (n,) float64
    t_open : (n,) float64
        Step of the abrupt opening (NaN if none within the run).
    duration : (n,) float64
        Plateau duration ``t_open - t_stop`` (inf if no opening).
    split_step : (n,) float64
        First split step (NaN if the body stayed whole).
    t_stop : int
    fit : GrowthFit or None
        Fit of ``duration``; ``None`` if fewer than 3 runs opened.
    fit_split : GrowthFit or None
        Fit of ``split_step - t_stop`` (the time to the split, a second reading
        of the same waiting time); ``None`` if fewer than 3 runs split.
    """

    critical: float
    delta: np.ndarray
    thresholds: np.ndarray
    t_open: np.ndarray
    duration: np.ndarray
    split_step: np.ndarray
    t_stop: int
    fit: GrowthFit | None
    fit_split: GrowthFit | None = None


def plateau_study(
    model: Model,
    critical: float,
    delta: Sequence[float],
    *,
    steps: int,
    direction: float = -1.0,
) -> PlateauStudy:
    """Run ``s_f = s_c + direction * delta`` and measure the plateau of each run.

    Parameters
    ----------
    model : Model
    critical : float
        The critical threshold (e.g. :attr:`CriticalSearch.threshold`).
    delta : (n,) float
        Distances from it (> 0).
    steps : int
        Steps per run (long enough for the opening to happen).
    direction : float
        -1: approach from below (the splitting side when lower thresholds
        split), +1 from above.
    """
    t_stop = leaders_stop(model)
    d = np.asarray(delta, dtype=float)
    if np.any(d <= 0):
        raise CrackError("every delta must be > 0")
    s_vals = critical + np.sign(direction) * d
    t_open = np.full(d.size, np.nan)
    dur = np.full(d.size, np.inf)
    split = np.full(d.size, np.nan)
    for i, s in enumerate(s_vals):
        m = _with_threshold(model, float(s))
        r = _run_fixed(m, steps)
        first = split_step(m.lattice, r.broken, r.broken_step) if r.split else None
        p = plateau(r.broken_step, t_stop, first)
        if p.t_open is not None:
            t_open[i], dur[i] = p.t_open, p.duration
        if first is not None:
            split[i] = first
        logger.info("s_f = %.12g: opening %s, split %s", s, p.t_open, first)
    fin = np.isfinite(dur)
    fit = fit_growth(d[fin], dur[fin]) if fin.sum() >= 3 else None
    wait = split - t_stop
    ok = np.isfinite(wait) & (wait > 0)
    fit_split = fit_growth(d[ok], wait[ok]) if ok.sum() >= 3 else None
    return PlateauStudy(float(critical), d, s_vals, t_open, dur, split, t_stop, fit, fit_split)
