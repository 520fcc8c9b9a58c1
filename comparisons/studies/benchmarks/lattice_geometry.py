"""The lattice-size benchmark's second geometry: the corner blocks' rigid edge, identified.

The fixed geometry of :mod:`.lattice_size` makes each corner block a rigid
square whose edge lies on the cell faces, half a step beyond the last leader
node. Here the same corners are a scene (an ``L x L`` lattice, unit spacing,
the ``b x b`` corner leaders pulled by ``+-U L`` and held, direct equilibrium,
``[continuum]`` homogenized on the cells domain), so the toolkit's own mapping
applies: every leader is a rigid patch of half-width ``patch a`` that reaches
the domain edges its node faces, and ``offset`` moves the whole boundary
outwards by ``offset a``. At ``patch = 0.5, offset = 0`` the union of the
patches is exactly the fixed geometry.

For each range ``r`` and each fitted set (``patch``; ``patch`` and
``offset``), :func:`comparisons.identify.identify` fits the geometry to the
lattice at the sizes in ``identify`` (the expensive part: dozens of FE solves
per size). At the remaining sizes the geometry is carried over from those
fits: each value ``v(L)`` is fitted by ``v_inf + c / L`` over the identified
sizes (least squares; with one size, ``c = 0``) and evaluated at the new
``L``. Both the fitted and the carried rows record ``rms / U`` at that
geometry and at the fixed one, on the same mesh, whose level is either given
(``level``: one level for every size, the affordable choice for large ``L``)
or raised until the FE estimate is at most ``0.1 rms`` (or the given
tolerance if smaller), and ``rms`` once more on the next level, which shows
how much the mesh still moves the error.
The observed rate is the least-squares slope of ``log rms`` against
``log(1/L)`` over all sizes.

One level for every size is not one accuracy: the meshes scale with the
domain, so at large ``L`` a level resolves the rigid patches' corners more
coarsely in lattice steps, and ``rms`` itself moves from that level to the
next (about 12 % at ``L = 96`` on level 2). With ``rms_move`` a row whose
``rms`` moves by more than that fraction is measured again on the next level,
at the same geometry, so every size's ``rms`` is settled to about that
fraction before the rate is fitted.

``rms / U`` here is the toolkit's comparison measure (the one ``compare`` and
``identify`` report): ``U`` is the magnitude of the corner displacement,
``sqrt(2)`` times the single component that normalises the fixed rows of
:mod:`.lattice_size`, so those rows read ``sqrt(2)`` larger; rates do not
depend on it.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

#: the fitted sets, each one identification per size and range
FITS = (("patch",), ("patch", "offset"))
#: highest FE level tried when choosing the mesh of a carried geometry
MAX_LEVEL = 4
#: the scene's default geometry, the fixed one of the benchmark
FIXED = {"patch": 0.5, "offset": 0.0}
#: the measured values of a row (``level`` aside)
ROW_KEYS = ("rms", "rms_finer", "max", "rms_fixed", "estimate", "moved")


def corner_scene(L: int, r: int, block: int, u_rel: float, *, tolerance: float = 1e-3):
    """The opposed-corner geometry as a scene: ``block x block`` leaders at each corner."""
    from comparisons.scenes import parse_scene

    if not 1 <= block <= L // 2:
        raise ValueError(f"corner block {block} does not fit an {L} x {L} lattice")
    low = [[i, j] for i in range(block) for j in range(block)]
    high = [[L - 1 - i, L - 1 - j] for i, j in low]
    v = u_rel * L
    doc = {
        "name": f"corners-L{L}-r{r}",
        "description": f"{L} x {L} lattice, r = {r}, opposed {block} x {block} corner blocks",
        "lattice": {"shape": [L, L], "order": r, "spacing": 1.0, "boundary_distance": 1.0},
        "leaders": [
            {"at": low, "motion": {"velocity": [-v, -v], "until": 1}},
            {"at": high, "motion": {"velocity": [v, v], "until": 1}},
        ],
        "run": {"until": "equilibrium", "method": "direct"},
        "continuum": {
            "models": ["homogenized"],
            "domain": "cells",
            "load": "patch",
            "patch": FIXED["patch"],
            "offset": FIXED["offset"],
            "tolerance": float(tolerance),
        },
    }
    return parse_scene(doc)


#: the geometries: one patch per leader (the toolkit's mapping), or one per corner block
GEOMETRIES = ("leaders", "block")
#: smallest fitted patch of a block with more than one leader: at ``patch = 0`` its
#: edge leaders' patches would be segments, which the homogenized model refuses
PATCH_MIN = 0.01


def _objective_class():
    """:class:`comparisons.identify.Objective` with the corner geometry's two adjustments."""
    from dataclasses import dataclass, replace

    from comparisons.identify import Objective

    @dataclass
    class CornerObjective(Objective):
        #: the continuum patch half-width is ``shift + patch`` (block geometry)
        shift: float = 0.0
        patch_min: float = 0.0

        def bounds(self, p):
            lo, hi = super().bounds(p)
            return (max(lo, self.patch_min), hi) if p.name == "patch" else (lo, hi)

        def spec_at(self, values):
            spec = super().spec_at(values)
            return replace(spec, patch=spec.patch + self.shift) if self.shift else spec

    return CornerObjective


