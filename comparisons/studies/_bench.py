"""``centroid-fe bench``: every performance figure in one run, as JSON and plots.

Sections (each can be picked with ``only``):

``kernel``
    Compiled frame sweep against the plain C sweep (``comparisons.studies.benchmarks.kernel``):
    element updates per second, r = 1, 2, L = 12 / 50 / 200, with and without
    fracture bookkeeping, ``prange`` at L = 200.
``fe``
    Time against error of every continuum model (Cauchy P1/P2, homogenized P2,
    second gradient) on the opposed-corner (``fig8-fni``) and vertex
    (``fig5-static-fni``) problems: :func:`continuum.refinement_study` over a
    refinement sequence (error against the finest level and against the
    Richardson extrapolation, observed rates); the full run also includes
    ``comparisons.studies.benchmarks.fe`` (phase timings, direct/AMG crossover, NGSolve).
``lattice``
    Lattice equilibrium against the homogenized continuum as L grows
    (``comparisons.studies.benchmarks.lattice_size``), observed rate.
``claim``
    The paper's claim (Fig 8): discrete time to a shape against FE time for
    the same shape accuracy (``comparisons.studies.benchmarks.claim_cost``).
``needs``
    "Only what a scene needs", measured: direct equilibrium against time
    stepping, early stop at equilibrium against a fixed step count, the
    cost of recorded histories, FE cache cold against warm, refinement to
    the tolerance against one more level.
``report``
    The whole report's cold and warm wall time (``comparisons.studies.benchmarks.report_time``;
    ``--tiny`` report with ``quick``).

Every time is a median of ``repeats`` runs. Output: ``DIR/bench.json``
(:func:`load_bench` reads it back) and ``DIR/<section>.png`` / ``.pdf``, all
written together or not at all. Tests never assert times; they check the
document's fields.

This module runs the sections and writes and reads the document; the sizes
live in :mod:`._bench_config`, the measurements in :mod:`._bench_sections`,
the figures in :mod:`._bench_plots`.
"""

from __future__ import annotations

import io
import logging
import time
from collections.abc import Callable, Iterable
from pathlib import Path

from ._bench_config import BenchConfig, BenchError, parse_only
from ._bench_plots import bench_figures
from ._bench_sections import RUNNERS

__all__ = [
    "BENCH_FILE",
    "run_bench",
    "highlights",
    "merge_bench",
    "write_bench",
    "load_bench",
    "plot_bench",
]

log = logging.getLogger(__name__)

BENCH_FILE = "bench.json"
FORMAT = 1
#: Resolution of the PNG plots.
DPI = 110


