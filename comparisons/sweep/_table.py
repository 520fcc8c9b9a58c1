"""``DIR/sweep.csv`` and ``DIR/sweep.json``: writing them, reading them back.

``sweep.csv`` has one row per point in grid order: ``point`` (the point's hash),
one column per axis key (the key as header; strings as they are, numbers and
arrays as JSON), ``status`` (``ok`` | ``error``), ``error`` (one line, empty
when ok), then the verb's summary columns (booleans ``true``/``false``, an empty
cell for "none"). ``sweep.json`` says which columns are axes and which are
summaries, the verb, the sweep file and the figure labels, so a reader does not
have to guess; the CSV alone is enough for ``csv`` or pandas.

While a sweep runs, the CSV holds the finished rows only (still in grid order)
and is replaced atomically after every group of finished points (at most as
often as keeps the rewriting under a tenth of the time, for tables of many tiny
points), and always at the end and on Ctrl-C or SIGTERM, so an interrupted
sweep keeps every finished row.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..io import bytes_writer, json_writer, write_outputs
from ._spec import FigureSpec

__all__ = [
    "CSV_FILE",
    "META_FILE",
    "FIXED_COLUMNS",
    "SweepTable",
    "summary_cell",
    "parse_cell",
    "csv_bytes",
    "write_table",
    "read_rows",
    "read_sweep",
]

CSV_FILE = "sweep.csv"
META_FILE = "sweep.json"
#: The columns every sweep table has, around the axis columns.
FIXED_COLUMNS = ("point", "status", "error")


def summary_cell(value: Any) -> str:
    """A summary value as a CSV cell: ``""`` for None, ``true``/``false``, shortest repr."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ("nan" if value != value else str(value))
    return json.dumps(value)


def parse_cell(text: str) -> Any:
    """A CSV cell back to a value: empty -> None, JSON where it parses, else the text."""
    if text == "":
        return None
    if text in ("nan", "inf", "-inf"):
        return float(text)
    try:
        return json.loads(text)
    except ValueError:
        return text


def csv_bytes(header: list[str], rows: list[dict[str, str]]) -> bytes:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=header, lineterminator="\n", extrasaction="ignore")
    w.writeheader()
    for row in rows:
        w.writerow({k: row.get(k, "") for k in header})
    return buf.getvalue().encode("utf-8")


def write_table(out: Path, header: list[str], rows: list[dict[str, str]], meta: dict) -> None:
    """Replace ``sweep.csv`` and ``sweep.json`` in ``out`` together, atomically."""
    write_outputs(
        out, {CSV_FILE: bytes_writer(csv_bytes(header, rows)), META_FILE: json_writer(meta)}
    )


def read_rows(out: Path) -> dict[str, dict[str, str]]:
    """The rows of an existing ``out/sweep.csv`` by point hash (empty if there is none)."""
    path = Path(out) / CSV_FILE
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return {}
    except (OSError, UnicodeDecodeError) as e:
        raise UserError(f"{path}: cannot read the previous sweep table ({e})") from None
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames is None or "point" not in reader.fieldnames:
        raise UserError(f"{path}: not a sweep table (no 'point' column); use another --out")
    return {row["point"]: row for row in reader if row.get("point")}


@dataclass(frozen=True)
class SweepTable:
    """A sweep table read back from its folder.

    Attributes
    ----------
    header : tuple of str
        The CSV columns in order.
    rows : tuple of dict
        The raw cells of each row (column -> text), in grid order.
    axes : tuple of tuple of str
        The axis keys grouped by axis (a zipped axis has several keys).
    summary : tuple of str
        The verb's summary columns.
    verb : str or None
    name : str
    figure : FigureSpec
    """

    header: tuple[str, ...]
    rows: tuple[dict[str, str], ...]
    axes: tuple[tuple[str, ...], ...]
    summary: tuple[str, ...]
    verb: str | None = None
    name: str = "sweep"
    figure: FigureSpec = field(default_factory=FigureSpec)
    points: int | None = None

    def column(self, name: str) -> list[Any]:
        """The parsed values of column ``name``, one per row (None for empty cells)."""
        if name not in self.header:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.header)}")
        return [parse_cell(r.get(name, "")) for r in self.rows]

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(k for a in self.axes for k in a)

    @property
    def complete(self) -> bool:
        """Every point of the sweep has a row (the sweep was not interrupted)."""
        return self.points is None or len(self.rows) == self.points


def read_sweep(path: str | Path) -> SweepTable:
    """Read ``DIR/sweep.csv`` (and ``DIR/sweep.json`` when present) into a :class:`SweepTable`.

    ``path`` is the sweep's output folder or its ``sweep.csv``. Without
    ``sweep.json`` the axis columns are those between ``point`` and ``status``,
    one axis each.

    Raises
    ------
    UserError
        If there is no table (the sweep was not run) or it is not a sweep table.
    """
    p = Path(path)
    folder = p.parent if p.suffix == ".csv" else p
    csv_path = folder / CSV_FILE
    try:
        text = csv_path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserError(f"{csv_path}: no sweep table (run `centroid-fe sweep` first)") from None
    reader = csv.DictReader(io.StringIO(text))
    header = tuple(reader.fieldnames or ())
    if not set(FIXED_COLUMNS) <= set(header):
        raise UserError(f"{csv_path}: not a sweep table (needs columns point, status, error)")
    rows = tuple(dict(r) for r in reader)
    meta = {}
    meta_path = folder / META_FILE
    if meta_path.is_file():
        try:
            meta = json.loads(meta_path.read_text(encoding="utf-8"))
        except ValueError:
            meta = {}
    i_status = header.index("status")
    if meta.get("axes"):
        axes = tuple(tuple(a["keys"]) for a in meta["axes"])
    else:
        axes = tuple((k,) for k in header[1:i_status])
    summary = tuple(meta.get("summary") or header[header.index("error") + 1 :])
    fig = meta.get("figure") or {}
    return SweepTable(
        header=header,
        rows=rows,
        axes=axes,
        summary=summary,
        verb=meta.get("verb"),
        name=meta.get("name", folder.name),
        figure=FigureSpec(**{k: v for k, v in fig.items() if k in FigureSpec.__dataclass_fields__}),
        points=meta.get("points"),
    )