def corner_objective(L, r, b, names, *, geometry, u_rel, tolerance, cache):
    """The identification objective of the corner scene in ``geometry``.

    ``leaders``: the corner scene itself, one patch per leader. ``block``: the
    target is still that scene's equilibrium, but the continuum is the scene with
    only the two corner nodes as leaders, whose patch (reaching the two domain
    edges) is ``[-a/2, (b - 1 + patch) a]^2``: one rigid square per block whose
    edge lies ``patch a`` beyond the last leader node.
    """
    from comparisons.engine import run_discrete
    from comparisons.identify import parameters_for

    if geometry not in GEOMETRIES:
        raise ValueError(f"geometry {geometry!r} unknown; pick one of {GEOMETRIES}")
    scene = corner_scene(L, r, b, u_rel, tolerance=tolerance)
    params = parameters_for("homogenized", list(names), scene.name)
    cls = _objective_class()
    if geometry == "leaders":
        return cls(scene, "homogenized", params, cache, patch_min=PATCH_MIN if b > 1 else 0.0)
    state = run_discrete(scene)
    target = np.asarray(state.positions, dtype=float).reshape(-1, 2)
    target = target - scene.model.lattice.reference().reshape(-1, 2)
    corners = corner_scene(L, r, 1, u_rel, tolerance=tolerance)
    return cls(corners, "homogenized", params, cache, target=target, shift=float(b - 1))


def carried(sizes: Sequence[int], values: Sequence[float], L: int) -> tuple[float, float, float]:
    """``(v(L), v_inf, c)`` of the least-squares fit ``v = v_inf + c / L`` over ``sizes``."""
    x = 1.0 / np.asarray(sizes, dtype=float)
    y = np.asarray(values, dtype=float)
    if len(x) == 1:
        v_inf, c = float(y[0]), 0.0
    else:
        c, v_inf = (float(t) for t in np.polyfit(x, y, 1))
    return v_inf + c / L, v_inf, c


def _carried_to(rows: dict, known: list[int], names, L: int) -> tuple[float, ...]:
    """Each parameter's ``v_inf + c / L`` fit over the rows ``known``, at ``L``."""
    return tuple(
        carried([rows["L"][i] for i in known], [rows["parameters"][n][i] for i in known], L)[0]
        for n in names
    )


def _fit_level(obj, start, level: int, rms_move: float, max_level: int) -> int:
    """The mesh level to fit on: from ``level`` up while ``rms`` at ``start`` still moves.

    ``start`` is the geometry carried from the sizes fitted so far, close to
    the one this size will find; a level on which its ``rms`` changes by more
    than ``rms_move`` (relative) to the next would let the mesh, not the
    lattice, decide the fit.
    """
    lv = level
    while lv + 2 <= max_level:
        now, finer = obj.rms(start, lv), obj.rms(start, lv + 1)
        if abs(finer - now) <= rms_move * finer:
            break
        lv += 1
    return lv


def _clip(values, obj) -> tuple[float, ...]:
    """A carried value kept inside its parameter's bounds (an extrapolation may overshoot)."""
    return tuple(float(np.clip(v, *obj.bounds(p))) for p, v in zip(obj.params, values, strict=True))


