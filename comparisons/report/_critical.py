"""The critical-threshold searches of the fracture sections, cached by content.

Bisection of the critical threshold to 1e-4, a refined bisection, and the
plateau study near it (Fig 18) take minutes at full size, and even the Fig 14/15
bisection is a dozen runs, so each result is kept as JSON under the cache root,
keyed by the model's content hash and the search's settings, and recomputed
when the entry is missing, stale or damaged.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import numpy as np

from ._context import ReportContext

__all__ = ["critical_search", "critical_study", "digits", "STUDY_ARRAYS"]

#: The array fields of a plateau study, stored as lists.
STUDY_ARRAYS = ("delta", "thresholds", "t_open", "duration", "split_step")

#: The bracket of the notched system's critical threshold: with 1.18 the load
#: breaks two bonds and the tip is then held for good, with 1.1761 the body
#: splits (runs of 3000 steps; the notched scene's description lists the
#: outcomes over s_f). The band of stable seven-bond cracks just below 1.1761
#: (the fig16 scene) is a second, separate change of outcome; the bisection
#: starts above it.
STABLE_ABOVE, SPLITTING_BELOW = 1.18, 1.1761


def _read(ctx: ReportContext, path: Any) -> dict | None:
    """The cached JSON document at ``path``, or None (no cache, missing, unreadable)."""
    if not (ctx.config.use_cache and path.exists()):
        return None
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as e:
        ctx.status(f"ignoring cache entry {path.name}: {e}")
        return None


def _write(ctx: ReportContext, path: Any, doc: dict) -> None:
    """Store ``doc`` at ``path`` atomically; a read-only cache only costs time."""
    from ..io import OutputError, bytes_writer, write_atomic

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        # inf/nan allowed (a plateau that never opens): Python's json reads them back
        write_atomic(path, bytes_writer(json.dumps(doc).encode()))
    except (OSError, OutputError) as e:
        ctx.status(f"cannot cache {path.name} ({e})")


def _search(d: dict) -> Any:
    from discrete.crack_study import CriticalSearch

    d = dict(d)
    d["evaluations"] = tuple(
        (float(s), bool(sp), None if st is None else int(st)) for s, sp, st in d["evaluations"]
    )
    return CriticalSearch(**d)


def critical_search(
    ctx: ReportContext, model: Any, *, stable: float, splitting: float, steps: int, tol: float
) -> Any:
    """:func:`discrete.crack_study.critical_threshold` of ``model``, cached as JSON by content."""
    from discrete.crack_study import critical_threshold

    from ..engine import model_key

    settings = {"stable": stable, "splitting": splitting, "steps": steps, "tol": tol}
    key = model_key(model, kind="critical-search", **settings)
    path = ctx.cache_dir / "fracture" / f"{key}.json"
    doc = _read(ctx, path)
    if doc is not None:
        try:
            return _search(doc)
        except (KeyError, TypeError, ValueError) as e:  # stale or corrupt: recompute
            ctx.status(f"ignoring cache entry {path.name}: {e}")
    search = critical_threshold(model, **settings)
    _write(ctx, path, dataclasses.asdict(search))
    return search


def critical_study(ctx: ReportContext, model: Any, steps: int):
    """Bisection to 1e-4, refined bisection, plateau study; cached as JSON by content hash."""
    from discrete.crack_study import (
        GrowthFit,
        PlateauStudy,
        critical_threshold,
        plateau_study,
    )

    from ..engine import model_key

    tiny = ctx.config.tiny
    fine_tol = 1e-9 if tiny else 1e-12
    # from 1e-4 down: farther from s_c the run splits while the load still rises
    # (no plateau to measure); below 1e-11 the distance nears the 1e-12 the threshold is known to
    deltas = [1e-4, 1e-6, 1e-8] if tiny else [10.0**-k for k in range(4, 12)]
    key = model_key(model, kind="critical-study", steps=steps, fine_tol=fine_tol, deltas=deltas)
    path = ctx.cache_dir / "fracture" / f"{key}.json"

    def from_doc(d: dict):
        fits = [None if f is None else GrowthFit(**f) for f in (d["fit"], d["fit_split"])]
        arr = {k: np.array(d["study"][k], dtype=float) for k in STUDY_ARRAYS}
        study = PlateauStudy(
            d["study"]["critical"],
            **arr,
            t_stop=d["study"]["t_stop"],
            fit=fits[0],
            fit_split=fits[1],
        )
        return _search(d["search"]), _search(d["fine"]), study

    d = _read(ctx, path)
    if d is not None:
        try:
            return from_doc(d)
        except (KeyError, TypeError, ValueError) as e:  # stale or corrupt: recompute
            ctx.status(f"ignoring cache entry {path.name}: {e}")
    ctx.status("fig16-notch: critical threshold by bisection")
    search = critical_threshold(
        model, stable=STABLE_ABOVE, splitting=SPLITTING_BELOW, steps=steps, tol=1e-4
    )
    fine = critical_threshold(
        model,
        stable=search.stable,
        splitting=search.splitting,
        steps=steps,
        tol=fine_tol,
        max_evaluations=200,
    )
    ctx.status("fig16-notch: plateau study")
    study = plateau_study(model, fine.stable, deltas, steps=steps)
    doc = {
        "search": dataclasses.asdict(search),
        "fine": dataclasses.asdict(fine),
        "study": {
            "critical": study.critical,
            "t_stop": study.t_stop,
            "delta": [float(v) for v in study.delta],
            "thresholds": [float(v) for v in study.thresholds],
            "t_open": [float(v) for v in study.t_open],
            "duration": [float(v) for v in study.duration],
            "split_step": [float(v) for v in study.split_step],
        },
        "fit": None if study.fit is None else dataclasses.asdict(study.fit),
        "fit_split": None if study.fit_split is None else dataclasses.asdict(study.fit_split),
    }
    _write(ctx, path, doc)
    # what a later build reads back, so that both draw from the same values and types (a
    # figure recipe keyed on the fresh ones would miss once on the first warm build)
    return from_doc(json.loads(json.dumps(doc)))


def digits(c: Any) -> list[str]:
    """Threshold, stable and splitting ends of a critical search, 12 decimals each."""
    return [f"{v:.12f}" for v in (c.threshold, c.stable, c.splitting)]
