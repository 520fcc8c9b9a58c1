"""What each sweep verb computes for one point: its summary columns and its own files.

Every verb returns ``(columns, files)``: ``columns`` maps the verb's summary
column names to plain values (numbers, booleans, ``None`` for "none"), ``files``
maps file names to their bytes (written by the client under
``DIR/points/<point>/``; a worker never writes the output folder).

Summary columns (the CSV's columns after ``status`` and ``error``):

``run``
    ``t`` (final step; empty for a direct equilibrium solve), ``dee`` (final
    DEE), ``broken`` (broken bonds, defects included), ``split`` (the body came
    apart), ``split_step`` (first step with two pieces, empty when whole).
    Files: ``result.npz`` and ``summary.json`` as ``centroid-fe run`` writes them.
``compare``
    ``<model>.rms``, ``<model>.max``, ``<model>.hausdorff`` for every continuum
    model of the scene (shape errors over ``U``). Files: ``compare.npz`` and
    ``metrics.json`` as ``centroid-fe compare`` writes them (no figures).
``crack``
    The measures of ``centroid-fe crack``: ``t``, ``broken``, ``defects``,
    ``broken_by_load``, ``crack_length`` (in ``a``), ``split``, ``split_step``,
    ``last_break`` (step of the last break), ``leaders_stop``,
    ``plateau.t_open`` (the abrupt opening), ``plateau.duration``
    (``t_open - leaders_stop``), ``plateau.quiet`` (the longest break-free
    interval), ``dee`` (final DEE). Files: ``crack.json`` and ``crack.npz``.
    The Griffith table of the crack verb is left out: it needs a second run of
    every point without fracture.
"""

from __future__ import annotations

import io
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["RUN_COLUMNS", "CRACK_COLUMNS", "summary_columns", "execute_point"]

RUN_COLUMNS = ("t", "dee", "broken", "split", "split_step")
CRACK_COLUMNS = (
    "t",
    "broken",
    "defects",
    "broken_by_load",
    "crack_length",
    "split",
    "split_step",
    "last_break",
    "leaders_stop",
    "plateau.t_open",
    "plateau.duration",
    "plateau.quiet",
    "dee",
)
_COMPARE_METRICS = ("rms", "max", "hausdorff")


def summary_columns(verb: str, scenes: Sequence[Any]) -> tuple[str, ...]:
    """The fixed summary columns of ``verb`` for a sweep over the parsed ``scenes``."""
    if verb == "run":
        return RUN_COLUMNS
    if verb == "crack":
        return CRACK_COLUMNS
    models: list[str] = []
    for scene in scenes:
        for m in scene.continuum.models:
            if m not in models:
                models.append(m)
    return tuple(f"{m}.{k}" for m in models for k in _COMPARE_METRICS)


def execute_point(verb: str, scene: Any) -> tuple[dict[str, Any], dict[str, bytes]]:
    """Run ``verb`` on a parsed scene: ``(summary columns, {file name: bytes})``."""
    return _VERBS[verb](scene)


def _materialise(writers: dict) -> dict[str, bytes]:
    """Writer callables (``comparisons.io``) -> the bytes they would write."""
    out = {}
    for name, writer in writers.items():
        buf = io.BytesIO()
        writer(buf)
        out[name] = buf.getvalue()
    return out


def _run(scene: Any) -> tuple[dict, dict]:
    from discrete.crack import split_step

    from ..engine import RESULT_FILE, SUMMARY_FILE, result_arrays, run_scene, summary
    from ..io import json_writer, npz_writer

    outcome = run_scene(scene)
    step = None
    if outcome.split:
        step = split_step(scene.model.lattice, outcome.broken, outcome.broken_step)
    columns = {
        "t": int(outcome.t),  # a direct solve reports the time every leader is held
        "dee": float(outcome.final_dee),
        "broken": int(len(outcome.broken)),
        "split": bool(outcome.split),
        "split_step": step,
    }
    arrays = result_arrays(outcome)
    files = {
        RESULT_FILE: npz_writer(arrays),
        SUMMARY_FILE: json_writer(summary(outcome, arrays=arrays)),
    }
    return columns, _materialise(files)


def _compare(scene: Any) -> tuple[dict, dict]:
    from ..engine import compare_scene, comparison_files

    cmp = compare_scene(scene)
    columns = {}
    for name, mm in cmp.metrics["models"].items():
        for k in _COMPARE_METRICS:
            columns[f"{name}.{k}"] = float(mm[k])
    return columns, _materialise(comparison_files(cmp))


def _crack(scene: Any) -> tuple[dict, dict]:
    import discrete

    from ..cli.crack import crack_files, crack_report
    from ..errors import RunFailed

    rs = scene.run
    record = tuple(sorted(set(rs.record) | {"final", "energy", "broken"}))
    try:
        result = discrete.simulate(scene.model, **rs.simulate_options(record=record))
    except (discrete.NumericalError, ValueError) as e:
        raise RunFailed(f"{scene.source or scene.name}: run: {e}") from e
    rep = crack_report(scene, result, griffith=False)
    doc, h = rep["doc"], rep["history"]
    plateau = doc["plateau"]
    columns = {
        "t": doc["t"],
        "broken": doc["broken"],
        "defects": doc["defects"],
        "broken_by_load": doc["broken_by_load"],
        "crack_length": doc["crack_length"],
        "split": doc["split"],
        "split_step": doc["split_step"],
        "last_break": doc["last_break"],
        "leaders_stop": doc["leaders_stop"],
        "plateau.t_open": plateau["t_open"],
        "plateau.duration": plateau["duration"],
        "plateau.quiet": plateau["quiet"],
        "dee": doc["final_dee"],
    }
    files = crack_files(scene, result, doc, h)
    return columns, _materialise(files)


_VERBS: dict[str, Callable[[Any], tuple[dict, dict]]] = {
    "run": _run,
    "compare": _compare,
    "crack": _crack,
}
