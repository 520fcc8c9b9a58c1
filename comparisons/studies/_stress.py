"""``centroid-fe stress``: numerical stress studies of the discrete model and the FE solvers.

Every case is a function ``case(size) -> dict`` returning what it measured and
``ok``: whether the claim held. ``size`` is ``"fast"`` (the test suite's
sizes) or ``"large"`` (``centroid-fe stress``: 1e6 steps, bigger lattices,
finer meshes). The discrete cases live in :mod:`._stress_discrete`, the FE
cases in :mod:`._stress_fe`; this module names them (:data:`CASES`), runs a
selection (:func:`run_stress`, one JSON-ready document that grows case by
case) and reads the written document back (:func:`load_stress`).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterable

from ..provenance import provenance
from ._stress_discrete import (
    every_bond_broken,
    large_displacement,
    nonfinite_guard,
    reproducible,
    rho_zero,
    small_lattices,
    threshold_near_one,
    tiny_velocity,
    unloaded_fixed,
)
from ._stress_fe import argyris_floor, gradient_length_limits, nearly_incompressible
from ._stress_sizes import SIZES, StressError

__all__ = ["CASES", "STRESS_FILE", "run_stress", "load_stress"]

log = logging.getLogger(__name__)

STRESS_FILE = "stress.json"


CASES: dict[str, Callable[[str], dict]] = {
    "unloaded_fixed": unloaded_fixed,
    "large_displacement": large_displacement,
    "tiny_velocity": tiny_velocity,
    "threshold_near_one": threshold_near_one,
    "rho_zero": rho_zero,
    "every_bond_broken": every_bond_broken,
    "small_lattices": small_lattices,
    "reproducible": reproducible,
    "nonfinite_guard": nonfinite_guard,
    "gradient_length_limits": gradient_length_limits,
    "nearly_incompressible": nearly_incompressible,
    "argyris_floor": argyris_floor,
}


def run_stress(
    size: str = "large",
    only: Iterable[str] | None = None,
    *,
    progress: Callable[[int, int], None] | None = None,
    on_case: Callable[[dict], None] | None = None,
) -> dict:
    """Run stress cases: ``{"size", "cases": {name: result}, "ok", "seconds", "provenance"}``.

    ``on_case(doc)`` is called after every case with the document so far (the
    CLI writes it, so a long study that is stopped keeps what it measured).
    """
    if size not in SIZES:
        raise StressError(f"stress size {size!r} unknown; pick one of {list(SIZES)}")
    names = list(CASES) if only is None else [n.strip() for n in only if n.strip()]
    bad = [n for n in names if n not in CASES]
    if bad or not names:
        raise StressError(f"unknown stress cases {bad}; pick from {','.join(CASES)}")
    doc: dict = {"size": size, "cases": {}, "seconds": {}, "provenance": provenance()}
    for i, name in enumerate(names):
        t0 = time.perf_counter()
        log.info("stress: %s (%s)", name, size)
        try:
            doc["cases"][name] = CASES[name](size)
        except ImportError as e:  # a solver that has not landed
            doc["cases"][name] = {"ok": False, "error": f"not available: {e}"}
        doc["seconds"][name] = time.perf_counter() - t0
        doc["ok"] = all(c["ok"] for c in doc["cases"].values())
        doc["failed"] = [n for n, c in doc["cases"].items() if not c["ok"]]
        doc["complete"] = i + 1 == len(names)
        if on_case is not None:
            on_case(doc)
        if progress is not None:
            progress(i + 1, len(names))
    return doc


def load_stress(path) -> dict:
    """Read a ``stress.json`` (or the directory holding it) written by ``centroid-fe stress``.

    Raises
    ------
    StressError
        Missing file, not JSON, or not a stress document.
    """
    from ..io import read_json_document

    p, doc = read_json_document(
        path, STRESS_FILE, StressError, "stress results", "centroid-fe stress"
    )
    if not isinstance(doc, dict) or not {"size", "cases", "ok"} <= set(doc):
        raise StressError(f"{p}: not a stress document")
    return doc
