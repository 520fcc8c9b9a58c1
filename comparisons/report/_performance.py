"""Report section: the latest benchmark and stress results.

The benchmarks (``centroid-fe bench``) and the long stability studies
(``centroid-fe stress``) take far longer than the report may, so the report
does not run them: it reads what they last wrote (``reports/bench/bench.json``
and ``reports/stress/stress.json`` under the working directory, or the folders
named by ``$CENTROID_FE_BENCH`` / ``$CENTROID_FE_STRESS``) and says when they
were not run. Every number shown is one those commands measured.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

from ._context import Figure, ReportContext, Section, Table, register_section

__all__ = ["bench_dir", "stress_dir", "performance"]

TITLE = "Performance and robustness: benchmarks and stress studies"


def bench_dir() -> Path:
    return Path(os.environ.get("CENTROID_FE_BENCH", "reports/bench"))


def stress_dir() -> Path:
    return Path(os.environ.get("CENTROID_FE_STRESS", "reports/stress"))


def _scalars(case: dict) -> str:
    """The case's scalar results, ``name=value`` (lists and tables left out)."""
    parts = []
    for key, value in case.items():
        if key == "ok" or isinstance(value, (list, dict)):
            continue
        if isinstance(value, float):
            value = f"{value:.3g}"
        parts.append(f"{key}={value}")
    return ", ".join(parts)


def _bench_part(tables: list[Table], figures: list[Figure]) -> tuple[str, dict]:
    from ..studies._bench import BenchError, bench_figures, highlights, load_bench
    from ..studies._bench_config import SECTIONS

    try:
        doc = load_bench(bench_dir())
    except BenchError as e:
        return f"Benchmarks: not run here ({e}).", {}
    rows = [[k, v] for k, v in highlights(doc).items()]
    tables.append(
        Table(
            "Benchmark highlights (centroid-fe bench)",
            ["quantity", "value"],
            rows,
            note="Ratios are medians of repeated runs in one session; kernel ratios are C time "
            "over ours (>= 1 means as fast as the plain C sweep).",
        )
    )
    captions = {
        "kernel": "Element updates per second: numba kernel vs the plain C sweep.",
        "fe": "FE time against error at the lattice nodes (Pareto front of every model).",
        "lattice": "Lattice equilibrium vs the homogenized continuum as the lattice grows.",
        "claim": "Time for a shape: discrete model vs FE at the same shape accuracy.",
    }
    lattice = _lattice_table(doc.get("lattice"))
    if lattice is not None:
        tables.append(lattice)
    for name, fig in bench_figures(doc):
        figures.append(Figure(fig, captions.get(name, name)))
    when = doc.get("created") or doc.get("date") or "unknown date"
    text = f"Benchmarks: {len(rows)} headline numbers from bench.json ({when})."
    missing = [s for s in SECTIONS if not doc.get(s)]
    if missing:
        text += (
            f" Not in this run: {', '.join(missing)} (`centroid-fe bench --out {bench_dir()}` "
            "measures every section)."
        )
    return text, {"bench rows": len(rows)}


def _number(value: Any, digits: int = 3) -> str:
    """A measured value for a table cell; a missing one as a dash."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return f"{value:.{digits}g}" if isinstance(value, float) else str(value)


def _lattice_table(lat: dict | None) -> Table | None:
    """The identified-geometry rows of the lattice benchmark, one row per size and fit."""
    ident = (lat or {}).get("identified") or {}
    rows = []
    for geometry, res in ident.items():
        for r, per_fit in res["orders"].items():
            for key, fit in per_fit.items():
                for i, L in enumerate(fit["L"]):
                    values = ", ".join(
                        f"{n} {_number(v[i], 3)}" for n, v in fit["parameters"].items()
                    )
                    rows.append([
                        f"{geometry}, r = {r}, {key}", L, fit["source"][i], values,
                        _number(fit["rms"][i]), _number(fit["rms_finer"][i]),
                        _number(fit["rms_fixed"][i]), _number(fit["level"][i]),
                    ])  # fmt: skip
                rows.append([f"{geometry}, r = {r}, {key}", "rate", "", "",
                             _number(fit["rate_rms"]), _number(fit.get("rate_rms_finer")),
                             _number(fit["rate_rms_fixed"]), ""])  # fmt: skip
    if not rows:
        return None
    return Table(
        "Lattice size against error, identified geometry (centroid-fe bench --only lattice)",
        [
            "geometry, fit",
            "L",
            "source",
            "identified (a)",
            "rms / U",
            "next level",
            "fixed geometry",
            "FE level",
        ],  # fmt: skip
        rows,
        note="rms / U of the lattice equilibrium against the homogenized continuum at the "
        "identified geometry (fitted at the identified sizes, carried to the others by "
        "v_inf + c / L), on the FE level shown and on the next one; a size is fitted and "
        "measured on a level from which its rms moves little to the next. The fixed geometry "
        "puts the rigid edge on the cell faces. Rates are least-squares slopes of log rms "
        "against log (1 / L).",
    )


def _stress_part(tables: list[Table]) -> tuple[str, bool | None, dict]:
    from ..studies import StressError, load_stress

    try:
        doc = load_stress(stress_dir())
    except StressError as e:
        return f"Stress studies: not run here ({e}).", None, {}
    cases: dict[str, Any] = doc.get("cases", {})
    rows = [[name, "ok" if c.get("ok") else "FAILED", _scalars(c)] for name, c in cases.items()]
    tables.append(
        Table(
            f"Stress studies (centroid-fe stress, size {doc.get('size')})",
            ["case", "status", "results"],
            rows,
        )
    )
    ok = bool(doc.get("ok")) and bool(cases)
    failed = [n for n, c in cases.items() if not c.get("ok")]
    text = f"Stress studies: {len(cases)} cases, " + (
        "all hold." if ok else f"failed: {', '.join(failed) or 'incomplete'}."
    )
    return text, ok, {"stress cases": len(cases), "stress failed": len(failed)}


@register_section(300, TITLE)
def performance(ctx: ReportContext) -> Section:
    tables: list[Table] = []
    figures: list[Figure] = []
    bench_text, bench_summary = _bench_part(tables, figures)
    stress_text, stress_ok, stress_summary = _stress_part(tables)
    return Section(
        title=TITLE,
        claim=(
            "Performance goals of this toolkit: the kernel runs at the speed of a plain C "
            "sweep, FE results are "
            "reported with time against error, and the solvers stay finite and accurate under "
            "extreme inputs. The numbers come from `centroid-fe bench` and `centroid-fe stress`, "
            "which this report reads but does not run (they take longer than the report may)."
        ),
        figures=figures,
        tables=tables,
        verdict=stress_ok,
        verdict_text=f"{bench_text} {stress_text} Rule: every stress case holds.",
        parameters=f"bench folder: {bench_dir()}; stress folder: {stress_dir()}",
        summary={**bench_summary, **stress_summary},
    )