def _settled(obj, values, row: dict, rms_move: float | None, max_level: int) -> dict:
    """``row`` moved to finer meshes while the measured ``rms`` itself still moves.

    The FE estimate is a largest node difference, dominated by the few nodes
    next to a rigid patch's corner; the rate study measures an rms over every
    node. So a row whose ``rms`` changes by more than ``rms_move`` (relative)
    from its level to the next is re-evaluated on the next level, with the same
    parameter values, until it settles or the next level would pass
    ``max_level``. ``moved`` records the last relative change.
    """

    def moved(r: dict) -> float:
        return abs(r["rms_finer"] - r["rms"]) / max(r["rms_finer"], 1e-300)

    row = dict(row, moved=moved(row))
    while rms_move is not None and row["moved"] > rms_move and row["level"] + 2 <= max_level:
        row = _evaluate(obj, values, None, start=row["level"] + 1)
        row["moved"] = moved(row)
    return row


def _evaluate(obj, values, tolerance: float | None, start: int = 0) -> dict:
    """``rms / U`` at ``values`` and at the fixed geometry, on a mesh fine enough for both.

    The level rises from ``start`` until the estimate (the node difference to
    the next level) is at most ``tolerance`` and ``0.1 rms``, or the next level
    would pass :data:`MAX_LEVEL`; with ``tolerance = None`` it stays at
    ``start``. ``rms_finer`` is ``rms`` on that next level
    (already solved for the estimate): how far the mesh still moves the error.
    """
    fixed = tuple(FIXED[p.name] for p in obj.params)
    level = start
    while True:
        rms = obj.rms(values, level)
        est = obj.estimate(values, level)
        if tolerance is None or est <= min(tolerance, 0.1 * rms) or level + 1 >= MAX_LEVEL:
            break
        level += 1
    return {
        "rms": rms,
        "rms_finer": obj.rms(values, level + 1),
        "max": obj.max_error(values, level),
        "rms_fixed": obj.rms(fixed, level),
        "level": int(level),
        "estimate": float(est),
    }


