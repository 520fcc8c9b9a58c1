"""``--format table|csv|json`` of ``compare`` and ``check``: one set of numbers, three views.

``table`` is the fixed-width text a person reads; ``csv`` is one header line
and one row per metric (every metric, numbers written with ``repr`` so that
they read back exactly); ``json`` is one document. In the ``csv`` and ``json``
formats nothing but the document goes to stdout (file lists and notes go to
stderr), so ``centroid-fe compare fig8-fni --format csv > fig8.csv`` is the
whole table.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
from typing import Any

from ..io import json_ready

__all__ = [
    "FORMATS",
    "add_format_option",
    "csv_text",
    "json_text",
    "comparison_rows",
    "comparison_document",
    "check_rows",
    "check_document",
]

FORMATS = ("table", "csv", "json")

#: columns of ``compare --format csv``
COMPARE_COLUMNS = ("metric", "value", "fe_error")
#: columns of ``check --format csv``
CHECK_COLUMNS = ("case", "metric", "baseline", "now", "diff", "tol", "status", "message")


def add_format_option(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="table",
        help=f"how to print {what}: a text table (default), csv (one row per metric) or json",
    )


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else str(v)
    return str(v)


def csv_text(columns: tuple[str, ...], rows: list[dict]) -> str:
    """``columns`` as the header, then one line per row (missing cells empty)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in columns])
    return buf.getvalue().rstrip("\n")


def json_text(doc: Any) -> str:
    """Indented, key-ordered JSON (non-finite numbers as ``null``)."""
    return json.dumps(json_ready(doc), indent=2, sort_keys=True, allow_nan=False)


# ------------------------------------------------------------------ compare
def comparison_rows(cmp: Any) -> list[dict]:
    """One row per metric of a comparison: ``discrete.*`` then ``<model>.*``.

    ``fe_error`` is the FE error estimate of a model metric, ``|metric(L) -
    metric(L + 1)|`` (empty for the discrete numbers, which have none).
    """
    errors = cmp.flat_errors()
    return [
        {"metric": k, "value": float(v), "fe_error": errors.get(k)}
        for k, v in cmp.flat_metrics().items()
    ]


def comparison_document(cmp: Any) -> dict:
    """The ``metrics.json`` document of a comparison (metrics and provenance)."""
    return {**cmp.metrics, "provenance": cmp.provenance}


# ------------------------------------------------------------------ check
def check_rows(report: Any) -> list[dict]:
    """Every row of a check report, then one ``ERROR`` row per case that failed to run."""
    rows = [
        {
            "case": r.case,
            "metric": r.metric,
            "baseline": r.baseline,
            "now": r.now,
            "diff": r.diff,
            "tol": r.tol,
            "status": r.status,
        }
        for r in report.rows
    ]
    rows += [{"case": c, "status": "ERROR", "message": m} for c, m in report.errors.items()]
    return rows


def check_document(report: Any) -> dict:
    """``{"ok", "baseline", "subset", "metrics", "moved", "regressions", "rows", "errors"}``."""
    return {
        "ok": bool(report.ok),
        "baseline": str(report.baseline_path),
        "subset": report.subset,
        "metrics": len(report.rows),
        "moved": sum(1 for r in report.rows if r.diff),
        "regressions": len(report.failed) + len(report.errors),
        "rows": check_rows(report)[: len(report.rows)],
        "errors": dict(report.errors),
    }