def run_bench(
    *,
    config: str | BenchConfig = "full",
    only: Iterable[str] | str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> dict:
    """Run the benchmark sections and return the ``bench.json`` document.

    Parameters
    ----------
    config : str or BenchConfig
        ``"full"``, ``"quick"``, ``"tiny"`` or an explicit configuration.
    only : str or iterable of str, optional
        Sections to run (comma separated or a list); default all of :data:`SECTIONS`.
    progress : callable ``(done, total)``, optional
        Called after each section.

    Returns
    -------
    dict
        ``format``, ``config``, ``sections`` (names run), ``created``,
        ``provenance``, ``seconds`` (per section and ``total``), ``errors``
        (section -> message for a section that failed), and one entry per
        section run.
    """
    from ..provenance import provenance

    cfg = config if isinstance(config, BenchConfig) else BenchConfig.named(config)
    picked = parse_only(only)
    doc: dict = {
        "format": FORMAT,
        "config": cfg.name,
        "repeats": cfg.repeats,
        "sections": list(picked),
        "provenance": provenance(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "seconds": {},
        "errors": {},
    }
    t_all = time.perf_counter()
    for i, name in enumerate(picked):
        t0 = time.perf_counter()
        log.info("bench: %s (%s)", name, cfg.name)
        try:
            doc[name] = RUNNERS[name](cfg)
        except (KeyboardInterrupt, BenchError):
            raise
        except Exception as e:  # noqa: BLE001 - one failed section must not lose the others
            log.exception("bench section %s failed", name)
            doc[name] = None
            doc["errors"][name] = f"{type(e).__name__}: {e}"
        doc["seconds"][name] = time.perf_counter() - t0
        if progress is not None:
            progress(i + 1, len(picked))
    doc["seconds"]["total"] = time.perf_counter() - t_all
    doc["highlights"] = highlights(doc)
    return doc


def merge_bench(earlier: dict, doc: dict) -> dict:
    """``doc`` (a run of some sections) with the sections only ``earlier`` has.

    ``bench --only X`` must not lose the other sections of the folder's
    bench.json. A section taken from ``earlier`` keeps its numbers and its
    seconds, and ``kept`` records the date of the run that measured it; a
    section of another configuration (full, quick, tiny) is not mixed in.
    """
    if earlier.get("config") != doc.get("config"):
        return doc
    out = dict(doc)
    out["seconds"] = dict(doc["seconds"])
    kept = {k: v for k, v in (earlier.get("kept") or {}).items() if k not in doc["sections"]}
    sections = list(doc["sections"])
    for name in earlier.get("sections", []):
        if name in sections or earlier.get(name) is None or name not in RUNNERS:
            continue
        sections.append(name)
        out[name] = earlier[name]
        if name in earlier.get("seconds", {}):
            out["seconds"][name] = earlier["seconds"][name]
        kept.setdefault(name, earlier.get("created", ""))
    out["sections"] = [n for n in RUNNERS if n in sections]
    if kept:
        out["kept"] = kept
    out["highlights"] = highlights(out)
    return out


def highlights(doc: dict) -> dict:
    """The headline numbers of a bench document (what the report quotes)."""
    h: dict = {}
    k = doc.get("kernel")
    if k:
        for row in k["cases"]:
            tag = f"L{row['L']}_r{row['r']}"
            if "plain_ratio" in row:
                h[f"kernel_ratio_{tag}"] = row["plain_ratio"]
            h[f"fracture_overhead_{tag}"] = row["fracture_overhead"]
    fe = doc.get("fe")
    if fe:
        for key, prob in fe["problems"].items():
            fast = [p for p in prob.get("pareto", []) if p["error"] <= 1e-3]
            if fast:
                p = fast[0]
                h[f"fe_{key}_fastest_to_1e-3"] = (
                    f"{p['model']} level {p['level']}: {p['seconds']:.3g} s"
                )
    lat = doc.get("lattice")
    if lat:
        for r, rows in lat["orders"].items():
            h[f"lattice_rate_rms_r{r}"] = rows["rate_rms"]
        for geometry, ident in (lat.get("identified") or {}).items():
            for r, per_fit in ident["orders"].items():
                for key, rows in per_fit.items():
                    h[f"lattice_rate_rms_r{r}_{geometry}_{key}_identified"] = rows["rate_rms"]
    need = doc.get("needs")
    if need:
        for name, row in need["direct_vs_stepping"].items():
            h[f"direct_speedup_{name}"] = row["speedup"]
        h["early_stop_speedup"] = need["early_stop"]["speedup"]
        h["fe_cache_speedup"] = need["fe_cache"]["speedup"]
    claim = doc.get("claim")
    if claim:
        for s, entry in claim["scenes"].items():
            for m, row in entry["models"].items():
                if "ratio_vs_direct" in row:
                    h[f"claim_{s}_{m}_fe_over_direct"] = row["ratio_vs_direct"]
                    h[f"claim_{s}_{m}_fe_over_stepping"] = row["ratio_vs_stepping"]
    rep = doc.get("report")
    if rep:
        h["report_cold_seconds"] = rep["cold_seconds"]
        h["report_warm_seconds"] = rep["warm_seconds"]
    return h


def write_bench(doc: dict, out_dir: str | Path, *, plots: bool = True) -> list[Path]:
    """Write ``DIR/bench.json`` and the plots, all or nothing; return the paths written.

    The figures are rendered in memory first, so an error or an interrupt while
    drawing leaves no file (and no directory this call would have created).
    """
    from ..io import bytes_writer, json_writer, write_outputs

    files = {BENCH_FILE: json_writer(doc)}
    if plots:
        files.update({name: bytes_writer(data) for name, data in _rendered_plots(doc).items()})
    return write_outputs(Path(out_dir), files)


def plot_bench(doc: dict, out_dir: str | Path) -> list[Path]:
    """Write one PNG + PDF per section that has data (atomically, together); return the paths."""
    from ..io import bytes_writer, write_outputs

    files = {name: bytes_writer(data) for name, data in _rendered_plots(doc).items()}
    return write_outputs(Path(out_dir), files) if files else []


def _rendered_plots(doc: dict) -> dict[str, bytes]:
    """``{"<section>.png" | "<section>.pdf": bytes}`` for every section that has data."""
    from ..figures import figure_style

    out = {}
    with figure_style():  # some parameters are read at save time
        for name, fig in bench_figures(doc):
            for ext in ("png", "pdf"):
                buf = io.BytesIO()
                fig.savefig(buf, format=ext, dpi=DPI)
                out[f"{name}.{ext}"] = buf.getvalue()
    return out


def load_bench(path: str | Path) -> dict:
    """Read a ``bench.json`` (or the directory holding it) written by :func:`write_bench`.

    A missing file's message names the command that writes it there:
    ``centroid-fe bench --out`` that directory.

    Raises
    ------
    BenchError
        Missing file, not JSON, or not a bench document.
    """
    from ..io import read_json_document

    p = Path(path)
    if not p.is_file() and p.suffix != ".json":  # a folder, whether or not it exists yet
        p = p / BENCH_FILE
    hint = f"centroid-fe bench --out {p.parent}"
    p, doc = read_json_document(p, BENCH_FILE, BenchError, "bench results", hint)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or "sections" not in doc:
        raise BenchError(f"{p}: not a bench document of format {FORMAT}")
    return doc
