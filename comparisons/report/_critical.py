"""The critical-threshold study of the fracture sections (Fig 18), cached by content.

Bisection of the critical threshold to 1e-4, a refined bisection, and the
plateau study near it take minutes at full size, so the result is kept as JSON
under the cache root, keyed by the model's content hash and the study's
settings, and recomputed when the entry is missing, stale or damaged.
"""

from __future__ import annotations

import dataclasses
import json
import os
from typing import Any

import numpy as np

from ._context import ReportContext

__all__ = ["critical_study", "digits", "STUDY_ARRAYS"]

#: The array fields of a plateau study, stored as lists.
STUDY_ARRAYS = ("delta", "thresholds", "t_open", "duration", "split_step")

#: The bracket of the notched system's critical threshold: with 1.18 the load
#: breaks two bonds and the tip is then held for good, with 1.1761 the body
#: splits (runs of 3000 steps; the notched scene's description lists the
#: outcomes over s_f). The band of stable seven-bond cracks just below 1.1761
#: (the fig16 scene) is a second, separate change of outcome; the bisection
#: starts above it.
STABLE_ABOVE, SPLITTING_BELOW = 1.18, 1.1761


def critical_study(ctx: ReportContext, model: Any, steps: int):
    """Bisection to 1e-4, refined bisection, plateau study; cached as JSON by content hash."""
    from discrete.crack_study import (
        CriticalSearch,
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
    if ctx.config.use_cache and path.exists():
        try:
            d = json.loads(path.read_text())
            fits = [None if f is None else GrowthFit(**f) for f in (d["fit"], d["fit_split"])]
            arr = {k: np.array(d["study"][k], dtype=float) for k in STUDY_ARRAYS}
            study = PlateauStudy(
                d["study"]["critical"],
                **arr,
                t_stop=d["study"]["t_stop"],
                fit=fits[0],
                fit_split=fits[1],
            )
            return CriticalSearch(**d["search"]), CriticalSearch(**d["fine"]), study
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
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(doc))  # inf/nan allowed: Python's json reads them back
        os.replace(tmp, path)
    except OSError as e:  # a read-only cache only costs time
        ctx.status(f"cannot cache the critical study ({e})")
    return search, fine, study


def digits(c: Any) -> list[str]:
    """Threshold, stable and splitting ends of a critical search, 12 decimals each."""
    return [f"{v:.12f}" for v in (c.threshold, c.stable, c.splitting)]
