"""Every number of every section's tables, as one table with readable labels and units.

The report prints these rows as its appendix table and writes the same rows as
``report-metrics.csv`` beside the PDF (:func:`metrics_csv`).
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from ._context import Section, Table, fmt

__all__ = ["METRIC_COLUMNS", "metric_rows", "metrics_table", "metrics_csv", "unit_of"]

#: Columns of the appendix table and of the CSV file.
METRIC_COLUMNS = ["section", "table", "quantity", "value", "unit"]

_RATIO = re.compile(r"^(?P<name>.+?)\s*/\s*(?P<unit>[A-Za-z]\w*(?:\(0\))?)$")


def unit_of(title: str, column: str, row: str) -> tuple[str, str]:
    """``(column label without its unit, unit)`` of one cell.

    A column ``"rms / U"`` is measured in ``U``; a table titled ``"... (units of a)"``
    in ``a``; a column named after a step count in steps. Everything else is
    dimensionless (empty unit).
    """
    m = _RATIO.match(column.strip())
    if m:
        return m.group("name"), m.group("unit")
    m = _RATIO.match(row.strip())
    if m and column.strip() in ("value", "threshold"):
        return column, m.group("unit")
    low = column.lower()
    if "units of a" in title:
        return column, "a"
    if low in ("t", "steps") or "step" in low or low.startswith("t_") or "last break" in low:
        return column, "steps"
    if "relative to u" in title.lower():
        return column, "U"
    return column, ""


def _numeric(cell: Any) -> bool:
    if isinstance(cell, bool | np.bool_):
        return False
    if isinstance(cell, float | np.floating):
        return bool(np.isfinite(cell))  # a missing value is not a metric
    return isinstance(cell, int | np.integer)


def metric_rows(sections: Sequence[Section]) -> Iterator[list[str]]:
    """``[section, table, quantity, value, unit]`` (text) of every numeric table cell."""
    for n, s in enumerate(sections, 1):
        short = f"{n}. {s.title.split(':', 1)[0]}"
        for t in s.tables:
            for row in t.rows:
                label = str(row[0]) if row else ""
                for col, cell in zip(t.columns[1:], row[1:], strict=False):
                    if not _numeric(cell):
                        continue
                    name, unit = unit_of(t.title, str(col), label)
                    quantity = f"{label}: {name}" if label else name
                    yield [short, t.title, quantity, fmt(cell, digits=4), unit]


def metrics_table(sections: Sequence[Section]) -> Table:
    """The appendix table."""
    return Table(
        "Every metric of the report",
        METRIC_COLUMNS,
        list(metric_rows(sections)),
        note="Units: a, the lattice step; U, the largest prescribed displacement; "
        "steps, actual time steps; E(0), the DEE of the start. An empty unit is a "
        "dimensionless number or a count.",
    )


def metrics_csv(table: Table) -> bytes:
    """The appendix table as UTF-8 CSV (a header line, then one line per row)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(table.columns)
    w.writerows(table.rows)
    return buf.getvalue().encode("utf-8")
