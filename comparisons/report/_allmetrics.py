"""Every number of every section's tables, one row per metric, with readable labels and units.

The report prints these rows as its appendix table (grouped by section and
table, so a table's title is printed once) and writes the same rows as
``report-metrics.csv`` beside the PDF (:func:`metrics_csv`), one line per metric
with its section, table, row, quantity, value and unit.

**Units.** A table may state the unit of each of its columns
(:attr:`~comparisons.report._context.Table.units`). Otherwise a unit is read
only from what the table itself says without ambiguity: a column ``"rms / U"``
is in ``U`` (for the known units), a step-count column (``t``, ``steps``,
``split step``, ...) in steps, a table titled "... relative to U" in ``U``, a
``defect`` column of a table titled "... (units of a)" in ``a``. Anything else
prints :data:`UNKNOWN_UNIT`, never a guessed unit.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._context import Section, Table, fmt

__all__ = [
    "METRIC_COLUMNS",
    "DIMENSIONLESS",
    "UNKNOWN_UNIT",
    "KNOWN_UNITS",
    "Metric",
    "metric_rows",
    "metrics",
    "metrics_table",
    "metrics_csv",
    "unit_of",
]

#: Columns of the CSV file (and of :func:`metrics_table`).
METRIC_COLUMNS = ["section", "table", "row", "quantity", "value", "unit"]

#: Printed for a dimensionless number or a count.
DIMENSIONLESS = "1"
#: Printed when no unit is stated.
UNKNOWN_UNIT = "\u2014"

#: Units a column label may name after a slash (``"rms / U"``).
KNOWN_UNITS = ("a", "U", "E(0)", "steps", "s")

_SLASH = re.compile(r"^(?P<name>.+?)\s*/\s*(?P<unit>\S+)$")
_STEP_WORDS = re.compile(r"^(t|t_\w+|steps?|.* step|steps to .*|last break|at step)$")


def _slash_unit(label: str) -> tuple[str, str] | None:
    m = _SLASH.match(label.strip())
    if m and m.group("unit") in KNOWN_UNITS:
        return m.group("name"), m.group("unit")
    return None


def unit_of(title: str, column: str, row: str) -> tuple[str, str]:
    """``(quantity, unit)`` of one cell of a table without stated units.

    The quantity is the column label without a unit suffix; the unit is
    :data:`UNKNOWN_UNIT` unless the table says it (see the module notes).
    """
    col = column.strip()
    got = _slash_unit(col)
    if got:
        return got
    got = _slash_unit(row)
    if got and col in ("value", "threshold"):
        return col, got[1]
    if _STEP_WORDS.match(col.lower()):
        return col, "steps"
    low = title.lower()
    if "relative to u" in low:
        return col, "U"
    if "units of a" in low and "defect" in col.lower():
        return col, "a"
    return col, UNKNOWN_UNIT


def _numeric(cell: Any) -> bool:
    if isinstance(cell, bool | np.bool_):
        return False
    if isinstance(cell, float | np.floating):
        return bool(np.isfinite(cell))  # a missing value is not a metric
    return isinstance(cell, int | np.integer)


@dataclass(frozen=True)
class Metric:
    """One number of a section's table, with where it comes from.

    ``table_index`` counts the tables of the report's sections from 0, in order.
    """

    section: str
    table: str
    row: str
    quantity: str
    value: str
    unit: str
    table_index: int

    def cells(self) -> list[str]:
        return [self.section, self.table, self.row, self.quantity, self.value, self.unit]


def _stated(t: Table, k: int) -> str | None:
    """The stated unit of column ``k`` of ``t`` (``""`` dimensionless), or None."""
    if t.units is None or k >= len(t.units) or t.units[k] is None:
        return None
    return t.units[k] or DIMENSIONLESS


def metrics(sections: Sequence[Section]) -> list[Metric]:
    """Every numeric table cell of ``sections``, in document order."""
    out = []
    index = -1
    for n, s in enumerate(sections, 1):
        short = f"{n}. {s.title.split(':', 1)[0]}"
        for t in s.tables:
            index += 1
            for row in t.rows:
                label = str(row[0]) if row else ""
                for k, (col, cell) in enumerate(zip(t.columns, row, strict=False)):
                    if k == 0 or not _numeric(cell):
                        continue
                    name, unit = unit_of(t.title, str(col), label)
                    stated = _stated(t, k)
                    if stated is not None:
                        name, unit = str(col), stated
                    out.append(
                        Metric(short, t.title, label, name, fmt(cell, digits=4), unit, index)
                    )
    return out


def metric_rows(sections: Sequence[Section]) -> Iterator[list[str]]:
    """``[section, table, row, quantity, value, unit]`` (text) of every numeric table cell."""
    for m in metrics(sections):
        yield m.cells()


def metrics_table(sections: Sequence[Section]) -> Table:
    """Every metric as one table (the rows of the CSV file)."""
    return Table("Every metric of the report", METRIC_COLUMNS, list(metric_rows(sections)))


#: What the appendix says about its units.
UNITS_NOTE = (
    "Units: a, the lattice step; U, the largest prescribed displacement; steps, actual "
    f"time steps; E(0), the DEE of the start; {DIMENSIONLESS}, a dimensionless number or "
    f"a count; {UNKNOWN_UNIT}, no unit stated by the table."
)


def metrics_csv(table: Table) -> bytes:
    """The table of every metric as UTF-8 CSV (a header line, then one line per metric)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(table.columns)
    w.writerows(table.rows)
    return buf.getvalue().encode("utf-8")
