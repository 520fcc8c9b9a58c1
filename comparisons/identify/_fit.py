"""Fit continuum parameters to a lattice: coarse grid, local bounded least squares, profiles.

:func:`identify` minimises ``rms / U`` of ``u_D - u_C`` over the fitted
parameters in four steps:

1. **Grid.** A coarse tensor grid over each parameter's range (:data:`GRID`
   points per parameter) on a cheap mesh (:data:`GRID_LEVEL`), to find the
   basin of the best fit whatever the start.
2. **Mesh.** At the grid's best point, the mesh level is raised until the FE
   error estimate (max node difference to the next level, over ``U``) is at
   most the tolerance: the scene's ``tolerance``, tightened to ``0.1 rms`` of
   the grid's best when that is smaller, so FE error cannot decide the fit.
3. **Local.** Bounded least squares (``scipy.optimize.least_squares``,
   dogbox, which steps onto an active bound instead of creeping towards it,
   forward-difference Jacobian) from the grid's best point, first on each
   coarser mesh level in turn and then on the chosen one, each fit starting
   from the coarser optimum: far from the optimum the cheap meshes do the
   walking, the fine mesh only the last steps. If the optimum's own rms asks
   for a finer mesh still, the fit is repeated there from that optimum.
4. **Profiles.** For each fitted parameter, ``rms`` at values stepped away from
   the optimum on both sides, the other fitted parameters re-optimised at each
   value, until the profile exceeds ``1.01 rms`` or the bound is reached. The
   connected interval where the profile stays at or below ``1.01 rms`` gives
   the uncertainty ``(hi - lo) / 2``, or ``None`` with ``at_bound`` when the
   interval reaches a bound.

The identifiability notes say when a parameter is flat (its interval spans the
whole range), when the optimum sits at a bound (no interior optimum), and when
two fitted parameters are degenerate (their re-optimised profiles are flat
although each alone is not, i.e. one compensates the other).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from ._objective import Objective

__all__ = ["GRID", "GRID_LEVEL", "Identification", "fit", "poisson_2d", "describe"]

#: grid points per fitted parameter (tensor grid)
GRID = {1: 9, 2: 4}
#: mesh level of the grid search (coarse: only the basin matters there)
GRID_LEVEL = 0
#: the profile interval's threshold, relative to the best rms
PROFILE_FACTOR = 1.01
#: highest mesh level the tolerance may ask for
MAX_LEVEL = 4
#: steps of a profile on each side before giving up on reaching the threshold
PROFILE_STEPS = 6
#: the coarsest mesh level
MIN_LEVEL = 0
#: forward-difference step of the local fit's Jacobian, relative to the value
#: (at least a tenth of the parameter's range times this)
DIFF_STEP = 1e-3


@dataclass
class Identification:
    """Outcome of :func:`fit` (see :mod:`comparisons.identify` for the JSON document)."""

    model: str
    fit: tuple[str, ...]
    parameters: dict[str, float]
    rms: float
    max: float
    rms_default: float
    defaults: dict[str, float]
    level: int
    tolerance: float
    error_estimate: float
    uncertainty: dict[str, float | None]
    interval: dict[str, tuple[float, float]]
    at_bound: dict[str, bool]
    profiles: dict[str, list[tuple[float, float]]]
    notes: list[str] = field(default_factory=list)
    grid: list[tuple[tuple[float, ...], float]] = field(default_factory=list)
    evaluations: int = 0
    seconds: float = 0.0
    poisson_2d: float | None = None


def _grid_axes(bounds: list[tuple[float, float]]) -> list[np.ndarray]:
    """Cell-centred grids: ``n`` points inside each range, none on a bound."""
    n = GRID.get(len(bounds), 4)
    axes = []
    for lo, hi in bounds:
        axes.append(lo + (hi - lo) * (np.arange(n) + 0.5) / n)
    return axes


def _level_for(obj: Objective, x: tuple[float, ...], tol: float, start: int) -> tuple[int, float]:
    level = start
    while True:
        est = obj.estimate(x, level)
        if est <= tol or level >= MAX_LEVEL:
            if est > tol:
                warnings.warn(
                    f"{obj.model}: FE error estimate {est:.3g} U at level {level} is above "
                    f"the identification tolerance {tol:.3g}",
                    UserWarning,
                    stacklevel=3,
                )
            return level, est
        level += 1


def _local(obj: Objective, x0, bounds, level: int, free: list[int], fixed: dict[int, float]):
    """Least squares over the ``free`` indices, the others held at ``fixed``."""
    from scipy.optimize import least_squares

    n = len(obj.params)

    def full(z):
        x = np.empty(n)
        for i, v in fixed.items():
            x[i] = v
        x[free] = z
        return x

    lo = np.array([bounds[i][0] for i in free])
    hi = np.array([bounds[i][1] for i in free])
    z0 = np.clip(np.array([x0[i] for i in free], dtype=float), lo, hi)
    seen: dict[tuple[float, ...], np.ndarray] = {}

    def residual(z):
        key = tuple(float(v) for v in z)
        if key not in seen:
            seen[key] = obj.residual(tuple(full(z)), level)
        return seen[key]

    def jacobian(z):
        # forward differences with a step relative to the value, but never below a
        # fraction of the range (a value at a bound of 0 still gets a finite step),
        # taken backwards where a forward step would leave the range
        r0 = residual(z)
        cols = []
        for k in range(len(z)):
            h = DIFF_STEP * max(abs(z[k]), 0.1 * (hi[k] - lo[k]))
            h = -h if z[k] + h > hi[k] else h
            zk = np.array(z, dtype=float)
            zk[k] += h
            cols.append((residual(zk) - r0) / h)
        return np.stack(cols, axis=1)

    sol = least_squares(
        residual,
        z0,
        jac=jacobian,
        bounds=(lo, hi),
        method="dogbox",  # lands on an active bound instead of approaching it geometrically
        x_scale=np.maximum(hi - lo, 1e-3) / 10.0,
        xtol=1e-4,
        ftol=1e-8,
        gtol=1e-10,
        max_nfev=40,
    )
    x = full(sol.x)
    return tuple(float(v) for v in x), float(np.linalg.norm(sol.fun))


def _polish(obj, start, fallback, bounds, level: int):
    """Least squares over every parameter on ``level`` from ``start``.

    Returns ``(x, rms)``: the local optimum, or ``start`` or ``fallback`` (the
    grid's best) when the local step ended above it.
    """
    best, rms = _local(obj, start, bounds, level, list(range(len(obj.params))), {})
    for x in (start, fallback):
        r = obj.rms(x, level)
        if r < rms:
            best, rms = tuple(float(v) for v in x), r
    return best, rms


def _profile(obj, best, rms, bounds, level, i):
    """Re-optimised profile of parameter ``i`` stepped away from the optimum on both sides."""
    lo_b, hi_b = bounds[i]
    span = hi_b - lo_b
    points = [(best[i], rms)]
    ends = {}
    others = [j for j in range(len(best)) if j != i]
    for direction in (-1.0, 1.0):
        step = span / 40.0
        x_prev, x_back = best, None
        value = best[i]
        reached = False
        for _ in range(PROFILE_STEPS):
            value = value + direction * step
            if value <= lo_b or value >= hi_b:
                value = lo_b if direction < 0 else hi_b
            if others:
                x, r = _local(obj, _predicted(x_prev, x_back, i, value, bounds), bounds, level,
                              others, {i: value})  # fmt: skip
                x_back = x_prev
            else:
                x = tuple(value if j == i else best[j] for j in range(len(best)))
                r = obj.rms(x, level)
            points.append((value, r))
            x_prev = x
            if r > PROFILE_FACTOR * rms:
                reached = True
                break
            if value in (lo_b, hi_b):
                break
            step *= 2.0
        ends[direction] = (value, reached)
    points.sort()
    return points, ends


def _predicted(x_prev, x_back, i, value, bounds):
    """Start of a profile point's re-optimisation: the others extrapolated linearly.

    Along a profile the re-optimised parameters move smoothly with the stepped
    one (``i``), so the line through the last two profile points predicts them
    at the next ``value``; with one point known, its values are the start.
    """
    if x_back is None or x_prev[i] == x_back[i]:
        return x_prev
    t = (value - x_prev[i]) / (x_prev[i] - x_back[i])
    return tuple(
        value if j == i else float(np.clip(p + t * (p - b), *bounds[j]))
        for j, (p, b) in enumerate(zip(x_prev, x_back, strict=True))
    )


def _crossing(xa, ya, xb, yb, opt, thr):
    """Where the profile crosses ``thr`` between ``(xa, ya <= thr)`` and ``(xb, yb > thr)``.

    ``rms^2`` is interpolated linearly in ``(x - opt)^2``: exact for the
    quadratic bowl ``rms^2 = r0^2 + c (x - opt)^2`` of a smooth least-squares
    optimum, so a coarse profile still gives an accurate interval.
    """
    ta, tb = (xa - opt) ** 2, (xb - opt) ** 2
    sa, sb = ya * ya, yb * yb
    if tb <= ta or sb <= sa:
        return xa
    t = ta + (tb - ta) * (thr * thr - sa) / (sb - sa)
    return opt + np.sign(xb - opt) * np.sqrt(max(t, 0.0))


def _interval(points, rms, opt):
    """Connected interval around ``opt`` where the profile stays <= 1.01 rms."""
    xs = np.array([p[0] for p in points])
    ys = np.array([p[1] for p in points])
    thr = PROFILE_FACTOR * rms
    k = int(np.argmin(np.abs(xs - opt)))
    lo = hi = xs[k]
    lo_open = hi_open = True
    for j in range(k - 1, -1, -1):
        if ys[j] > thr:
            lo = _crossing(xs[j + 1], ys[j + 1], xs[j], ys[j], opt, thr)
            lo_open = False
            break
        lo = xs[j]
    for j in range(k + 1, len(xs)):
        if ys[j] > thr:
            hi = _crossing(xs[j - 1], ys[j - 1], xs[j], ys[j], opt, thr)
            hi_open = False
            break
        hi = xs[j]
    return float(lo), float(hi), lo_open, hi_open


def fit(
    obj: Objective, *, tolerance: float | None = None, level: int | None = None
) -> Identification:
    """Identify ``obj.params`` (see the module docstring for the four steps).

    ``level`` fixes the mesh level of the fit instead of choosing it from the
    tolerance (verification against a field computed on a finer mesh); the grid
    and the first part of the local walk still use the coarser levels.
    """
    t0 = time.perf_counter()
    params = obj.params
    bounds = [obj.bounds(p) for p in params]
    defaults = obj.defaults()

    # 1. grid
    axes = _grid_axes(bounds)
    grid = []
    for x in np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(params)):
        xt = tuple(float(v) for v in x)
        grid.append((xt, obj.rms(xt, GRID_LEVEL)))
    x_grid, r_grid = min(grid, key=lambda g: g[1])

    # 2. mesh level for the tolerance
    scene_tol = obj.spec.tolerance if obj.spec.tolerance is not None else 1e-3
    tol = float(min(scene_tol if tolerance is None else tolerance, 0.1 * r_grid))
    fixed = level is not None
    if not fixed:
        level, _ = _level_for(obj, x_grid, tol, start=max(MIN_LEVEL, GRID_LEVEL))

    # 3. local least squares, climbing the mesh levels from the grid's: each coarser
    # optimum is the start of the next finer fit, so the costly levels take few steps
    every = list(range(len(params)))
    start = x_grid
    for coarse in range(GRID_LEVEL, level):
        start, _ = _local(obj, start, bounds, coarse, every, {})
    best, rms = _polish(obj, start, x_grid, bounds, level)
    if fixed:
        est = obj.estimate(best, level)
    else:  # the optimum's own rms may ask for a finer mesh than the grid's did
        tol = float(min(tol, 0.1 * rms))
        finer, est = _level_for(obj, best, tol, start=level)
        if finer > level:  # re-fit on that mesh, from the coarser optimum
            level = finer
            best, rms = _polish(obj, best, best, bounds, level)  # est: at the coarser optimum

    # 4. profiles and intervals
    profiles, uncertainty, interval, at_bound, notes = {}, {}, {}, {}, []
    flat = {}
    for i, p in enumerate(params):
        pts, _ends = _profile(obj, best, rms, bounds, level, i)
        lo, hi, lo_open, hi_open = _interval(pts, rms, best[i])
        profiles[p.name] = [(float(v), float(r)) for v, r in pts]
        interval[p.name] = (lo, hi)
        lo_hit = lo_open and lo <= bounds[i][0] + 1e-12
        touches = lo_hit or (hi_open and hi >= bounds[i][1] - 1e-12)
        at_bound[p.name] = bool(touches)
        uncertainty[p.name] = None if touches else (hi - lo) / 2.0
        flat[p.name] = lo <= bounds[i][0] + 1e-12 and hi >= bounds[i][1] - 1e-12
        if flat[p.name]:
            notes.append(
                f"{p.name} is not identifiable: rms stays within 1% of its best over the whole "
                f"range [{bounds[i][0]:g}, {bounds[i][1]:g}]"
            )
        elif min(abs(best[i] - bounds[i][0]), abs(best[i] - bounds[i][1])) < 1e-3 * (
            bounds[i][1] - bounds[i][0]
        ):
            notes.append(
                f"the best {p.name} ({best[i]:.4g}) sits at its bound: no interior optimum"
            )
    if len(params) == 2:
        for i, p in enumerate(params):
            if not flat[p.name]:
                continue
            held = [
                obj.rms(tuple(v if j == i else best[j] for j in range(2)), level) for v in bounds[i]
            ]
            if max(held) > PROFILE_FACTOR * rms:
                other = params[1 - i].name
                notes.append(
                    f"{p.name} and {other} are degenerate: {p.name} alone moves rms "
                    f"(to {max(held):.3g} at its bound), but re-optimising {other} cancels it"
                )
    out_max = obj.max_error(best, level)
    rms_default = obj.rms(defaults, level)
    ident = Identification(
        model=obj.model,
        fit=tuple(p.name for p in params),
        parameters={p.name: float(v) for p, v in zip(params, best, strict=True)},
        rms=float(rms),
        max=float(out_max),
        rms_default=float(rms_default),
        defaults={p.name: float(v) for p, v in zip(params, defaults, strict=True)},
        level=int(level),
        tolerance=float(tol),
        error_estimate=float(est),
        uncertainty=uncertainty,
        interval=interval,
        at_bound=at_bound,
        profiles=profiles,
        notes=notes,
        grid=[(x, float(r)) for x, r in grid],
        evaluations=int(obj.evaluations),
        seconds=time.perf_counter() - t0,
    )
    if "poisson" in ident.parameters:
        ident.poisson_2d = poisson_2d(ident.parameters["poisson"], obj.spec.plane)
    return ident


def poisson_2d(nu: float, plane: str) -> float:
    """The in-plane ratio ``lambda / (lambda + 2 mu)`` of a Poisson ratio in plane strain/stress."""
    return nu / (1.0 - nu) if plane == "strain" else nu


def describe(ident: Identification) -> list[str]:
    """Lines for a terminal: the fitted values with intervals, rms against the default, notes."""
    ratio = f" ({ident.rms / ident.rms_default:.2f} x)" if ident.rms_default > 0 else ""
    lines = [
        f"{ident.model}: rms/U {ident.rms:.4g} (max {ident.max:.4g}) at "
        + ", ".join(f"{k} = {v:.4g}" for k, v in ident.parameters.items())
        + f"; at the scene's values {ident.rms_default:.4g}{ratio}"
    ]
    for name, u in ident.uncertainty.items():
        lo, hi = ident.interval[name]
        lines.append(
            f"  {name}: [{lo:.4g}, {hi:.4g}]"
            + (f", +/- {u:.3g}" if u is not None else ", reaches its bound")
        )
    if ident.poisson_2d is not None:
        lines.append(f"  2D (in-plane) Poisson ratio {ident.poisson_2d:.4g}")
    lines += [f"  note: {n}" for n in ident.notes]
    lines.append(
        f"  FE level {ident.level} (estimate {ident.error_estimate:.2g} U, tolerance "
        f"{ident.tolerance:.2g}), {ident.evaluations} evaluations, {ident.seconds:.1f} s"
    )
    return lines