def identified_geometry(
    sizes: Sequence[int],
    identify_sizes,
    orders: Sequence[int] = (1, 2),
    *,
    block=None,
    u_rel: float,
    fits: Sequence[Sequence[str]] = FITS,
    tolerance: float = 1e-3,
    level: int | None = None,
    cache=True,
    rate=None,
    geometry: str = "leaders",
    rms_move: float | None = None,
    max_level: int = MAX_LEVEL,
) -> dict:
    """Identify the corner geometry at ``identify_sizes``, carry it to the other ``sizes``.

    Parameters
    ----------
    sizes : sequence of int
        Every lattice side of the study.
    identify_sizes : sequence of int, or dict
        The sides at which the geometry is fitted (a subset of ``sizes``), or
        per fitted set (key ``"patch"``, ``"patch+offset"``) its own sides.
    orders : sequence of int
        Interaction ranges ``r``.
    block : callable ``L -> int``
        Leaders per side of a corner block.
    u_rel : float
        Corner pull relative to the side.
    fits : sequence of sequences of str
        The fitted sets.
    tolerance : float
        FE tolerance relative to ``U`` (tightened to ``0.1 rms`` by the fit).
    level : int, optional
        Fix the FE mesh level everywhere (toy runs) instead of choosing it.
    cache : comparisons.engine.FECache or bool
        FE cache (``True``: the default root; ``False``: none). Revisited
        geometries and a rerun of the study cost nothing with it.
    rate : callable ``(sizes, errors) -> float or None``
        The observed-rate fit.
    geometry : str
        ``"leaders"`` or ``"block"`` (see :func:`corner_objective`).
    rms_move : float, optional
        With ``level``: fit a size on the first level (from ``level`` up) on
        which ``rms`` at the geometry carried from the smaller fitted sizes
        moves by at most this (relative) to the next level
        (:func:`_fit_level`); and re-evaluate any row on the next level while
        its ``rms`` still moves by more than this (:func:`_settled`), the
        parameters kept. ``None``: every size on ``level``.
    max_level : int
        Finest mesh level a row may need (its next-level check included).

    Returns
    -------
    dict
        JSON-ready: per ``r`` and fitted set (key ``"patch"`` or
        ``"patch+offset"``) its ``identify_sizes`` and the per-size lists ``source``
        (``identified`` / ``carried``), ``parameters``, ``interval``,
        ``at_bound``, ``rms``, ``rms_finer`` (on the next mesh level),
        ``rms_fixed``, ``max``, ``level``, ``estimate``, ``moved`` (the
        relative change of ``rms`` to the next level), ``seconds``, the
        ``extrapolation`` of each parameter,
        the identification ``notes``, ``errors`` (a carried size whose FE solve
        failed: its values are ``None``, the rates leave it out) and
        ``rate_rms`` / ``rate_rms_finer`` / ``rate_rms_fixed``.
    """
    from comparisons.engine import ComparisonError, FECache
    from comparisons.identify import fit

    if cache is True:
        cache = FECache()
    elif cache is False:
        cache = None
    sizes = [int(s) for s in sizes]
    out: dict = {"model": "homogenized", "geometry": geometry, "orders": {}}
    for r in orders:
        per_fit = {}
        for names in fits:
            names = tuple(names)
            sides = identify_sizes
            if isinstance(sides, dict):
                sides = sides.get("+".join(names), ())
            fitted = sorted(int(s) for s in sides if int(s) in sizes)
            if not fitted:
                raise ValueError(f"identify sizes {list(sides)} are not among {sizes}")
            rows: dict = {
                "identify_sizes": fitted, "L": [], "source": [], "rms": [], "rms_finer": [],
                "rms_fixed": [], "max": [], "level": [], "estimate": [], "moved": [],
                "seconds": [],
                "notes": {}, "errors": {},
                "parameters": {n: [] for n in names},
                "interval": {n: [] for n in names},
                "at_bound": {n: [] for n in names},
            }  # fmt: skip
            for L in sizes:
                t0 = time.perf_counter()
                obj = corner_objective(L, r, block(L), names, geometry=geometry, u_rel=u_rel,
                                       tolerance=tolerance, cache=cache)  # fmt: skip
                if L in fitted:
                    known = [i for i, s in enumerate(rows["source"]) if s == "identified"]
                    lv = level
                    if known and level is not None and rms_move is not None:
                        start = _clip(_carried_to(rows, known, names, L), obj)
                        lv = _fit_level(obj, start, level, rms_move, max_level)
                    ident = fit(obj, tolerance=tolerance, level=lv)
                    values = tuple(ident.parameters[n] for n in names)
                    row = {
                        "rms": ident.rms,
                        "rms_finer": obj.rms(values, ident.level + 1),
                        "max": ident.max,
                        "rms_fixed": ident.rms_default,
                        "level": ident.level,
                        "estimate": ident.error_estimate,
                    }
                    row = _settled(obj, values, row, rms_move, max_level)
                    for n in names:
                        rows["interval"][n].append(list(ident.interval[n]))
                        rows["at_bound"][n].append(bool(ident.at_bound[n]))
                    if ident.notes:
                        rows["notes"][str(L)] = list(ident.notes)
                    source = "identified"
                else:
                    known = [i for i, s in enumerate(rows["source"]) if s == "identified"]
                    values = _clip(_carried_to(rows, known, names, L), obj)
                    try:
                        row = _evaluate(obj, values, tolerance if level is None else None,
                                        start=0 if level is None else level)  # fmt: skip
                        row = _settled(obj, values, row, rms_move, max_level)
                    except ComparisonError as e:  # e.g. an iterative solve that stalls
                        rows["errors"][str(L)] = str(e)
                        row = dict.fromkeys(ROW_KEYS)
                        row["level"] = None
                    for n in names:
                        rows["interval"][n].append(None)
                        rows["at_bound"][n].append(None)
                    source = "carried"
                rows["L"].append(L)
                rows["source"].append(source)
                for n, v in zip(names, values, strict=True):
                    rows["parameters"][n].append(float(v))
                for k in ROW_KEYS:
                    rows[k].append(None if row[k] is None else float(row[k]))
                rows["level"].append(None if row["level"] is None else int(row["level"]))
                rows["seconds"].append(time.perf_counter() - t0)
            idx = [i for i, s in enumerate(rows["source"]) if s == "identified"]
            rows["extrapolation"] = {}
            for n in names:
                _, v_inf, c = carried([rows["L"][i] for i in idx],
                                      [rows["parameters"][n][i] for i in idx], 1)  # fmt: skip
                rows["extrapolation"][n] = {"limit": v_inf, "slope": c, "form": "v_inf + c / L"}
            rows["rate_rms"] = rate(rows["L"], rows["rms"])
            rows["rate_rms_finer"] = rate(rows["L"], rows["rms_finer"])
            rows["rate_rms_fixed"] = rate(rows["L"], rows["rms_fixed"])
            per_fit["+".join(names)] = rows
        out["orders"][str(r)] = per_fit
    return out
